// `pfr run` and `pfr report` from the outside: the verdict and --tolerance, --check's exit
// status, and output directories a previous run left (SIL only: no LCM, no namespace needed).
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kPfr = PFR_BIN;

// A fresh directory under /tmp, removed at the end unless the test failed (kept to look at).
class TempDir {
  public:
    TempDir() {
        char tmpl[] = "/tmp/pfr-test-verdict.XXXXXX";
        if (mkdtemp(tmpl) == nullptr) {
            throw std::runtime_error("mkdtemp failed");
        }
        path_ = tmpl;
    }
    ~TempDir() {
        if (::testing::Test::HasFailure()) {
            std::fprintf(stderr, "kept %s for inspection\n", path_.c_str());
            return;
        }
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    TempDir(const TempDir &) = delete;
    TempDir &operator=(const TempDir &) = delete;
    std::string operator/(const std::string &name) const { return path_ + "/" + name; }

  private:
    std::string path_;
};

std::string quote(const std::string &s) {
    std::string q = "'";
    for (char c : s) {
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
}

std::string slurp(const std::string &path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

struct Result {
    int status = -1;
    std::string out, err;
};

// pfr ARGS..., its exit status, stdout and stderr.
Result pfr(const std::vector<std::string> &args, const TempDir &tmp) {
    std::string cmd = quote(kPfr);
    for (const auto &a : args) {
        cmd += " " + quote(a);
    }
    const std::string out = tmp / "stdout", err = tmp / "stderr";
    cmd += " >" + quote(out) + " 2>" + quote(err);
    const int st = std::system(cmd.c_str());
    Result r;
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

nlohmann::json read_json(const std::string &path) {
    auto j = nlohmann::json::parse(slurp(path), nullptr, false);
    if (!j.is_object()) {
        ADD_FAILURE() << path << ": missing or not a JSON object";
        return nlohmann::json::object();
    }
    return j;
}

extern "C" char **environ;

// Starts `pfr ARGS...` (stdout and stderr to files in tmp); returns its pid.
pid_t start_pfr(const std::vector<std::string> &args, const TempDir &tmp) {
    std::vector<std::string> words = {kPfr};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char *> argv;
    for (auto &w : words) {
        argv.push_back(w.data());
    }
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    const std::string out = tmp / "stdout", err = tmp / "stderr";
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, kPfr.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    return rc == 0 ? pid : -1;
}

// Waits until FILE holds at least `bytes` (the run is well under way), up to 60 s.
bool wait_for_size(const std::string &file, std::uintmax_t bytes) {
    for (int i = 0; i < 6000; i++) {
        std::error_code ec;
        if (fs::exists(file, ec) && fs::file_size(file, ec) >= bytes) {
            return true;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
}

int exit_status_of(pid_t pid) {
    int st = 0;
    if (waitpid(pid, &st, 0) != pid) {
        return -1;
    }
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

// Starts a run long enough to interrupt (the circle at 0.1 s per point: 50 s simulated, 1 M
// ticks) into tmp/run and waits until its log holds 1 MB; its pid, or -1.
pid_t start_long_run(const TempDir &tmp) {
    const pid_t pid = start_pfr({"run", "circle", "--method", "velocity", "--interval", "0.1",
                                 "--no-report", "--out", tmp / "run"},
                                tmp);
    if (pid > 0 && !wait_for_size(tmp / "run/run.lcmlog.part", 1u << 20)) {
        kill(pid, SIGKILL);
        exit_status_of(pid);
        return -1;
    }
    return pid;
}

// GIVEN a SIL run under way WHEN it gets SIGINT (as from Ctrl-C) THEN it stops between ticks:
// exit 130, the log closed (run.lcmlog, no .part) and readable, the summary written with
// outcome interrupted and a failed verdict naming it.
TEST(RunInterruptCli, SigintStopsCleanlyWithExit130AndAClosedLog) {
    TempDir tmp;
    const pid_t pid = start_long_run(tmp);
    ASSERT_GT(pid, 0) << slurp(tmp / "stderr");
    kill(pid, SIGINT);
    EXPECT_EQ(exit_status_of(pid), 130) << slurp(tmp / "stderr");
    EXPECT_TRUE(fs::exists(tmp / "run/run.lcmlog"));
    EXPECT_FALSE(fs::exists(tmp / "run/run.lcmlog.part"));
    const auto s = read_json(tmp / "run/summary.json");
    EXPECT_EQ(s.value("outcome", std::string()), "interrupted");
    EXPECT_EQ(s.value("message", std::string()), "interrupted by SIGINT");
    EXPECT_EQ(s["verdict"].value("result", std::string()), "fail");
    EXPECT_GT(s.value("ticks", 0), 1000);
    EXPECT_LT(s.value("ticks", 0), 1000000);
    EXPECT_NE(slurp(tmp / "stderr").find("interrupted"), std::string::npos);
    const Result r = pfr({"report", tmp / "run", "--out", tmp / "rep"}, tmp);
    EXPECT_EQ(r.status, 0) << r.out << r.err;
}

// GIVEN a run killed outright (SIGKILL: no handler) THEN only run.lcmlog.part is left, and
// `pfr report` on the run's directory reports what it holds as an interrupted run.
TEST(RunInterruptCli, AKilledRunsPartLogIsReportedAsInterrupted) {
    TempDir tmp;
    const pid_t pid = start_long_run(tmp);
    ASSERT_GT(pid, 0) << slurp(tmp / "stderr");
    kill(pid, SIGKILL);
    EXPECT_EQ(exit_status_of(pid), 128 + SIGKILL);
    ASSERT_TRUE(fs::exists(tmp / "run/run.lcmlog.part"));
    EXPECT_FALSE(fs::exists(tmp / "run/summary.json"));
    const Result r = pfr({"report", tmp / "run", "--out", tmp / "rep"}, tmp);
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    const std::string html = slurp(tmp / "rep/index.html");
    EXPECT_NE(html.find("interrupted"), std::string::npos);
    EXPECT_NE(html.find("never closed"), std::string::npos);
    EXPECT_TRUE(fs::exists(tmp / "rep/path_error.png"));
}

// GIVEN two runs (position and velocity method) WHEN `pfr report A B` THEN one page compares
// them: the distance and the three planes overlaid (each series named after its run in the
// CSV), a table with each run's verdict, hash and a link to its own report; a missing run is
// bad input (exit 2) and nothing is written.
TEST(RunReportCompareCli, TwoRunsOnOnePage) {
    TempDir tmp;
    ASSERT_EQ(pfr({"run", "linear-1", "--out", tmp / "pos", "-q"}, tmp).status, 0);
    ASSERT_EQ(
        pfr({"run", "linear-1", "--method", "velocity", "--out", tmp / "vel", "-q", "--no-report"},
            tmp)
            .status,
        0);
    const Result r =
        pfr({"report", tmp / "pos", tmp / "vel/run.lcmlog", "--out", tmp / "cmp"}, tmp);
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    for (const char *f : {"compare_distance.png", "compare_plane_xy.png", "compare_plane_xz.png",
                          "compare_plane_yz.png", "compare_distance.csv", "index.html"}) {
        EXPECT_TRUE(fs::exists(tmp / ("cmp/" + std::string(f)))) << f;
    }
    const std::string csv = slurp(tmp / "cmp/compare_distance.csv");
    EXPECT_NE(csv.find("pos (sil)"), std::string::npos);
    EXPECT_NE(csv.find("vel (sil)"), std::string::npos);
    const std::string html = slurp(tmp / "cmp/index.html");
    for (const char *run : {"pos", "vel"}) {
        const auto sum = read_json(tmp / (std::string(run) + "/summary.json"));
        EXPECT_NE(html.find(sum.value("command_hash", std::string("?"))), std::string::npos);
    }
    EXPECT_NE(html.find("href=\"../pos/index.html\""), std::string::npos) << html;
    const Result bad = pfr({"report", tmp / "pos", tmp / "nowhere", "--out", tmp / "bad"}, tmp);
    EXPECT_EQ(bad.status, 2);
    EXPECT_FALSE(fs::exists(tmp / "bad/index.html"));
}

// GIVEN --json WHEN a run ends THEN stdout is exactly its summary.json (one JSON document, no
// summary or verdict lines), for scripts.
TEST(RunJsonCli, StdoutIsTheSummary) {
    TempDir tmp;
    const Result r = pfr({"run", "linear-1", "--json", "--no-report", "--out", tmp / "run"}, tmp);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto printed = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_TRUE(printed.is_object()) << r.out;
    EXPECT_EQ(printed, read_json(tmp / "run/summary.json"));
    EXPECT_EQ(printed["verdict"]["result"], "pass");
}

// GIVEN a SIL run WHEN its summary and report are read THEN they say which build ran it
// (the version `pfr --version` prints), when (UTC, ISO 8601), where (host) and how (the command
// line as typed), and carry the servo gains and motor parameters in their units; index.html
// lists the provenance before the configuration rows.
TEST(RunProvenanceCli, SummaryAndReportNameBuildDateHostCommand) {
    TempDir tmp;
    const Result v = pfr({"--version"}, tmp);
    ASSERT_EQ(v.status, 0);
    const Result r = pfr({"run", "linear-1", "--out", tmp / "run", "-q"}, tmp);
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    const auto s = read_json(tmp / "run/summary.json");
    const auto p = s["config"]["provenance"];
    const std::string version = p.value("pfr_version", std::string("?"));
    EXPECT_NE(v.out.find(version), std::string::npos) << v.out << " vs " << version;
    const std::string date = p.value("date_utc", std::string());
    ASSERT_EQ(date.size(), 20u) << date; // 2026-12-16T10:46:35Z
    EXPECT_EQ(date[4], '-');
    EXPECT_EQ(date[10], 'T');
    EXPECT_EQ(date.back(), 'Z');
    EXPECT_FALSE(p.value("host", std::string()).empty());
    EXPECT_EQ(p.value("command_line", std::string()),
              kPfr + " run linear-1 --out " + tmp / "run" + " -q");
    EXPECT_EQ(s["config"]["servo"]["k1"], nlohmann::json::array({0.6, 0.6, 0.6}));
    EXPECT_EQ(s["config"]["motors"]["r_ohm"], nlohmann::json::array({0.91, 0.91, 0.91}));
    const std::string html = slurp(tmp / "run/index.html");
    const auto at_version = html.find("pfr_version");
    const auto at_config = html.find("config.");
    ASSERT_NE(at_version, std::string::npos);
    ASSERT_NE(at_config, std::string::npos);
    EXPECT_LT(at_version, at_config);
    EXPECT_NE(html.find(date), std::string::npos);
    // The commands log's replay record (the robot file's whole text) is in the summary for a
    // reader, not a row of the page: the robot file's name and overrides are.
    EXPECT_TRUE(s["config"]["replay"]["robot_toml"].is_string());
    EXPECT_EQ(html.find("robot_toml"), std::string::npos);
    EXPECT_NE(html.find("config.robot_file"), std::string::npos);
    // The headline's drive rows: sign changes, then the reversals through +-1 % VSAT (chatter,
    // issue 14) with summary.json's counts.
    const auto at_sc = html.find("drive voltage sign changes");
    const auto at_rev = html.find("drive reversals through +-1 % VSAT");
    ASSERT_NE(at_sc, std::string::npos);
    ASSERT_NE(at_rev, std::string::npos);
    EXPECT_LT(at_sc, at_rev);
    const auto rev = s["drive_reversals"].get<std::vector<long long>>();
    ASSERT_EQ(rev.size(), 3u);
    EXPECT_NE(html.find(std::to_string(rev[0]), at_rev), std::string::npos);
}

// GIVEN the demo circle in SIL (position method, STEP, the thesis' VALMIN), WHEN it runs with
// the default tolerance (the thesis' 1 mil) and --check, THEN it exits 0 with a pass: its peak
// path error at advances (0.712 mil on Y at the time of writing) is within 1 mil on every axis.
// The distance between advances (4.36 mil) is above it and is noted, not failed.
TEST(RunVerdictCli, TheCirclePassesAtOneMil) {
    TempDir tmp;
    const Result r = pfr(
        {"run", "circle", "--mode", "sil", "--out", tmp / "run", "--no-report", "--check"}, tmp);
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    const auto s = read_json(tmp / "run/summary.json");
    EXPECT_EQ(s["tolerance_mil"].get<double>(), 1.0);
    const auto &v = s["verdict"];
    EXPECT_EQ(v["result"], "pass") << v.dump(2);
    EXPECT_TRUE(v["reasons"].empty()) << v.dump(2);
    const auto pe = s["peak_path_error_mil"].get<std::vector<double>>();
    ASSERT_EQ(pe.size(), 3u);
    for (double e : pe) {
        EXPECT_GT(e, 0.0);
        EXPECT_LE(e, 1.0);
    }
    const double peak = s["peak_path_distance_mil"].get<double>();
    const double rms = s["rms_path_distance_mil"].get<double>();
    std::printf("circle SIL: at advances [%.3f %.3f %.3f] mil; distance to path peak %.3f mil "
                "(t = %.5f s), rms %.3f mil; verdict %s\n",
                pe[0], pe[1], pe[2], peak, s["peak_path_distance_t_s"].get<double>(), rms,
                v["result"].get<std::string>().c_str());
    EXPECT_GT(rms, 0.0);
    EXPECT_LE(rms, peak);
    EXPECT_EQ(v["warnings"].size(), peak > 1.0 ? 1u : 0u) << v.dump(2);
    EXPECT_NE(r.out.find("verdict PASS at 1 mil"), std::string::npos) << r.out;
}

// GIVEN a tolerance of 0.1 mil, below the circle's at-advance error, WHEN it runs, THEN the
// verdict fails naming the error, pfr run exits 0 without --check and 3 (its own code) with it,
// and pfr report with the same tolerance opens its page with FAIL.
TEST(RunVerdictCli, ATenthOfAMilFailsAndCheckExitsThree) {
    TempDir tmp;
    Result r = pfr({"run", "circle", "--mode", "sil", "--out", tmp / "run", "--no-report",
                    "--tolerance", "0.1"},
                   tmp);
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    const auto s = read_json(tmp / "run/summary.json");
    EXPECT_EQ(s["tolerance_mil"].get<double>(), 0.1);
    EXPECT_EQ(s["outcome"], "done");
    const auto &v = s["verdict"];
    EXPECT_EQ(v["result"], "fail");
    ASSERT_FALSE(v["reasons"].empty());
    for (const auto &reason : v["reasons"]) {
        EXPECT_NE(reason.get<std::string>().find("path error at waypoint advances on "),
                  std::string::npos)
            << reason;
    }
    r = pfr({"run", "circle", "--mode", "sil", "--out", tmp / "run", "--no-report", "--tolerance",
             "0.1", "--check", "-q"},
            tmp);
    EXPECT_EQ(r.status, 3) << r.out << r.err;
    EXPECT_NE(r.out.find("verdict FAIL at 0.1 mil"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("--check"), std::string::npos) << r.err;

    r = pfr({"report", tmp / "run", "--out", tmp / "run/report", "--tolerance", "0.1"}, tmp);
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    const std::string html = slurp(tmp / "run/report/index.html");
    const size_t fail = html.find(">FAIL<");
    ASSERT_NE(fail, std::string::npos);
    EXPECT_LT(fail, html.find("<table")) << "the verdict comes first";
    EXPECT_NE(html.find("path error at waypoint advances on "), std::string::npos);
    // the raw files of the run, from the report's directory
    for (const char *f : {"run.lcmlog", "trace.csv", "summary.json"}) {
        EXPECT_NE(html.find("href=\"../" + std::string(f) + "\""), std::string::npos) << f;
    }
    // the path error figure's guides at the same tolerance: a tolerance series of 0.1 mil
    std::istringstream csv(slurp(tmp / "run/report/path_error.csv"));
    int guides = 0;
    for (std::string line; std::getline(csv, line);) {
        guides +=
            line.find("tolerance") != std::string::npos && line.find("0.1 mil") != std::string::npos
                ? 1
                : 0;
    }
    EXPECT_GT(guides, 0) << "no tolerance guide at 0.1 mil in path_error.csv";
}

TEST(RunVerdictCli, ABadToleranceIsExitTwoNamingTheOption) {
    TempDir tmp;
    ASSERT_EQ(pfr({"run", "linear-1", "--out", tmp / "good", "--no-report", "-q"}, tmp).status, 0);
    for (const char *bad : {"0", "-1", "nan", "inf", "abc"}) {
        for (const std::vector<std::string> &cmd :
             {std::vector<std::string>{"run", "linear-1", "--out", tmp / "bad", "--tolerance", bad},
              std::vector<std::string>{"report", tmp / "good", "--tolerance", bad}}) {
            const Result r = pfr(cmd, tmp);
            EXPECT_EQ(r.status, 2) << cmd[0] << " --tolerance " << bad << ": " << r.err;
            EXPECT_NE(r.err.find("--tolerance"), std::string::npos) << r.err;
        }
    }
    EXPECT_FALSE(fs::exists(tmp / "bad")) << "nothing run";
}

// GIVEN a run with its report in OUT, WHEN another path runs into OUT with --no-report, THEN
// none of the old report is left beside the new summary (issue 12: an index.html titled
// linear-1 beside a summary.json for circle), and the user's own file is.
TEST(RunVerdictCli, ANoReportRerunLeavesNoOldReport) {
    TempDir tmp;
    const std::string out = tmp / "out";
    ASSERT_EQ(pfr({"run", "linear-1", "--out", out, "-q"}, tmp).status, 0);
    ASSERT_TRUE(fs::exists(out + "/index.html"));
    ASSERT_TRUE(fs::exists(out + "/path_error.png"));
    std::ofstream(out + "/notes.txt") << "mine";
    const Result r = pfr({"run", "circle", "--out", out, "--no-report", "-q"}, tmp);
    ASSERT_EQ(r.status, 0) << r.err;
    std::vector<std::string> names;
    for (const auto &e : fs::directory_iterator(out)) {
        names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names,
              (std::vector<std::string>{"notes.txt", "run.lcmlog", "summary.json", "trace.csv"}));
    EXPECT_EQ(read_json(out + "/summary.json")["path"], "circle");
}

TEST(RunVerdictCli, ANonEmptyDirectoryOfSomebodyElsesIsRefused) {
    TempDir tmp;
    const std::string out = tmp / "theirs";
    fs::create_directories(out);
    std::ofstream(out + "/thesis.tex") << "x";
    const Result r = pfr({"run", "linear-1", "--out", out, "--no-report"}, tmp);
    EXPECT_EQ(r.status, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("--out: " + out), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("thesis.tex"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out + "/run.lcmlog"));
    EXPECT_TRUE(fs::exists(out + "/thesis.tex"));
}

// Issue 16 finding 9: options that were taken wrongly or ignored silently.
// GIVEN --drop nan (which CLI::Range lets through: NaN compares false) and --sensor-seed -1
// (which wrapped to 2^64 - 1), THEN each is bad input (exit 2) naming the option.
TEST(RunCliOptions, NanDropAndNegativeSeedAreBadInput) {
    TempDir tmp;
    for (const auto &[opt, value] : std::vector<std::pair<std::string, std::string>>{
             {"--drop", "nan"}, {"--dup", "nan"}, {"--sensor-seed", "-1"}}) {
        const Result r =
            pfr({"run", "linear-1", opt, value, "--no-report", "--out", tmp / "o"}, tmp);
        EXPECT_EQ(r.status, 2) << opt << " " << value << ": " << r.err;
        EXPECT_NE(r.err.find(opt), std::string::npos) << r.err;
    }
}

// GIVEN options that do nothing with the rest of the command (--drop in SIL, --tv with STEP,
// --interval with the position method), THEN the run goes on and says so on stderr, one warning
// each; a command where each acts warns of none.
TEST(RunCliOptions, OptionsThatDoNothingAreWarnedOf) {
    TempDir tmp;
    const Result r = pfr({"run", "linear-1", "--mode", "sil", "--drop", "0.1", "--tv", "0.002",
                          "--interval", "0.01", "--no-report", "-q", "--out", tmp / "o"},
                         tmp);
    EXPECT_EQ(r.status, 0) << r.err;
    for (const char *w : {"warning: --drop/--dup", "warning: --tv is", "warning: --interval is"}) {
        EXPECT_NE(r.err.find(w), std::string::npos) << w << " in: " << r.err;
    }
    const Result ok =
        pfr({"run", "linear-1", "--method", "velocity", "--excitation", "ramp", "--tv", "0.002",
             "--interval", "0.01", "--no-report", "-q", "--out", tmp / "p"},
            tmp);
    EXPECT_EQ(ok.status, 0) << ok.err;
    EXPECT_EQ(ok.err.find("warning:"), std::string::npos) << ok.err;
}

} // namespace
