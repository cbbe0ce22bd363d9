// The bad-input corpus (bad/*.toml, each with a .expected message) through the library.
// SPDX-License-Identifier: MIT
#include "pfr/path/path.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
namespace pp = pfr::path;

namespace {

// Every bad file, sorted; each has bad/<name>.expected: lines that must all appear in the message.
std::vector<fs::path> corpus() {
    std::vector<fs::path> files;
    for (const auto &e : fs::directory_iterator(PFR_TEST_BAD_DIR)) {
        if (e.path().extension() == ".toml") {
            files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

std::vector<std::string> expected_lines(const fs::path &toml) {
    fs::path exp = toml;
    exp.replace_extension(".expected");
    std::ifstream in(exp);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) {
        if (!l.empty()) {
            lines.push_back(l);
        }
    }
    return lines;
}

} // namespace

TEST(PathBad, CorpusGivesItsMessage) {
    const auto files = corpus();
    ASSERT_GE(files.size(), 20u);
    for (const fs::path &f : files) {
        SCOPED_TRACE(f.filename().string());
        const auto expected = expected_lines(f);
        ASSERT_FALSE(expected.empty()) << "missing " << f.stem() << ".expected";
        try {
            const pp::Path p = pp::load(f.string());
            ADD_FAILURE() << "no error; generated " << p.points() << " points";
        } catch (const pp::PathError &e) {
            const std::string what = e.what();
            for (const auto &line : expected) {
                EXPECT_NE(what.find(line), std::string::npos)
                    << "message: " << what << "\nexpected: " << line;
            }
            EXPECT_EQ(e.file(), f.string());
        }
    }
}

// The typed error carries the file, line, key and the expression's character position.
TEST(PathBad, ErrorFields) {
    const std::string f = std::string(PFR_TEST_BAD_DIR) + "/unknown-function.toml";
    try {
        (void)pp::load(f);
        FAIL();
    } catch (const pp::PathError &e) {
        EXPECT_EQ(e.file(), f);
        EXPECT_EQ(e.line(), 6);
        EXPECT_EQ(e.key(), "segment[1].x");
        EXPECT_EQ(e.position(), 5);
        EXPECT_EQ(e.message(),
                  "unknown function 'cosine' at character 5 of \"0.5*cosine(t) + 0.5\"");
    }
}
