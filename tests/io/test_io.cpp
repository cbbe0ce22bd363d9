// pfr::io::AtomicWriter, the one writer of output files (issue 16, finding 1: `pfr path --csv
// /dev/full` exited 0 and replaced the device node with a plain file; a FIFO or a symbolic link
// was replaced the same way). Regular files whole or not at all; devices and FIFOs written
// through with their errors; links followed, never replaced. The report's and the run's
// write_file_atomic are the same code.
// SPDX-License-Identifier: MIT
#include "pfr/common/atomic_write.hpp"
#include "pfr/report/render.hpp"
#include "pfr/run/outputs.hpp"
#include "special_files.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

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
    const fs::path d = fs::path(testing::TempDir()) /
                       ("pfr-io-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    static Cleanup cleanup;
    cleanup.dirs.push_back(d);
    return d;
}

std::string slurp(const fs::path &p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void spit(const fs::path &p, const std::string &text) {
    std::ofstream(p, std::ios::binary) << text;
}

// The names in `dir`, sorted, as one string "a b c".
std::string listing(const fs::path &dir) {
    std::vector<std::string> names;
    for (const auto &e : fs::directory_iterator(dir)) {
        names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    std::string s;
    for (const auto &n : names) {
        s += (s.empty() ? "" : " ") + n;
    }
    return s;
}

std::string big_text() {
    std::string s;
    for (int i = 0; i < 20000; ++i) {
        s += "row " + std::to_string(i) + ",0.5,0.25\n"; // > 64 KiB: more than one write
    }
    return s;
}

} // namespace

TEST(AtomicWrite, RegularFileCreatedAndReplacedWhole) {
    const fs::path d = scratch_dir();
    const std::string text = big_text();
    pfr::io::write_file_atomic((d / "a.csv").string(), text, ".part");
    EXPECT_EQ(slurp(d / "a.csv"), text);
    spit(d / "b.csv", "old");
    pfr::io::write_file_atomic((d / "b.csv").string(), std::string("new"));
    EXPECT_EQ(slurp(d / "b.csv"), "new");
    EXPECT_EQ(listing(d), "a.csv b.csv") << "no temporary left";
}

TEST(AtomicWrite, UncommittedWriterLeavesTheOldFile) {
    const fs::path d = scratch_dir();
    spit(d / "keep.json", "old");
    {
        pfr::io::AtomicWriter w((d / "keep.json").string(), ".part");
        w.write(big_text());
        EXPECT_TRUE(fs::exists(d / "keep.json.part"));
    } // destroyed without commit(), as when the writer throws half-way
    EXPECT_EQ(slurp(d / "keep.json"), "old");
    EXPECT_EQ(listing(d), "keep.json");
}

TEST(AtomicWrite, FullDeviceIsWrittenThroughAndFailsWithEnospc) {
    const fs::path d = scratch_dir();
    const fs::path full = pfr_test::char_device(d, 7);
    if (full.empty()) {
        GTEST_SKIP() << "no writable full device";
    }
    try {
        pfr::io::write_file_atomic(full.string(), big_text());
        ADD_FAILURE() << "no error writing " << full;
    } catch (const pfr::io::WriteError &e) {
        EXPECT_EQ(e.error(), ENOSPC);
        EXPECT_EQ(e.path(), full.string());
        EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos)
            << e.what();
    }
    EXPECT_TRUE(pfr_test::is_char_device(full)) << full << " was replaced";
    EXPECT_FALSE(fs::exists(full.string() + ".tmp"));
}

TEST(AtomicWrite, NullDeviceIsWrittenThrough) {
    const fs::path d = scratch_dir();
    const fs::path null = pfr_test::char_device(d, 3);
    if (null.empty()) {
        GTEST_SKIP() << "no writable null device";
    }
    pfr::io::write_file_atomic(null.string(), big_text());
    EXPECT_TRUE(pfr_test::is_char_device(null)) << null << " was replaced";
}

TEST(AtomicWrite, FifoIsWrittenThrough) {
    const fs::path d = scratch_dir();
    const std::string text = big_text();
    const fs::path fifo = d / "pipe.csv";
    std::string error;
    const std::string got = pfr_test::read_fifo_while(fifo, [&] {
        try {
            pfr::io::write_file_atomic(fifo.string(), text);
        } catch (const std::exception &e) {
            error = e.what();
        }
    });
    EXPECT_EQ(error, "");
    EXPECT_EQ(got.size(), text.size());
    EXPECT_TRUE(got == text);
    EXPECT_TRUE(pfr_test::is_fifo(fifo)) << "the FIFO was replaced";
    EXPECT_EQ(listing(d), "pipe.csv");
}

