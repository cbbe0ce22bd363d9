// pfr sweep: grid arithmetic and merge checks in-process; the CLI end to end (SIL only, no LCM).
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pfr/run/args.hpp"
#include "pfr/run/sweep.hpp"

namespace {

const std::string kPfr = PFR_BIN;

struct Out {
    int rc = -1;
    std::string text; // stdout and stderr
};

// Runs `pfr ARGS` (arguments without spaces or quotes: test-controlled) and captures its output.
Out pfr(const std::string &args) {
    Out o;
    FILE *p = popen((kPfr + " " + args + " 2>&1").c_str(), "r");
    if (p == nullptr) {
        return o;
    }
    char buf[4096];
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) {
        o.text.append(buf, n);
    }
    const int st = pclose(p);
    o.rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
    return o;
}

std::string slurp(const std::string &f) {
    std::ifstream in(f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

class TempDir {
  public:
    TempDir() {
        char t[] = "/tmp/pfr-test-sweep.XXXXXX";
        path_ = mkdtemp(t);
    }
    ~TempDir() {
        if (!::testing::Test::HasFailure()) {
            std::filesystem::remove_all(path_);
        }
    }
    std::string operator/(const std::string &n) const { return path_ + "/" + n; }

  private:
    std::string path_;
};

// A small interval grid: the circle at three intervals, STEP and RAMP (6 runs, ~0.3 s each).
const std::string kSmall = "sweep interval --intervals 0.008,0.004,0.002 -q";

// ---- in-process ----------------------------------------------------------------------------

TEST(SweepGrid, IndexesLastAxisFastestWithRepetitions) {
    pfr::run::SweepGrid g;
    g.base = {"circle"};
    g.axes = {{"excitation", {"step", "ramp"}}, {"interval", {"0.01", "0.02", "0.03"}}};
    g.runs_per_point = 2;
    g.seed_from = 7;
    ASSERT_EQ(g.size(), 12u);
    EXPECT_EQ(g.values_of(0), (std::vector<std::string>{"step", "0.01"}));
    EXPECT_EQ(g.values_of(1), (std::vector<std::string>{"step", "0.01"}));
    EXPECT_EQ(g.rep_of(1), 1);
    EXPECT_EQ(g.values_of(2), (std::vector<std::string>{"step", "0.02"}));
    EXPECT_EQ(g.values_of(11), (std::vector<std::string>{"ramp", "0.03"}));
    EXPECT_EQ(g.args_of(3), (std::vector<std::string>{"circle", "--excitation", "step",
                                                      "--interval", "0.02", "--sensor-seed", "8"}));
    pfr::run::SweepGrid r;
    r.base = {"circle"};
    r.axes = {{"servo.k1", {"0.5"}}, {"path", {"helix-1"}}};
    EXPECT_EQ(r.args_of(0), (std::vector<std::string>{"helix-1", "--set", "servo.k1=0.5"}));
    EXPECT_EQ(pfr::run::SweepGrid::from_json(g.to_json()).to_json(), g.to_json());
}

TEST(SweepShard, ParsesKOfNAndRefusesTheRest) {
    EXPECT_EQ(pfr::run::parse_shard("2/4"), (std::pair<std::size_t, std::size_t>{2, 4}));
    EXPECT_EQ(pfr::run::parse_shard("1/1"), (std::pair<std::size_t, std::size_t>{1, 1}));
    for (const char *bad :
         {"3/2", "0/0", "0/3", "1/0", "2", "/2", "2/", "a/b", "-1/2", "1/2x", "1//2"}) {
        EXPECT_THROW(pfr::run::parse_shard(bad), std::invalid_argument) << bad;
    }
}

TEST(SweepCheck, UnknownKeyEmptyOrBadValueNamed) {
    pfr::run::SweepGrid g;
    g.base = {"circle", "--method", "velocity"};
    const std::vector<std::pair<pfr::run::SweepAxis, std::string>> cases = {
        {{"no-such-option", {"1"}}, "no-such-option"},
        {{"interval", {}}, "no values"},
        {{"interval", {""}}, "empty"},
        {{"interval", {"abc"}}, "abc"},
        {{"excitation", {"sine"}}, "sine"},
        {{"servo.no_such_key", {"1"}}, "no_such_key"},
        {{"out", {"/tmp/x"}}, "out"},
    };
    for (const auto &[axis, word] : cases) {
        g.axes = {axis};
        try {
            pfr::run::check_grid(g);
            ADD_FAILURE() << axis.key << ": accepted";
        } catch (const std::invalid_argument &e) {
            EXPECT_NE(std::string(e.what()).find(word), std::string::npos)
                << axis.key << ": " << e.what();
        }
    }
}

// GIVEN two shards of a two-run grid whose rows have the drive metrics WHEN one shard's rows lose
// them (a sweep.json written by a pfr before them) THEN merge refuses the mix naming that shard;
// two old shards still merge (without the keys, their CSV cells empty), two new ones keep them.
TEST(SweepMerge, OldShardsReadableAMixRefused) {
    pfr::run::SweepGrid g;
    g.kind = "grid";
    g.base = {"circle"};
    g.axes = {{"interval", {"0.004", "0.008"}}};
    std::vector<pfr::run::SweepRow> rows(2);
    for (std::size_t i = 0; i < 2; i++) {
        rows[i].index = i;
        rows[i].outcome = "done";
        rows[i].verdict = "pass";
        rows[i].copper_loss_j = {1.5, 0.25, NAN};
        rows[i].peak_current_a = {10.0, 5.0, 1.0};
        rows[i].drive_sign_changes = {100, 7 + i, 0};
        rows[i].drive_sign_changes_per_s = {50.0, 3.5, 0.0};
    }
    auto shard = [&](std::size_t k, bool old) {
        auto j = pfr::run::sweep_json(g, {rows[k - 1]}, k, 2);
        if (old) {
            for (const char *key : {"copper_loss_j", "peak_current_a", "drive_sign_changes",
                                    "drive_sign_changes_per_s"}) {
                j["rows"][0].erase(key);
            }
        }
        return j;
    };
    const std::vector<std::string> names = {"s1/sweep.json", "s2/sweep.json"};
    const auto fresh = pfr::run::merge_sweeps({shard(1, false), shard(2, false)}, names);
    EXPECT_EQ(fresh.dump(), pfr::run::sweep_json(g, rows).dump()); // NaN != NaN: the bytes
    EXPECT_EQ(fresh["rows"][1]["drive_sign_changes"], nlohmann::json({100, 8, 0}));
    EXPECT_EQ(fresh["rows"][0]["copper_loss_j"].dump(), "[1.5,0.25,null]");
    try {
        pfr::run::merge_sweeps({shard(1, false), shard(2, true)}, names);
        ADD_FAILURE() << "a mix of old and new shards merged";
    } catch (const std::invalid_argument &e) {
        EXPECT_EQ(std::string(e.what()).rfind("s2/sweep.json: rows without copper_loss_j", 0), 0u)
            << e.what();
    }
    const auto old = pfr::run::merge_sweeps({shard(1, true), shard(2, true)}, names);
    EXPECT_FALSE(old["rows"][0].contains("copper_loss_j")) << old.dump();
    const auto csv = pfr::run::sweep_csv(g, pfr::run::rows_from_json(old));
    EXPECT_NE(csv.find(",copper_loss_x_j,"), std::string::npos) << csv;
    EXPECT_NE(csv.find(",,,,,,,,,,,,\n"), std::string::npos) << csv; // 12 empty cells per row
}

// ---- the CLI -------------------------------------------------------------------------------

// GIVEN the small interval grid WHEN run with --jobs 1 and --jobs 2 THEN sweep.json and sweep.csv
// are byte-identical; every run completed every waypoint once in order, and completion time
// obeys the thesis' law for the velocity method, points x interval (VI.D.2: "505 points at
// T = 0.008 s ... about 4.0 s"), within one interval (the first point goes in at t = 0, so the
// last completes at (points - 1) x T).
TEST(SweepCli, IntervalSameBytesWithOneOrTwoJobsAndTheCompletionLaw) {
    TempDir t;
    const auto a = pfr(kSmall + " --jobs 1 --out " + t / "j1");
    ASSERT_EQ(a.rc, 0) << a.text;
    const auto b = pfr(kSmall + " --jobs 2 --out " + t / "j2");
    ASSERT_EQ(b.rc, 0) << b.text;
    EXPECT_EQ(slurp(t / "j1/sweep.json"), slurp(t / "j2/sweep.json"));
    EXPECT_EQ(slurp(t / "j1/sweep.csv"), slurp(t / "j2/sweep.csv"));
    for (const char *f : {"interval.png", "interval.csv", "index.html"}) {
        EXPECT_TRUE(std::filesystem::exists(t / (std::string("j2/") + f))) << f;
    }
    const auto j = nlohmann::json::parse(slurp(t / "j1/sweep.json"));
    ASSERT_EQ(j["rows"].size(), 6u);
    for (const auto &r : j["rows"]) {
        EXPECT_EQ(r["outcome"], "done");
        EXPECT_TRUE(r["every_waypoint_once_in_order"].get<bool>());
        const double T = std::stod(r["set"]["interval"].get<std::string>());
        const double law = r["points"].get<double>() * T;
        EXPECT_NEAR(r["completion_time_s"].get<double>(), law, 1.001 * T) << r.dump();
    }
    // The table names every row.
    EXPECT_NE(a.text.find("ramp      0.002"), std::string::npos) << a.text;
}

// GIVEN the same grid in two shards WHEN merged THEN the outputs equal the unsharded sweep's,
// byte for byte; and merge refuses a missing shard, a shard given twice, another grid.
TEST(SweepCli, ShardsMergeToTheUnshardedBytes) {
    TempDir t;
    ASSERT_EQ(pfr(kSmall + " --jobs 2 --out " + t / "all").rc, 0);
    ASSERT_EQ(pfr(kSmall + " --shard 1/2 --out " + t / "s1").rc, 0);
    ASSERT_EQ(pfr(kSmall + " --shard 2/2 --out " + t / "s2").rc, 0);
    const auto s1 = nlohmann::json::parse(slurp(t / "s1/sweep.json"));
    EXPECT_EQ(s1["shard"], "1/2");
    EXPECT_EQ(s1["rows"].size(), 3u);
    const auto m = pfr("sweep merge " + t / "s2" + " " + t / "s1" + " --out " + t / "m");
    ASSERT_EQ(m.rc, 0) << m.text;
    EXPECT_EQ(slurp(t / "m/sweep.json"), slurp(t / "all/sweep.json"));
    EXPECT_EQ(slurp(t / "m/sweep.csv"), slurp(t / "all/sweep.csv"));

    auto missing = pfr("sweep merge " + t / "s1" + " --out " + t / "bad1");
    EXPECT_EQ(missing.rc, 2);
    EXPECT_NE(missing.text.find("missing shard(s) 2/2"), std::string::npos) << missing.text;
    auto twice = pfr("sweep merge " + t / "s1" + " " + t / "s1" + " --out " + t / "bad2");
    EXPECT_EQ(twice.rc, 2);
    EXPECT_NE(twice.text.find("given twice"), std::string::npos) << twice.text;
    ASSERT_EQ(pfr("sweep interval --intervals 0.008,0.004 -q --shard 2/2 --out " + t / "o2").rc, 0);
    auto other = pfr("sweep merge " + t / "s1" + " " + t / "o2" + " --out " + t / "bad3");
    EXPECT_EQ(other.rc, 2);
    EXPECT_NE(other.text.find("another grid"), std::string::npos) << other.text;
    auto none = pfr("sweep merge " + t / "nowhere" + " --out " + t / "bad4");
    EXPECT_EQ(none.rc, 2);
    for (const char *d : {"bad1", "bad2", "bad3", "bad4"}) {
        EXPECT_FALSE(std::filesystem::exists(t / (std::string(d) + "/sweep.json"))) << d;
    }
}

// GIVEN one grid point WHEN run by the sweep and by `pfr run` THEN the same ticks, peak errors
// and command hash (the sweep is `pfr run` in SIL, not a model of it).
TEST(SweepCli, RowEqualsPfrRun) {
    TempDir t;
    ASSERT_EQ(pfr("sweep grid circle --fix method=velocity --set interval=0.003 --set "
                  "excitation=ramp -q --out " +
                  t / "g")
                  .rc,
              0);
    ASSERT_EQ(pfr("run circle --method velocity --interval 0.003 --excitation ramp --no-report -q "
                  "--out " +
                  t / "r")
                  .rc,
              0);
    const auto row = nlohmann::json::parse(slurp(t / "g/sweep.json"))["rows"][0];
    const auto sum = nlohmann::json::parse(slurp(t / "r/summary.json"));
    EXPECT_EQ(row["command_hash"], sum["command_hash"]);
    EXPECT_EQ(row["ticks"], sum["ticks"]);
    EXPECT_EQ(row["peak_path_error_in"], sum["peak_path_error_in"]);
    EXPECT_EQ(row["completion_time_s"], sum["completion_time_s"]);
    // The row is summarised in memory, the run from its log: the same verdict and distances.
    EXPECT_EQ(row["verdict"], sum["verdict"]["result"]);
    EXPECT_EQ(row["peak_path_distance_in"], sum["peak_path_distance_in"]);
    EXPECT_EQ(row["rms_path_distance_in"], sum["rms_path_distance_in"]);
    EXPECT_EQ(row["every_waypoint_once_in_order"], sum["every_waypoint_once_in_order"]);
    // and the same drive metrics, per joint; the circle moves every joint (from home to z = 0.5,
    // then around in x and y), so each has a copper loss > 0 (R recorded: the robot file's).
    for (const char *k : {"copper_loss_j", "peak_current_a", "drive_sign_changes",
                          "drive_sign_changes_per_s", "drive_reversals_per_s"}) {
        ASSERT_TRUE(sum.contains(k)) << k;
        EXPECT_EQ(row[k], sum[k]) << k;
    }
    for (std::size_t j = 0; j < 3; j++) {
        EXPECT_GT(sum["copper_loss_j"][j].get<double>(), 0.0) << j;
        EXPECT_GT(sum["peak_current_a"][j].get<double>(), 0.0) << j;
        EXPECT_GT(sum["drive_sign_changes"][j].get<uint64_t>(), 0u) << j;
    }
    // The CSV has them too: copper_loss_x_j as %.6g of the row's.
    const std::string csv = slurp(t / "g/sweep.csv");
    EXPECT_NE(csv.find(",copper_loss_x_j,"), std::string::npos) << csv;
    char x[32];
    std::snprintf(x, sizeof x, ",%.6g,", row["copper_loss_j"][0].get<double>());
    EXPECT_NE(csv.find(x), std::string::npos) << x << " in " << csv;
}

// GIVEN a grid whose runs set --log or --trace WHEN it runs without --run-reports (no run keeps a
// log or a trace then) THEN it is bad input naming the options, before any run
TEST(SweepCli, LogAndTraceWithoutRunReportsAreRefused) {
    TempDir t;
    for (const char *grid : {"sweep grid linear-1 --set excitation=step,ramp --fix log=full -q",
                             "sweep grid linear-1 --set trace=full,none -q"}) {
        const auto r = pfr(std::string(grid) + " --out " + t / "o");
        EXPECT_EQ(r.rc, 2) << grid << "\n" << r.text;
        EXPECT_NE(r.text.find("--log, --trace"), std::string::npos) << r.text;
        EXPECT_NE(r.text.find("--run-reports"), std::string::npos) << r.text;
        EXPECT_FALSE(std::filesystem::exists(t / "o/sweep.json")) << grid;
    }
}

// GIVEN --run-reports WHEN a grid runs THEN each run leaves what `pfr run` leaves in
// runs/NNNN, index.html links each, and the rows are the ones without --run-reports (the
// in-memory summary and the log's agree); shards' runs/ are carried into the merge.
TEST(SweepCli, RunReportsLinkedAndRowsUnchanged) {
    TempDir t;
    const std::string grid = "sweep grid linear-1 --set excitation=step,ramp -q";
    ASSERT_EQ(pfr(grid + " --out " + t / "plain").rc, 0);
    const auto r = pfr(grid + " --run-reports --out " + t / "rep");
    ASSERT_EQ(r.rc, 0) << r.text;
    auto plain = nlohmann::json::parse(slurp(t / "plain/sweep.json"));
    auto rep = nlohmann::json::parse(slurp(t / "rep/sweep.json"));
    ASSERT_EQ(rep["rows"].size(), 2u);
    for (std::size_t i = 0; i < 2; i++) {
        const std::string dir = "rep/runs/000" + std::to_string(i);
        EXPECT_EQ(rep["rows"][i]["report"], "runs/000" + std::to_string(i) + "/index.html");
        for (const char *f : {"/run.lcmlog", "/trace.csv", "/summary.json", "/index.html"}) {
            EXPECT_TRUE(std::filesystem::exists(t / (dir + f))) << dir << f;
        }
        const auto sum = nlohmann::json::parse(slurp(t / (dir + "/summary.json")));
        EXPECT_EQ(sum["command_hash"], rep["rows"][i]["command_hash"]);
        rep["rows"][i].erase("report");
    }
    EXPECT_EQ(plain["rows"], rep["rows"]);
    const std::string index = slurp(t / "rep/index.html");
    EXPECT_NE(index.find("href=\"runs/0001/index.html\""), std::string::npos);
    EXPECT_EQ(slurp(t / "plain/index.html").find("runs/0001"), std::string::npos);

    ASSERT_EQ(pfr(grid + " --run-reports --shard 1/2 --out " + t / "s1").rc, 0);
    ASSERT_EQ(pfr(grid + " --run-reports --shard 2/2 --out " + t / "s2").rc, 0);
    ASSERT_EQ(pfr("sweep merge " + t / "s1" + " " + t / "s2" + " --out " + t / "m").rc, 0);
    EXPECT_EQ(slurp(t / "m/sweep.json"), slurp(t / "rep/sweep.json"));
    EXPECT_TRUE(std::filesystem::exists(t / "m/runs/0001/index.html"));
    EXPECT_TRUE(std::filesystem::exists(t / "m/runs/0000/summary.json"));
}

// GIVEN Table 4.2's ROBSIM1 rows WHEN swept THEN each row is `pfr step`'s time for that step
// (the same function, not a model of it), beside the thesis' (Table 4.2: X, 1.00 in: 40.5 ms);
// one or two jobs and two shards merged give the same bytes; the figure is written.
TEST(SweepCli, StepsOnTheSweepMachinery) {
    TempDir t;
    const std::string steps = "sweep steps --program ROBSIM1 -q";
    ASSERT_EQ(pfr(steps + " --jobs 1 --out " + t / "j1").rc, 0);
    ASSERT_EQ(pfr(steps + " --jobs 2 --out " + t / "j2").rc, 0);
    EXPECT_EQ(slurp(t / "j1/sweep.json"), slurp(t / "j2/sweep.json"));
    ASSERT_EQ(pfr(steps + " --shard 1/2 --out " + t / "s1").rc, 0);
    ASSERT_EQ(pfr(steps + " --shard 2/2 --out " + t / "s2").rc, 0);
    ASSERT_EQ(pfr("sweep merge " + t / "s1" + " " + t / "s2" + " --out " + t / "m").rc, 0);
    EXPECT_EQ(slurp(t / "m/sweep.json"), slurp(t / "j1/sweep.json"));
    for (const char *f : {"j1/steps.png", "j1/index.html", "m/steps.png", "j1/sweep.csv"}) {
        EXPECT_TRUE(std::filesystem::exists(t / f)) << f;
    }
    const auto j = nlohmann::json::parse(slurp(t / "j1/sweep.json"));
    ASSERT_EQ(j["rows"].size(), 18u); // 6 ROBSIM1 sizes x 3 axes
    const auto &row = j["rows"][0];
    EXPECT_EQ(row["set"]["step"], "ROBSIM1:1");
    EXPECT_EQ(row["set"]["axis"], "x");
    EXPECT_DOUBLE_EQ(row["thesis_s"].get<double>(), 40.5e-3);
    const auto step = pfr("step --axis x --size 1 --json");
    ASSERT_EQ(step.rc, 0) << step.text;
    const auto sj = nlohmann::json::parse(step.text);
    EXPECT_EQ(row["time_s"], sj["time_s"]) << step.text;
    EXPECT_EQ(pfr("sweep steps --program ROBSIM9 -q --out " + t / "bad").rc, 2);
}

// --points N: the waypoint ceil(k M / N) - 1 for k = 1..N (hand-computed for M = 10, N = 3:
// 3, 6, 9), so the last is kept; N > M is refused naming the file.
TEST(SweepPoints, SubsampleEvenlyKeepingTheLast) {
    std::vector<pfr::run::Vec3> w;
    for (int i = 0; i < 10; i++) {
        w.push_back({static_cast<double>(i), 0.0, 0.0});
    }
    const auto s = pfr::run::subsample_waypoints(w, 3, "p.toml");
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(s[0][0], 3.0);
    EXPECT_EQ(s[1][0], 6.0);
    EXPECT_EQ(s[2][0], 9.0);
    EXPECT_EQ(pfr::run::subsample_waypoints(w, 0, "p.toml").size(), 10u);
    EXPECT_EQ(pfr::run::subsample_waypoints(w, 10, "p.toml").size(), 10u);
    EXPECT_THROW(pfr::run::subsample_waypoints(w, 11, "p.toml"), std::invalid_argument);
    TempDir t;
    const auto r = pfr("run circle --points 50 --no-report -q --out " + t / "r");
    ASSERT_EQ(r.rc, 0) << r.text;
    const auto sum = nlohmann::json::parse(slurp(t / "r/summary.json"));
    EXPECT_EQ(sum["points"], 50);
    EXPECT_EQ(sum["config"]["points"], 50);
    const auto bad = pfr("run circle --points 100000 --no-report -q --out " + t / "b");
    EXPECT_EQ(bad.rc, 2);
    EXPECT_NE(bad.text.find("has only"), std::string::npos) << bad.text;
}

// GIVEN a grid where one value cannot finish (max-time shorter than the path) THEN that run is
// a row with its outcome and the sweep succeeds; GIVEN noise and two runs per point THEN the
// repetitions use different seeds (different command streams).
TEST(SweepCli, FailedRunIsARowAndRepetitionsDiffer) {
    TempDir t;
    const auto r = pfr("sweep grid linear-1 --set max-time=0.05,0 --set encoder-noise=1e-4 "
                       "--runs-per-point 2 --seed-from 3 -q --out " +
                       t / "g");
    ASSERT_EQ(r.rc, 0) << r.text;
    const auto rows = nlohmann::json::parse(slurp(t / "g/sweep.json"))["rows"];
    ASSERT_EQ(rows.size(), 4u);
    EXPECT_NE(rows[0]["outcome"], "done");
    EXPECT_FALSE(rows[0]["every_waypoint_once_in_order"].get<bool>());
    EXPECT_EQ(rows[2]["outcome"], "done");
    EXPECT_EQ(rows[3]["outcome"], "done");
    EXPECT_NE(rows[2]["command_hash"], rows[3]["command_hash"]);
    EXPECT_EQ(rows[3]["rep"], 1);
}

// Bad input: exit 2, the problem named, and no sweep.json written.
TEST(SweepCli, BadInputExitsTwoAndWritesNothing) {
    TempDir t;
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"sweep grid circle --set nonsense=1", "nonsense"},
        {"sweep grid circle --set interval=", "no values"},
        {"sweep grid circle --set interval=0.01,,0.02", "empty"},
        {"sweep grid circle --set interval=fast", "fast"},
        {"sweep interval --intervals 0.01,abc", "abc"},
        {"sweep interval --shard 3/2", "3/2"},
        {"sweep interval --shard 0/0", "0/0"},
        {"sweep valmin --valmins -1", "-1"},
        {"sweep vmii --lo 0.02 --hi 0.01", "lo"},
    };
    int i = 0;
    for (const auto &[args, word] : cases) {
        const std::string out = t / ("c" + std::to_string(i++));
        const auto r = pfr(args + " -q --out " + out);
        EXPECT_EQ(r.rc, 2) << args << ": " << r.text;
        EXPECT_NE(r.text.find(word), std::string::npos) << args << ": " << r.text;
        EXPECT_FALSE(std::filesystem::exists(out + "/sweep.json")) << args;
    }
}

