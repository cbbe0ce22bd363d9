// Run outputs: the event log is only ever named run.lcmlog when it was closed; output directories
// are checked before a run starts.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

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

} // namespace
} // namespace pfr::run