TEST(AtomicWrite, SymlinkTargetReplacedInItsDirectoryLinkKept) {
    const fs::path d = scratch_dir();
    fs::create_directories(d / "out");
    fs::create_directories(d / "store");
    spit(d / "store" / "real.csv", "old");
    fs::create_symlink("../store/real.csv", d / "out" / "link.csv");     // relative to the link
    fs::create_symlink(d / "out" / "link.csv", d / "out" / "link2.csv"); // a link to a link
    pfr::io::write_file_atomic((d / "out" / "link2.csv").string(), std::string("new"), ".part");
    EXPECT_TRUE(fs::is_symlink(d / "out" / "link.csv"));
    EXPECT_TRUE(fs::is_symlink(d / "out" / "link2.csv"));
    EXPECT_EQ(fs::read_symlink(d / "out" / "link.csv"), "../store/real.csv");
    EXPECT_EQ(slurp(d / "store" / "real.csv"), "new");
    EXPECT_EQ(listing(d / "out"), "link.csv link2.csv");
    EXPECT_EQ(listing(d / "store"), "real.csv");
}

TEST(AtomicWrite, DanglingSymlinkCreatesItsTarget) {
    const fs::path d = scratch_dir();
    fs::create_symlink("made.csv", d / "link.csv");
    pfr::io::write_file_atomic((d / "link.csv").string(), std::string("x"));
    EXPECT_TRUE(fs::is_symlink(d / "link.csv"));
    EXPECT_EQ(slurp(d / "made.csv"), "x");
}

TEST(AtomicWrite, SymlinkToFullDeviceFails) {
    const fs::path d = scratch_dir();
    const fs::path full = pfr_test::char_device(d, 7);
    if (full.empty()) {
        GTEST_SKIP() << "no writable full device";
    }
    fs::create_symlink(full, d / "link.csv");
    try {
        pfr::io::write_file_atomic((d / "link.csv").string(), std::string("x"));
        ADD_FAILURE() << "no error";
    } catch (const pfr::io::WriteError &e) {
        EXPECT_EQ(e.error(), ENOSPC);
        EXPECT_NE(std::string(e.what()).find("a symbolic link to " + full.string()),
                  std::string::npos)
            << e.what();
    }
    EXPECT_TRUE(fs::is_symlink(d / "link.csv"));
    EXPECT_TRUE(pfr_test::is_char_device(full));
}

TEST(AtomicWrite, RefusesDirectoriesAndLinkLoops) {
    const fs::path d = scratch_dir();
    fs::create_directories(d / "sub");
    try {
        pfr::io::write_file_atomic((d / "sub").string(), std::string("x"));
        ADD_FAILURE() << "no error";
    } catch (const pfr::io::WriteError &e) {
        EXPECT_EQ(e.error(), EISDIR);
    }
    fs::create_symlink("loop-b", d / "loop-a");
    fs::create_symlink("loop-a", d / "loop-b");
    try {
        pfr::io::write_file_atomic((d / "loop-a").string(), std::string("x"));
        ADD_FAILURE() << "no error";
    } catch (const pfr::io::WriteError &e) {
        EXPECT_EQ(e.error(), ELOOP);
    }
    EXPECT_EQ(listing(d), "loop-a loop-b sub");
    EXPECT_TRUE(fs::is_empty(d / "sub"));
}

TEST(AtomicWrite, MissingDirectoryNamedWithItsError) {
    const fs::path d = scratch_dir();
    try {
        pfr::io::write_file_atomic((d / "no" / "x.csv").string(), std::string("x"));
        ADD_FAILURE() << "no error";
    } catch (const pfr::io::WriteError &e) {
        EXPECT_EQ(e.error(), ENOENT);
        EXPECT_EQ(std::string(e.what()).rfind((d / "no" / "x.csv").string() + ": cannot write", 0),
                  0u)
            << e.what();
    }
}

// The report's and the run's write_file_atomic are forwards to the same code: same behaviour on
// a device and on a link, each with its own error type and temporary's name.
TEST(AtomicWrite, ReportAndRunForwardsShareIt) {
    const fs::path d = scratch_dir();
    const fs::path full = pfr_test::char_device(d, 7);
    if (!full.empty()) {
        try {
            pfr::report::write_file_atomic(full.string(), std::string("x"));
            ADD_FAILURE() << "report: no error";
        } catch (const pfr::report::ReportError &e) {
            EXPECT_EQ(e.path(), full.string());
            EXPECT_NE(std::string(e.what()).find("No space"), std::string::npos) << e.what();
        }
        try {
            pfr::run::write_file_atomic(full.string(), "x");
            ADD_FAILURE() << "run: no error";
        } catch (const std::runtime_error &e) {
            EXPECT_NE(std::string(e.what()).find("No space"), std::string::npos) << e.what();
        }
        EXPECT_TRUE(pfr_test::is_char_device(full));
    }
    spit(d / "real.json", "old");
    fs::create_symlink("real.json", d / "summary.json");
    pfr::run::write_file_atomic((d / "summary.json").string(), "run");
    EXPECT_EQ(slurp(d / "real.json"), "run");
    pfr::report::write_file_atomic((d / "summary.json").string(), std::string("report"));
    EXPECT_EQ(slurp(d / "real.json"), "report");
    EXPECT_TRUE(fs::is_symlink(d / "summary.json"));
    const bool own = !full.empty() && full.parent_path() == d; // a node of ours, in d
    EXPECT_EQ(listing(d), own ? "full real.json summary.json" : "real.json summary.json");
}