// GIVEN the velocity method on linear-1 WHEN vmii bisects for a 2 mil bound THEN the interval it
// reports is under the bound and a run one resolution shorter, which it also tried, is over.
TEST(SweepCli, VmiiBracketsTheBound) {
    TempDir t;
    const auto r =
        pfr("sweep vmii --path linear-1 --excitation step --error 0.002 -q --out " + t / "v");
    ASSERT_EQ(r.rc, 0) << r.text;
    const auto j = nlohmann::json::parse(slurp(t / "v/sweep.json"));
    const double found = j["vmii"]["interval_s"].get<double>();
    const auto bracket = j["vmii"]["bracket_s"];
    ASSERT_GT(found, 0.0) << r.text;
    EXPECT_LE(bracket[1].get<double>() - bracket[0].get<double>(), 0.0005 + 1e-12);
    bool under = false, over = false;
    for (const auto &row : j["rows"]) {
        const double T = std::stod(row["set"]["interval"].get<std::string>());
        double peak = 0;
        for (const auto &e : row["peak_path_error_in"]) {
            peak = std::max(peak, e.get<double>());
        }
        if (std::fabs(T - found) < 1e-9) {
            under = peak < 0.002;
        }
        if (std::fabs(T - bracket[0].get<double>()) < 1e-9) {
            over = peak >= 0.002 || row["outcome"] != "done";
        }
    }
    EXPECT_TRUE(under);
    EXPECT_TRUE(over);
    EXPECT_EQ(j["vmii"]["runs"].get<std::size_t>(), j["rows"].size());
}

