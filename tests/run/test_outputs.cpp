// Run outputs: the event log is only ever named run.lcmlog when it was closed; output directories
// are checked before a run starts and cleared of a previous run's files; the verdict and the
// distance to the desired path in summary.json.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

#include "pfr/run/eventlog.hpp"
#include "pfr/run/outputs.hpp"

namespace fs = std::filesystem;

namespace pfr::run {
namespace {

struct TempDir {
    fs::path path;
    TempDir() {
        path = fs::temp_directory_path() / ("pfr-outputs-" + std::to_string(getpid()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
};

TEST(RunOutputs, AnUnclosedLogStaysPart) {
    TempDir d;
    const std::string log = (d.path / "run.lcmlog").string();
    {
        // GIVEN a log with one event WHEN it goes out of scope without close() (a run that threw)
        EventLogWriter w(log);
        w.write("PFR_TEST", {1, 2, 3}, 0);
    }
    // THEN only the .part file is there: nothing looks like a finished log
    EXPECT_FALSE(fs::exists(log));
    EXPECT_TRUE(fs::exists(log + ".part"));
}

TEST(RunOutputs, AClosedLogIsRenamed) {
    TempDir d;
    const std::string log = (d.path / "run.lcmlog").string();
    EventLogWriter w(log);
    w.write("PFR_TEST", {1, 2, 3}, 0);
    w.close();
    EXPECT_TRUE(fs::exists(log));
    EXPECT_FALSE(fs::exists(log + ".part"));
}

TEST(RunOutputs, PrepareOutputDirCreatesNestedDirectories) {
    TempDir d;
    const fs::path out = d.path / "a" / "b" / "c";
    ASSERT_NO_THROW(prepare_output_dir(out.string()));
    EXPECT_TRUE(fs::is_directory(out));
    EXPECT_TRUE(fs::is_empty(out)); // the write probe is removed
}

TEST(RunOutputs, PrepareOutputDirNamesTheOptionWhenItCannot) {
    TempDir d;
    const fs::path file = d.path / "plain-file";
    std::ofstream(file) << "x";
    // A regular file in the way, a directory below a file, a directory no file can be made in.
    for (const std::string &dir :
         {file.string(), (file / "sub").string(), std::string("/proc/self")}) {
        try {
            prepare_output_dir(dir, "--out");
            ADD_FAILURE() << dir << ": accepted";
        } catch (const std::invalid_argument &e) {
            const std::string msg = e.what();
            EXPECT_EQ(msg.rfind("--out: ", 0), 0u) << msg;
            EXPECT_NE(msg.find(dir), std::string::npos) << msg;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The verdict and the distance to the desired path (summary.json).

// GIVEN the desired path (0,0,0) -> (1,0,0) -> (1,1,0) (start, then two waypoints) and tips at
// distances worked out by hand: on it, 3 mil beside the first segment, 4 mil beside the second,
// and 3 mil past the corner on x and 4 mil before it on y (nearest point: the corner, 3-4-5),
// then back on it; one non-finite tip (left out).
LogContents hand_log() {
    LogContents log;
    log.info.path = "hand";
    log.info.robot = "cartesian";
    log.info.options_json = "{}";
    Trace &t = log.trace;
    t.tick_s = 1e-3;
    t.start_in = {0, 0, 0};
    t.waypoints_in = {{1, 0, 0}, {1, 1, 0}};
    const std::vector<Vec3> tips = {{0.2, 0, 0},        {0.5, 0.003, 0}, {1.004, 0.5, 0},
                                    {1.003, -0.004, 0}, {1, 1, 0},       {NAN, 0, 0}};
    for (size_t k = 0; k < tips.size(); k++) {
        TraceSample s;
        s.tick = k;
        s.t = static_cast<double>(k) * t.tick_s;
        s.tip_in = tips[k];
        t.samples.push_back(s);
    }
    log.ticks = tips.size();
    // At the advances: X 0.4 mil at the first waypoint; Y 0.7 and Z 0.2 mil at the second.
    Advance a0;
    a0.index = 0;
    a0.waypoint_in = {1, 0, 0};
    a0.tip_in = {1.0004, 0, 0};
    Advance a1;
    a1.index = 1;
    a1.waypoint_in = {1, 1, 0};
    a1.tip_in = {1, 0.9993, 0.0002};
    t.advances = {a0, a1};
    log.done_order = {0, 1};
    log.final_state = "done";
    return log;
}

RunMeta done_meta(double tolerance_mil) {
    RunMeta m;
    m.mode = "sil";
    m.outcome = "done";
    m.tolerance_mil = tolerance_mil;
    return m;
}

std::vector<std::string> strings(const nlohmann::json &a) {
    return a.get<std::vector<std::string>>();
}

TEST(RunVerdict, PathDistanceOverEveryTickMatchesTheHandComputedTrace) {
    const auto j = make_summary(hand_log(), done_meta(1.0));
    // THEN the peak is the 5 mil past the corner, at its tick, and the RMS over the five finite
    // samples is sqrt((0 + 9 + 16 + 25 + 0) / 5) = sqrt(10) mil.
    EXPECT_NEAR(j["peak_path_distance_mil"].get<double>(), 5.0, 1e-9);
    EXPECT_NEAR(j["peak_path_distance_in"].get<double>(), 0.005, 1e-12);
    EXPECT_DOUBLE_EQ(j["peak_path_distance_t_s"].get<double>(), 3e-3);
    EXPECT_NEAR(j["rms_path_distance_mil"].get<double>(), std::sqrt(10.0), 1e-9);
    EXPECT_NEAR(j["rms_path_distance_in"].get<double>(), std::sqrt(10.0) * 1e-3, 1e-12);
    // and the at-advance error keeps its inches and gains its mil
    const auto pe = j["peak_path_error_mil"].get<std::vector<double>>();
    const auto pe_in = j["peak_path_error_in"].get<std::vector<double>>();
    ASSERT_EQ(pe.size(), 3u);
    const double want[3] = {0.4, 0.7, 0.2};
    for (size_t k = 0; k < 3; k++) {
        EXPECT_NEAR(pe[k], want[k], 1e-9) << "xyz"[k];
        EXPECT_DOUBLE_EQ(pe[k], pe_in[k] * 1e3) << "xyz"[k];
    }
}

TEST(RunVerdict, PassesWithinTheToleranceAndNotesTheDistanceBetweenAdvances) {
    // GIVEN at-advance errors of at most 0.7 mil, 5 mil between advances, the run done in order
    const auto j = make_summary(hand_log(), done_meta(1.0));
    EXPECT_EQ(j["tolerance_mil"].get<double>(), 1.0);
    const auto &v = j["verdict"];
    // THEN it passes (the thesis' criterion), and the 5 mil stray is a warning, not a reason
    EXPECT_EQ(v["result"], "pass");
    EXPECT_TRUE(v["reasons"].empty()) << v.dump();
    ASSERT_EQ(v["warnings"].size(), 1u) << v.dump();
    EXPECT_NE(v["warnings"][0].get<std::string>().find("5 mil"), std::string::npos) << v.dump();
    EXPECT_NE(v["criterion"].get<std::string>().find("Goodway 1987"), std::string::npos);
    // and with a tolerance above the stray, nothing to note
    const auto wide = make_summary(hand_log(), done_meta(6.0));
    EXPECT_EQ(wide["verdict"]["result"], "pass");
    EXPECT_TRUE(wide["verdict"]["warnings"].empty()) << wide["verdict"].dump();
}

TEST(RunVerdict, FailsOnTheAxisAboveTheTolerance) {
    // GIVEN a tolerance of 0.5 mil: Y (0.7) is above it, X (0.4) and Z (0.2) are not
    const auto v = make_summary(hand_log(), done_meta(0.5))["verdict"];
    EXPECT_EQ(v["result"], "fail");
    const auto r = strings(v["reasons"]);
    ASSERT_EQ(r.size(), 1u) << v.dump();
    EXPECT_NE(r[0].find("on Y reaches 0.7 mil"), std::string::npos) << r[0];
    EXPECT_NE(r[0].find("tolerance 0.5 mil"), std::string::npos) << r[0];
}

TEST(RunVerdict, FailsWhenTheRunDidNotCompleteOrWaypointsAreOutOfOrder) {
    {
        RunMeta m = done_meta(1.0);
        m.outcome = "timeout";
        m.message = "gave up after 2 s";
        const auto r = strings(make_summary(hand_log(), m)["verdict"]["reasons"]);
        ASSERT_EQ(r.size(), 1u);
        EXPECT_NE(r[0].find("outcome timeout (gave up after 2 s)"), std::string::npos) << r[0];
    }
    {
        LogContents log = hand_log();
        log.done_order = {1, 0};
        const auto v = make_summary(log, done_meta(1.0))["verdict"];
        EXPECT_EQ(v["result"], "fail");
        const auto r = strings(v["reasons"]);
        ASSERT_EQ(r.size(), 1u);
        EXPECT_NE(r[0].find("waypoint 1 was done in place 0"), std::string::npos) << r[0];
    }
    {
        LogContents log = hand_log();
        log.done_order = {0};
        const auto r = strings(make_summary(log, done_meta(1.0))["verdict"]["reasons"]);
        ASSERT_EQ(r.size(), 1u);
        EXPECT_NE(r[0].find("only 1 of 2 waypoints"), std::string::npos) << r[0];
    }
}

// ---------------------------------------------------------------------------------------------
// The drive per joint (summary.json): copper loss, peak current, the drive voltage's sign changes.

// GIVEN 1000 ticks of 50 us (0.05 s) with motors of R = 0.91, 0.5 and 2.0 ohm recorded in the
// run record: joint 1 at a constant 2 A driven +12 V throughout; joint 2 at 0 A driven +, +, 0,
// -, -, + on its first six ticks and 0 V after; joint 3 at -3 A for the first 500 ticks, 0 after.
LogContents drive_log() {
    LogContents log;
    log.info.path = "hand";
    log.info.robot = "cartesian";
    log.info.options_json =
        R"({"motors": {"r_ohm": [0.91, 0.5, 2.0]}, "servo": {"vsat_v": [150, 150, 150]}})";
    Trace &t = log.trace;
    t.tick_s = 50e-6;
    const double v2[6] = {5.0, 12.0, 0.0, -12.0, -0.5, 3.0};
    for (uint64_t k = 0; k < 1000; k++) {
        TraceSample s;
        s.tick = k;
        s.t = static_cast<double>(k) * t.tick_s;
        s.current_a = {2.0, 0.0, k < 500 ? -3.0 : 0.0};
        // joint 3: a dither of +-1 V (inside +-1 % of VSAT) for 100 ticks
        s.volt = {12.0, k < 6 ? v2[k] : 0.0, k < 100 ? (k % 2 != 0 ? -1.0 : 1.0) : 0.0};
        t.samples.push_back(s);
    }
    log.ticks = 1000;
    log.final_state = "done";
    return log;
}

TEST(RunDrive, CopperLossPeakCurrentAndSignChangesMatchTheHandCalculation) {
    const auto j = make_summary(drive_log(), done_meta(1.0));
    // THEN (hand calculation, rectangle rule, dt = 50 us) joint 1: 2^2 x 0.91 ohm (Goodway 1987,
    // Table 3.1's R) x 0.05 s = 0.182 J; joint 2: no current, 0 J; joint 3: 3^2 x 2 ohm x 500 x
    // 50 us = 0.45 J.
    const auto cl = j["copper_loss_j"].get<std::vector<double>>();
    ASSERT_EQ(cl.size(), 3u);
    EXPECT_NEAR(cl[0], 0.182, 1e-12);
    EXPECT_EQ(cl[1], 0.0);
    EXPECT_NEAR(cl[2], 0.45, 1e-12);
    EXPECT_EQ(j["peak_current_a"], nlohmann::json({2.0, 0.0, 3.0}));
    // and +, +, 0, -, -, + is two changes (the zero skipped), 40 per s over the 0.05 s run; a
    // constant sign none; 100 alternating ticks 99
    EXPECT_EQ(j["drive_sign_changes"], nlohmann::json({0, 2, 99}));
    const auto ps = j["drive_sign_changes_per_s"].get<std::vector<double>>();
    ASSERT_EQ(ps.size(), 3u);
    EXPECT_EQ(ps[0], 0.0);
    EXPECT_NEAR(ps[1], 40.0, 1e-9);
    EXPECT_NEAR(ps[2], 99 / 0.05, 1e-9);
    // and through the +-1.5 V band (1 % of VSAT): 5, 12, 0, -12, -0.5, 3 reverses twice (-0.5 is
    // inside the band), the +-1 V dither never
    EXPECT_EQ(j["drive_reversals"], nlohmann::json({0, 2, 0}));
    EXPECT_NEAR(j["drive_reversals_per_s"][1].get<double>(), 40.0, 1e-9);
}

TEST(RunDrive, ASampleStandsForTheTicksUntilTheNextOne) {
    // GIVEN a trace sampled at ticks 0 and 2 of 4 (decimated, or a recording with a gap): 1 A,
    // then 2 A, R = 0.91 ohm
    LogContents log = drive_log();
    log.trace.samples.resize(2);
    log.trace.samples[0].current_a = {1.0, 0.0, 0.0};
    log.trace.samples[1].tick = 2;
    log.trace.samples[1].current_a = {2.0, 0.0, 0.0};
    log.ticks = 4;
    // THEN each current holds until the next sample: (1 x 2 + 4 x 2) x 0.91 x 50 us
    const auto j = make_summary(log, done_meta(1.0));
    EXPECT_NEAR(j["copper_loss_j"][0].get<double>(), 10 * 0.91 * 50e-6, 1e-15);
}

TEST(RunDrive, NoMotorsRecordedNoCopperLossButTheRest) {
    // GIVEN a run record without "motors" (a log from before they were recorded)
    LogContents log = drive_log();
    log.info.options_json = "{}";
    const auto j = make_summary(log, done_meta(1.0));
    // THEN the copper loss is null per joint (no guess at R), the rest as measured
    EXPECT_EQ(j["copper_loss_j"].dump(), "[null,null,null]"); // as summary.json has it
    EXPECT_EQ(j["peak_current_a"], nlohmann::json({2.0, 0.0, 3.0}));
    EXPECT_EQ(j["drive_sign_changes"], nlohmann::json({0, 2, 99}));
    // and no VSAT recorded: no band, so no reversals (null)
    EXPECT_EQ(j["drive_reversals"].dump(), "[null,null,null]");
}

TEST(RunVerdict, ToleranceMustBeFiniteAndPositive) {
    for (double bad : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
        try {
            check_tolerance_mil(bad);
            ADD_FAILURE() << bad << ": accepted";
        } catch (const std::invalid_argument &e) {
            EXPECT_EQ(std::string(e.what()).rfind("--tolerance: ", 0), 0u) << e.what();
        }
    }
    EXPECT_NO_THROW(check_tolerance_mil(1e-3));
    EXPECT_NO_THROW(check_tolerance_mil(kDefaultToleranceMil));
}

// ---------------------------------------------------------------------------------------------
// Output directories: a run never leaves a previous run's files beside its own.

void touch(const fs::path &p) {
    std::ofstream(p) << "old";
}

std::vector<std::string> listing(const fs::path &dir) {
    std::vector<std::string> v;
    for (const auto &e : fs::recursive_directory_iterator(dir)) {
        v.push_back(fs::relative(e.path(), dir).string());
    }
    std::sort(v.begin(), v.end());
    return v;
}

TEST(RunOutputDir, APreviousRunsFilesAreRemovedOthersKept) {
    TempDir d;
    // GIVEN a previous run with its report (an articulated one: joint figures), temporaries of
    // an interrupted write, a file of the user's and a report rendered into a subdirectory
    for (const char *f :
         {"run.lcmlog", "run.lcmlog.part", "trace.csv", "summary.json", "plant.json", "pil.json",
          "index.html", "path_error.png", "path_error.csv", "joint_path_error.png",
          "view3d.png.tmp", "notes.txt"}) {
        touch(d.path / f);
    }
    fs::create_directories(d.path / "from-log");
    touch(d.path / "from-log" / "index.html");
    // WHEN a new run prepares it
    const auto removed = prepare_run_dir(d.path.string());
    // THEN only the user's file and the subdirectory are left
    EXPECT_EQ(listing(d.path),
              (std::vector<std::string>{"from-log", "from-log/index.html", "notes.txt"}));
    EXPECT_EQ(removed.size(), 11u);
}

TEST(RunOutputDir, ANonEmptyDirectoryThatIsNoPfrRunsIsRefusedUntouched) {
    TempDir d;
    // A directory of somebody else's (named by its foreign file), and one of only report files
    // (no run in it: named by its first file): both refused, nothing removed.
    struct Case {
        std::vector<std::string> files;
        std::string named;
    };
    for (const Case &c : {Case{{"notes.txt", "index.html"}, "notes.txt"},
                          Case{{"index.html", "drive.png"}, "drive.png"}}) {
        fs::remove_all(d.path);
        fs::create_directories(d.path);
        for (const auto &f : c.files) {
            touch(d.path / f);
        }
        const auto before = listing(d.path);
        try {
            prepare_run_dir(d.path.string(), "--out");
            ADD_FAILURE() << "accepted";
        } catch (const std::invalid_argument &e) {
            const std::string msg = e.what();
            EXPECT_EQ(msg.rfind("--out: " + d.path.string(), 0), 0u) << msg;
            EXPECT_NE(msg.find("not a pfr run's directory"), std::string::npos) << msg;
            EXPECT_NE(msg.find(c.named), std::string::npos) << msg;
        }
        EXPECT_EQ(listing(d.path), before);
    }
}

TEST(RunOutputDir, NewEmptyOrOnlySubdirectoriesAreAccepted) {
    TempDir d;
    EXPECT_TRUE(prepare_run_dir((d.path / "new").string()).empty());
    EXPECT_TRUE(fs::is_empty(d.path / "new"));
    // make demo runs out/demo/articulated first, then the cartesian circle into out/demo
    fs::create_directories(d.path / "nested" / "articulated");
    touch(d.path / "nested" / "articulated" / "summary.json");
    touch(d.path / "nested" / ".pfr-write-test.12345"); // a crashed probe: not a reason to refuse
    EXPECT_TRUE(prepare_run_dir((d.path / "nested").string()).empty());
    EXPECT_TRUE(fs::exists(d.path / "nested" / "articulated" / "summary.json"));
}

} // namespace
} // namespace pfr::run
