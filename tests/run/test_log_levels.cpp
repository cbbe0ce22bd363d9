// What a run keeps (issue 15): --log full|commands|none and --trace decimated|full|none. A
// commands log holds no truth; read_log replays the plant from its commands and must give the
// full log's trace bit for bit, or refuse the log. In-process SIL runs with real logs on disk.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>
#include <vector>

#include "pfr/run/args.hpp"
#include "pfr/run/eventlog.hpp"
#include "pfr/run/finish.hpp"
#include "pfr/run/outputs.hpp"
#include "pfr/run/sil.hpp"

namespace fs = std::filesystem;
using namespace pfr::run;

namespace {

struct TempDir {
    fs::path path;
    explicit TempDir(const std::string &name) {
        path =
            fs::temp_directory_path() / ("pfr-loglevels-" + name + "-" + std::to_string(getpid()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
};

// A SIL run as `pfr run` makes it: OUT/run.lcmlog from log_run, then finish_run.
Finished run_to(const RunArgs &a, const FinishOptions &fo) {
    prepare_run_dir(a.out);
    return finish_run(a.out, run_sil_logged(a, make_spec(a), a.out), fo);
}

RunArgs args(const std::string &path, const std::string &robot, const std::string &log,
             const fs::path &out) {
    RunArgs a;
    a.path = path;
    a.robot = robot;
    a.log = log;
    a.run_id = 5;
    a.out = out.string();
    a.command_line = "test"; // the provenance differs otherwise (date aside, it is the same)
    return a;
}

std::vector<uint8_t> slurp(const fs::path &p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void spit(const fs::path &p, const std::vector<uint8_t> &b) {
    std::ofstream(p, std::ios::binary)
        .write(reinterpret_cast<const char *>(b.data()), static_cast<std::streamsize>(b.size()));
}

// One LCM event of a log file: where it starts, its channel, where its data starts and its size.
struct Event {
    size_t at;
    std::string channel;
    size_t data;
    size_t size;
};

uint32_t be32(const std::vector<uint8_t> &b, size_t at) {
    return (uint32_t{b[at]} << 24) | (uint32_t{b[at + 1]} << 16) | (uint32_t{b[at + 2]} << 8) |
           uint32_t{b[at + 3]};
}

// The events of a log, by LCM's framing (sync, event number, timestamp, channel and data length).
std::vector<Event> events(const std::vector<uint8_t> &b) {
    std::vector<Event> ev;
    size_t at = 0;
    while (at + 28 <= b.size()) {
        EXPECT_EQ(be32(b, at), 0xEDA1DA01u) << "sync word at " << at;
        const uint32_t cl = be32(b, at + 20);
        const uint32_t dl = be32(b, at + 24);
        ev.push_back({at,
                      std::string(b.begin() + static_cast<long>(at + 28),
                                  b.begin() + static_cast<long>(at + 28 + cl)),
                      at + 28 + cl, dl});
        at += 28 + cl + dl;
    }
    return ev;
}

size_t count(const std::vector<Event> &ev, const std::string &channel) {
    size_t n = 0;
    for (const auto &e : ev) {
        n += e.channel == channel ? 1 : 0;
    }
    return n;
}

void expect_same_trace(const LogContents &a, const LogContents &b) {
    ASSERT_EQ(a.trace.samples.size(), b.trace.samples.size());
    for (size_t i = 0; i < a.trace.samples.size(); i++) {
        const TraceSample &x = a.trace.samples[i];
        const TraceSample &y = b.trace.samples[i];
        // Bit for bit: the replayed plant is the run's (memcmp of each field's doubles).
        ASSERT_EQ(x.tick, y.tick);
        for (const auto f : {&TraceSample::joint_q, &TraceSample::joint_vel, &TraceSample::tip_in,
                             &TraceSample::tip_vel_in_s, &TraceSample::current_a,
                             &TraceSample::volt, &TraceSample::ref_q, &TraceSample::model_q}) {
            ASSERT_EQ(std::memcmp(&(x.*f), &(y.*f), sizeof(x.*f)), 0) << "tick " << x.tick;
        }
    }
    ASSERT_EQ(a.trace.advances.size(), b.trace.advances.size());
    for (size_t i = 0; i < a.trace.advances.size(); i++) {
        EXPECT_EQ(a.trace.advances[i].tick, b.trace.advances[i].tick);
        EXPECT_EQ(
            std::memcmp(&a.trace.advances[i].tip_in, &b.trace.advances[i].tip_in, sizeof(Vec3)), 0);
    }
}

class CommandsLog : public ::testing::TestWithParam<const char *> {};

TEST_P(CommandsLog, ReplaysTheFullLogsTruthBitForBit) {
    // GIVEN the same run logged in full and as commands only
    const std::string robot = GetParam();
    TempDir d("replay-" + robot);
    const std::string path = "linear-1";
    RunArgs af = args(path, robot, "full", d.path / "full");
    RunArgs ac = args(path, robot, "commands", d.path / "commands");
    af.no_keep_out = ac.no_keep_out = robot == "articulated";
    FinishOptions fo;
    fo.report = false;
    const Finished full = run_to(af, fo);
    const Finished cmds = run_to(ac, fo);
    // THEN the commands log has no truth and no sensor state, and is about a third of the size
    const auto fb = slurp(d.path / "full" / "run.lcmlog");
    const auto cb = slurp(d.path / "commands" / "run.lcmlog");
    const auto fe = events(fb);
    const auto ce = events(cb);
    EXPECT_EQ(count(fe, "PFR_TRUTH"), full.log.ticks);
    EXPECT_EQ(count(fe, "PFR_STATE"), full.log.ticks);
    EXPECT_EQ(count(ce, "PFR_TRUTH"), 0u);
    EXPECT_EQ(count(ce, "PFR_STATE"), 0u);
    EXPECT_EQ(count(ce, "PFR_COMMAND"), cmds.log.ticks);
    EXPECT_LT(static_cast<double>(cb.size()), 0.35 * static_cast<double>(fb.size()));
    EXPECT_EQ(full.log.level, "full");
    EXPECT_EQ(cmds.log.level, "commands");
    // AND its replayed truth is the full log's: every sample, every advance, both hashes (which
    // read_log checked against the run's own end record: it threw otherwise)
    EXPECT_EQ(cmds.log.ticks, full.log.ticks);
    EXPECT_EQ(cmds.log.command_hash, full.log.command_hash);
    EXPECT_EQ(cmds.log.log_hash, full.log.log_hash);
    EXPECT_EQ(cmds.log.end.log_hash, static_cast<int64_t>(cmds.log.log_hash));
    expect_same_trace(full.log, cmds.log);
    EXPECT_EQ(full.summary["peak_path_distance_mil"], cmds.summary["peak_path_distance_mil"]);
    EXPECT_EQ(full.summary["peak_path_error_in"], cmds.summary["peak_path_error_in"]);
}

INSTANTIATE_TEST_SUITE_P(Robots, CommandsLog, ::testing::Values("cartesian", "articulated"));

// A commands log as a SIL run of linear-1 writes it, and its events.
struct Logged {
    TempDir dir{"tamper"};
    std::vector<uint8_t> bytes;
    std::vector<Event> ev;
    Logged() {
        FinishOptions fo;
        fo.report = false;
        run_to(args("linear-1", "cartesian", "commands", dir.path / "run"), fo);
        bytes = slurp(dir.path / "run" / "run.lcmlog");
        ev = events(bytes);
    }
    std::string write(const std::vector<uint8_t> &b) const {
        const fs::path p = dir.path / "tampered.lcmlog";
        spit(p, b);
        return p.string();
    }
    const Event &nth(const std::string &channel, size_t n) const {
        for (const auto &e : ev) {
            if (e.channel == channel && n-- == 0) {
                return e;
            }
        }
        throw std::runtime_error("no such event");
    }
    // The log with the character `offset` bytes into the first `find` of its run-info record
    // set to `c` (the same length: the record still frames and decodes).
    std::vector<uint8_t> run_info_changed(const std::string &find, size_t offset, char c) const {
        auto b = bytes;
        const Event &ri = nth("PFR_RUN_INFO", 0);
        const std::string data(b.begin() + static_cast<long>(ri.data),
                               b.begin() + static_cast<long>(ri.data + ri.size));
        const size_t at = data.find(find);
        EXPECT_NE(at, std::string::npos) << find << " is not in the run-info record";
        if (at != std::string::npos) {
            b[ri.data + at + offset] = static_cast<uint8_t>(c);
        }
        return b;
    }
};

std::string log_error(const std::string &path) {
    try {
        read_log(path);
    } catch (const LogError &e) {
        return e.what();
    }
    return "";
}

TEST(CommandsLogTampered, AChangedVoltageIsRefusedAsAltered) {
    // GIVEN a commands log WHEN one command's voltage changes by one LSB (the replayed truth
    // follows it, so only the end record can tell)
    Logged l;
    auto b = l.bytes;
    const Event &c = l.nth("PFR_COMMAND", 100);
    b[c.data + 8 + 8 + 8 + 4 + 1 + 3] ^= 1; // fingerprint, utime, tick, run_id, num_joints, volt[0]
    // THEN read_log refuses it, naming the end record
    const std::string msg = log_error(l.write(b));
    EXPECT_NE(msg.find("PFR_RUN_END"), std::string::npos) << msg;
    EXPECT_NE(msg.find("altered"), std::string::npos) << msg;
}

TEST(CommandsLogTampered, AMissingTickCannotBeReplayed) {
    // GIVEN a commands log WHEN one tick's command is cut out
    Logged l;
    const Event &c = l.nth("PFR_COMMAND", 50);
    std::vector<uint8_t> b(l.bytes.begin(), l.bytes.begin() + static_cast<long>(c.at));
    b.insert(b.end(), l.bytes.begin() + static_cast<long>(c.data + c.size), l.bytes.end());
    // THEN read_log says which tick was due (the plant cannot be moved past it)
    const std::string msg = log_error(l.write(b));
    EXPECT_NE(msg.find("where tick 50 was due"), std::string::npos) << msg;
}

TEST(CommandsLogTampered, AReplayRecordThatIsNotARobotIsRefused) {
    // GIVEN a commands log whose run-info record's robot text is changed (same length: "[arm]"
    // becomes "[arm!", not TOML)
    Logged l;
    const auto b = l.run_info_changed("[arm]", 4, '!');
    // THEN read_log names the record and why it cannot replay the plant
    const std::string msg = log_error(l.write(b));
    EXPECT_NE(msg.find("PFR_RUN_INFO: a commands log whose plant cannot be replayed"),
              std::string::npos)
        << msg;
}

TEST(CommandsLogTampered, AnotherPlantIsNamedNotCalledAnAlteredCommand) {
    // GIVEN a commands log whose robot text has another motor (kt 14.4 -> 14.5 oz-in/A: what a
    // pfr with another plant model would replay), every command untouched
    Logged l;
    const auto b = l.run_info_changed("kt = 14.4", 8, '5');
    // THEN read_log says the replayed plant is not the run's, and which pfr wrote the log
    const std::string msg = log_error(l.write(b));
    EXPECT_NE(msg.find("the plant replayed from the commands does not give the run's truth"),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("the log's: " PFR_VERSION_STRING), std::string::npos) << msg;
}

TEST(LogNone, LeavesNoLogButTheSummaryAndTrace) {
    TempDir d("none");
    FinishOptions fo;
    fo.report = false;
    RunArgs a = args("linear-1", "cartesian", "none", d.path / "run");
    fo.keep_log = false;
    const Finished f = run_to(a, fo);
    EXPECT_FALSE(fs::exists(d.path / "run" / "run.lcmlog"));
    EXPECT_FALSE(fs::exists(d.path / "run" / "run.lcmlog.part"));
    EXPECT_TRUE(fs::exists(d.path / "run" / "summary.json"));
    EXPECT_TRUE(fs::exists(d.path / "run" / "trace.csv"));
    EXPECT_EQ(f.summary["outcome"], "done");
    EXPECT_EQ(finish_options(a, false).keep_log, false);
}

std::vector<std::string> lines(const fs::path &p) {
    std::ifstream f(p);
    std::vector<std::string> v;
    for (std::string s; std::getline(f, s);) {
        v.push_back(s);
    }
    return v;
}

TEST(TraceCsv, DecimatedKeepsEveryAdvanceAndTheEnds) {
    // GIVEN the circle (~30 k ticks, 505 waypoints) with the default trace and with every tick
    TempDir d("trace");
    FinishOptions dec;
    dec.report = false;
    FinishOptions full = dec;
    full.trace = "full";
    const Finished fd = run_to(args("circle", "cartesian", "commands", d.path / "dec"), dec);
    run_to(args("circle", "cartesian", "commands", d.path / "full"), full);
    const auto rows_d = lines(d.path / "dec" / "trace.csv");
    const auto rows_f = lines(d.path / "full" / "trace.csv");
    const auto &tr = fd.log.trace;
    ASSERT_GT(tr.samples.size(), kTraceCsvRows);
    // THEN full has one row per tick; decimated at most kTraceCsvRows plus the advances
    EXPECT_EQ(rows_f.size(), tr.samples.size() + 1);
    EXPECT_LE(rows_d.size(), kTraceCsvRows + tr.advances.size() + 2);
    EXPECT_GE(rows_d.size(), kTraceCsvRows / 2);
    // AND each decimated row is the full trace's row of its tick, the first and last among them,
    // and every advance's tick
    std::vector<uint64_t> ticks;
    for (size_t i = 1; i < rows_d.size(); i++) {
        const uint64_t t = std::stoull(rows_d[i].substr(0, rows_d[i].find(',')));
        ASSERT_EQ(rows_d[i], rows_f[t + 1]) << "tick " << t;
        ticks.push_back(t);
    }
    EXPECT_EQ(ticks.front(), 0u);
    EXPECT_EQ(ticks.back(), tr.samples.back().tick);
    for (const auto &adv : tr.advances) {
        EXPECT_TRUE(std::binary_search(ticks.begin(), ticks.end(), adv.tick))
            << "advance " << adv.index << " at tick " << adv.tick;
    }
}

TEST(TraceCsv, NoneWritesNoFile) {
    TempDir d("trace-none");
    FinishOptions fo;
    fo.report = false;
    fo.trace = "none";
    run_to(args("linear-1", "cartesian", "commands", d.path / "run"), fo);
    EXPECT_FALSE(fs::exists(d.path / "run" / "trace.csv"));
    EXPECT_TRUE(fs::exists(d.path / "run" / "summary.json"));
}

} // namespace
