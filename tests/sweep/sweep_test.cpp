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

} // namespace
