// `pfr path` end to end: --list, --json shape, --csv, --help, and the bad-input corpus (exit 2,
// the expected message, no partial --csv file).
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct CliRun {
    int status = -1;
    std::string out, err;
};

std::string slurp(const fs::path &p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

fs::path scratch(const std::string &tag) {
    const auto *info = testing::UnitTest::GetInstance()->current_test_info();
    return fs::path(testing::TempDir()) /
           ("pfr-cli-" + std::string(info->name()) + "-" + tag + "-" + std::to_string(::getpid()));
}

// Runs `pfr <args>` (args already shell-quoted where needed).
CliRun pfr(const std::string &args) {
    const fs::path out = scratch("stdout"), err = scratch("stderr");
    const std::string cmd = std::string("'") + PFR_CLI + "' " + args + " >'" + out.string() +
                            "' 2>'" + err.string() + "'";
    const int rc = std::system(cmd.c_str());
    CliRun r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
}

// Value of "key":<integer> in a JSON text, or -1.
long json_int(const std::string &j, const std::string &key) {
    const auto at = j.find("\"" + key + "\":");
    return at == std::string::npos ? -1 : std::stol(j.substr(at + key.size() + 3));
}

} // namespace

TEST(PathCli, HelpDescribesOptions) {
    const CliRun r = pfr("path --help");
    EXPECT_EQ(r.status, 0);
    for (const char *opt :
         {"--list", "--json", "--csv", "--scale", "--limit", "NAME", "explicit"}) {
        EXPECT_NE(r.out.find(opt), std::string::npos) << opt << "\n" << r.out;
    }
}

TEST(PathCli, ListShowsTheSevenThesisPaths) {
    const CliRun r = pfr("path --list");
    ASSERT_EQ(r.status, 0) << r.err;
    std::size_t last = 0;
    for (const char *name :
         {"linear-1", "linear-2", "circle", "helix-1", "helix-2", "linear-3", "sinusoid"}) {
        const auto at = r.out.find(std::string(name) + " ");
        ASSERT_NE(at, std::string::npos) << name << "\n" << r.out;
        EXPECT_GE(at, last) << "Table 7.1 order";
        last = at;
    }
}

// Issue 16 finding 9: `pfr path --list circle` and `--csv ''` were ignored silently: bad input.
TEST(PathCli, ListWithANameAndAnEmptyCsvAreBadInput) {
    CliRun r = pfr("path --list circle");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.err.find("--list"), std::string::npos) << r.err;
    r = pfr("path circle --csv ''");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.err.find("--csv: give a file name"), std::string::npos) << r.err;
}

TEST(PathCli, JsonShape) {
    const CliRun r = pfr("path helix-1 --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string &j = r.out;
    const long points = json_int(j, "points");
    EXPECT_EQ(points, 229);
    EXPECT_NE(j.find("\"max_step_in\":[0.05"), std::string::npos);
    const auto wp = j.find("\"waypoints_in\":[[");
    ASSERT_NE(wp, std::string::npos);
    // points arrays of 3 inside waypoints: count the "],[" separators.
    const std::string tail = j.substr(wp);
    std::size_t n = 1;
    for (auto at = tail.find("],["); at != std::string::npos; at = tail.find("],[", at + 1)) {
        ++n;
    }
    EXPECT_EQ(static_cast<long>(n), points);
    EXPECT_EQ(j.front(), '{');
    EXPECT_EQ(j.substr(j.size() - 2), "}\n");
}

TEST(PathCli, SummaryAndCsv) {
    const fs::path csv = scratch("out.csv");
    const CliRun r = pfr("path circle --csv '" + csv.string() + "'");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("points    503"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("max step"), std::string::npos);
    EXPECT_NE(r.out.find("bbox"), std::string::npos);
    const std::string text = slurp(csv);
    EXPECT_EQ(text.rfind("segment,x,y,z\n", 0), 0u);
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 504);
    fs::remove(csv);
    for (const auto &e : fs::directory_iterator(csv.parent_path())) {
        EXPECT_EQ(e.path().string().find(csv.filename().string() + ".tmp"), std::string::npos);
    }
}

TEST(PathCli, ScaleAndLimitOptions) {
    CliRun r = pfr("path circle --scale 0.5 --json");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("\"bbox_in\":{\"min\":[0,0,0],\"max\":[0.5,"), std::string::npos)
        << r.out.substr(0, 300);
    r = pfr("path circle --scale 2 --limit --json");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_GT(json_int(r.out, "limited"), 0);
    r = pfr("path circle --scale -1");
    EXPECT_EQ(r.status, 2);
}

// --max-points is held to the same 10^7 limit as the file's max_points.
TEST(PathCli, MaxPointsOptionLimited) {
    CliRun r = pfr("path circle --max-points 10000001");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("max_points: must be at most 10000000, not 10000001"), std::string::npos)
        << r.err;
    r = pfr("path circle --max-points 503");
    EXPECT_EQ(r.status, 0) << r.err;
    r = pfr("path circle --max-points 502");
    EXPECT_EQ(r.status, 2);
}

TEST(PathCli, MissingOrUnknownPath) {
    CliRun r = pfr("path");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("give a path NAME or FILE"), std::string::npos) << r.err;
    r = pfr("path no-such-path");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("unknown path 'no-such-path'"), std::string::npos) << r.err;
}

