// The CLI's output files on a full device, a FIFO and a symbolic link (issue 16, finding 1):
// `pfr path circle --csv /dev/full` exited 0 and replaced the node with a plain file.
// SPDX-License-Identifier: MIT
#include "special_files.hpp"

#include <gtest/gtest.h>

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
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// The tests' directories, removed with everything in them when the program ends.
struct Cleanup {
    std::vector<fs::path> dirs;
    ~Cleanup() {
        for (const auto &d : dirs) {
            std::error_code ec;
            fs::remove_all(d, ec);
        }
    }
};

fs::path scratch_dir() {
    const auto *info = testing::UnitTest::GetInstance()->current_test_info();
    const fs::path d = fs::path(testing::TempDir()) / ("pfr-io-cli-" + std::string(info->name()) +
                                                       "-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    static Cleanup cleanup;
    cleanup.dirs.push_back(d);
    return d;
}

// Runs `pfr <args>` (args already shell-quoted), its output in files of `dir`.
CliRun pfr(const fs::path &dir, const std::string &args) {
    const fs::path out = dir / "cli.stdout", err = dir / "cli.stderr";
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

std::string q(const fs::path &p) {
    return "'" + p.string() + "'";
}

long lines(const std::string &s) {
    return static_cast<long>(std::count(s.begin(), s.end(), '\n'));
}

} // namespace

TEST(OutputCli, PathCsvOnFullDeviceFailsWithEnospc) {
    const fs::path d = scratch_dir();
    const fs::path full = pfr_test::char_device(d, 7);
    if (full.empty()) {
        GTEST_SKIP() << "no writable full device";
    }
    const CliRun r = pfr(d, "path circle --csv " + q(full));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--csv: " + full.string() + ": cannot write: No space left on device"),
              std::string::npos)
        << r.err;
    EXPECT_TRUE(pfr_test::is_char_device(full)) << full << " was replaced by a plain file";
}

TEST(OutputCli, PathCsvIntoFifoIsWrittenThrough) {
    const fs::path d = scratch_dir();
    const fs::path fifo = d / "waypoints.csv";
    CliRun r;
    const std::string got =
        pfr_test::read_fifo_while(fifo, [&] { r = pfr(d, "path circle --csv " + q(fifo)); });
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(got.rfind("segment,x,y,z\n", 0), 0u) << got.substr(0, 100);
    EXPECT_EQ(lines(got), 504); // the header and the circle's 503 waypoints
    EXPECT_TRUE(pfr_test::is_fifo(fifo)) << "the FIFO was replaced by a plain file";
}

TEST(OutputCli, PathCsvThroughSymlinkUpdatesTheTarget) {
    const fs::path d = scratch_dir();
    fs::create_directories(d / "keep");
    std::ofstream(d / "keep" / "circle.csv") << "old\n";
    fs::create_symlink("keep/circle.csv", d / "link.csv");
    const CliRun r = pfr(d, "path circle --csv " + q(d / "link.csv"));
    EXPECT_EQ(r.status, 0) << r.err;
    ASSERT_TRUE(fs::is_symlink(d / "link.csv")) << "the link was replaced";
    EXPECT_EQ(fs::read_symlink(d / "link.csv"), "keep/circle.csv");
    EXPECT_EQ(lines(slurp(d / "keep" / "circle.csv")), 504);
    for (const auto &e : fs::directory_iterator(d / "keep")) {
        EXPECT_EQ(e.path().filename(), "circle.csv") << "a temporary was left";
    }
}

// pfr report's files go through the same writer: a link in --out is followed, a full device
// fails the report with its error.
TEST(OutputCli, ReportOutFilesFollowLinksAndFailOnFullDevice) {
    const fs::path d = scratch_dir();
    CliRun r = pfr(d, "run linear-1 --out " + q(d / "run") + " --no-report -q");
    ASSERT_EQ(r.status, 0) << r.err;
    fs::create_directories(d / "rep");
    fs::create_directories(d / "pages");
    fs::create_symlink("../pages/index.html", d / "rep" / "index.html");
    r = pfr(d, "report " + q(d / "run") + " --out " + q(d / "rep"));
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(d / "rep" / "index.html")) << "the link was replaced";
    EXPECT_NE(slurp(d / "pages" / "index.html").find("<html"), std::string::npos);

    const fs::path full = pfr_test::char_device(d, 7);
    if (full.empty()) {
        GTEST_SKIP() << "no writable full device";
    }
    fs::create_directories(d / "rep2");
    fs::create_symlink(full, d / "rep2" / "index.html");
    r = pfr(d, "report " + q(d / "run") + " --out " + q(d / "rep2"));
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("index.html"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    EXPECT_TRUE(pfr_test::is_char_device(full));
    EXPECT_TRUE(fs::is_symlink(d / "rep2" / "index.html"));
}