// GIVEN --servo ptos on a sweep and a grid axis servo=thesis,ptos
// WHEN they run
// THEN each PTOS row is `pfr run --servo ptos`'s run (same hash), and the grid's rows differ by
// profile: the option reaches every run.
TEST(SweepCli, ServoProfileReachesEveryRun) {
    TempDir t;
    ASSERT_EQ(
        pfr("sweep interval --servo ptos --intervals 0.003 --excitation ramp -q --out " + t / "i")
            .rc,
        0);
    ASSERT_EQ(pfr("sweep grid circle --fix method=velocity --fix interval=0.003 --fix "
                  "excitation=ramp --set servo=thesis,ptos -q --out " +
                  t / "g")
                  .rc,
              0);
    ASSERT_EQ(pfr("run circle --servo ptos --method velocity --interval 0.003 --excitation ramp "
                  "--no-report -q --out " +
                  t / "r")
                  .rc,
              0);
    const auto sum = nlohmann::json::parse(slurp(t / "r/summary.json"));
    const auto irow = nlohmann::json::parse(slurp(t / "i/sweep.json"))["rows"][0];
    const auto grows = nlohmann::json::parse(slurp(t / "g/sweep.json"))["rows"];
    ASSERT_EQ(grows.size(), 2u);
    EXPECT_EQ(irow["command_hash"], sum["command_hash"]);
    EXPECT_EQ(grows[1]["command_hash"], sum["command_hash"]);
    EXPECT_NE(grows[0]["command_hash"], grows[1]["command_hash"]);
    EXPECT_EQ(sum["config"]["firmware"]["profile"], 1);
}

} // namespace