TEST(PathCli, BadCorpusExitsTwoWithMessageAndNoCsv) {
    std::vector<fs::path> files;
    for (const auto &e : fs::directory_iterator(PFR_TEST_BAD_DIR)) {
        if (e.path().extension() == ".toml") {
            files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());
    ASSERT_GE(files.size(), 20u);
    for (const fs::path &f : files) {
        SCOPED_TRACE(f.filename().string());
        fs::path exp = f;
        exp.replace_extension(".expected");
        std::ifstream in(exp);
        std::string first;
        std::getline(in, first);
        const fs::path csv = scratch(f.stem().string() + ".csv");
        const CliRun r = pfr("path '" + f.string() + "' --csv '" + csv.string() + "'");
        EXPECT_EQ(r.status, 2) << r.err;
        EXPECT_NE(r.err.find(first), std::string::npos)
            << "stderr: " << r.err << "\nexpected: " << first;
        EXPECT_EQ(r.err.rfind("pfr: ", 0), 0u) << r.err;
        EXPECT_TRUE(r.out.empty()) << r.out;
        EXPECT_FALSE(fs::exists(csv)) << "partial --csv output left behind";
    }
}

// A 50,000-character constant name crashed `pfr path` (SIGSEGV, a recursive std::regex_match);
// 800 chained constants took 47 s. Now: exit 2 naming the file, line and key; the chain of 5000
// resolves.
TEST(PathCli, HostileConstantsExitTwoOrResolve) {
    const fs::path f = scratch("long.toml");
    std::ofstream(f) << "[constants]\n"
                     << std::string(50000, 'n')
                     << " = 1\n[[segment]]\nkind = \"line\"\nto = \"home\"\n";
    CliRun r = pfr("path '" + f.string() + "'");
    EXPECT_EQ(r.status, 2) << r.err.substr(0, 300);
    EXPECT_NE(r.err.find(f.string() +
                         ":2: constants.nnnnnnnnnnnnnnnn...: a constant's name must be "
                         "at most 64 characters, not 50000"),
              std::string::npos)
        << r.err.substr(0, 300);
    EXPECT_LT(r.err.size(), 400u) << "the name is not echoed in full";

    std::string chain = "[constants]\n";
    for (int i = 0; i < 5000; ++i) {
        chain += "c" + std::to_string(i) + " = \"c" + std::to_string(i + 1) + "+0\"\n";
    }
    chain += "c5000 = 0.5\n[[segment]]\nkind = \"line\"\nto = [\"c0\", \"c0\", 0]\n";
    std::ofstream(f) << chain;
    r = pfr("path '" + f.string() + "' --json");
    EXPECT_EQ(r.status, 0) << r.err.substr(0, 300);
    EXPECT_NE(r.out.find("\"bbox_in\":{\"min\":[0,0,0],\"max\":[0.5,0.5,0]}"), std::string::npos)
        << r.out.substr(0, 300);
    fs::remove(f);
}

// GIVEN a shipped path and the articulated robot, WHEN `pfr path NAME --robot articulated --json`
// THEN it prints the joint waypoints (one per waypoint, CP3 in [0, pi]), the largest joint step
// per joint, a round trip tip -> joints -> tip of at most 1e-12 in and the direct conversion; a
// path through the arm's centre is rejected naming the waypoint (exit 2) unless --no-keep-out.
TEST(PathCli, ArticulatedJointsJson) {
    const CliRun r = pfr("path circle --robot articulated --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto &joints = j.at("joints");
    EXPECT_EQ(joints.at("robot"), "articulated");
    ASSERT_EQ(joints.at("waypoints_q_rad").size(), j.at("points").get<size_t>());
    EXPECT_LE(joints.at("roundtrip_error_in").get<double>(), 1e-12);
    for (const auto &q : joints.at("waypoints_q_rad")) {
        EXPECT_GE(q[2].get<double>(), 0.0);
        EXPECT_LE(q[2].get<double>(), M_PI + 1e-12);
    }
    const auto &step = joints.at("max_joint_step_rad");
    ASSERT_EQ(step.size(), 3u);
    for (size_t k = 0; k < 3; k++) {
        // Largest joint steps of the limited circle (pfr path circle --robot articulated,
        // measured 0.050, 0.190, 0.400 rad): nonzero, and far from a pi swing.
        EXPECT_GT(step[k].get<double>(), 0.0);
        EXPECT_LT(step[k].get<double>(), 1.0);
    }
    EXPECT_EQ(joints.at("direct_conversion_in").size(), j.at("points").get<size_t>());
    const CliRun bad = pfr("path linear-3 --robot articulated");
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.err.find("waypoint 168"), std::string::npos) << bad.err;
    EXPECT_EQ(pfr("path linear-3 --robot articulated --no-keep-out").status, 0);
}

// Issue 16 finding 9: a file's control bytes (here ESC sequences that clear the screen and colour
// it, and a bell) reached the terminal as they were, in the messages that quote them. Written
// \xNN now; the message still names the file, line and key.
TEST(PathCli, ControlBytesFromAFileAreEscapedInMessages) {
    const fs::path f = scratch("esc.toml");
    {
        std::ofstream o(f);
        o << "[[segment]]\nkind = \"expl\\u001b[2J\\u0007icit\"\n";
    }
    const CliRun r = pfr("path '" + f.string() + "'");
    fs::remove(f);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\x07'), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(":2: segment[1].kind: unknown segment kind 'expl\\x1b[2J\\x07icit'"),
              std::string::npos)
        << r.err;
}
