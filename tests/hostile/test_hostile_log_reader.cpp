// The log reader on corrupted logs in-process (issue 16 finding 9): every failed read throws
// LogError and frees what it had read and opened. LeakSanitizer found the reader leaking the
// event and the log handle when it threw; in the sanitized build (`make sanitize`) it checks, at
// the exit of each test's process, that the many failed reads here left nothing behind.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

#include "pfr/run/eventlog.hpp"
#include "pfr/run/outputs.hpp"

namespace fs = std::filesystem;
using pfr::run::LogError;
using pfr::run::read_log;

namespace {

const std::string kPfr = PFR_BIN;

std::string slurp(const std::string &path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

void spit(const std::string &path, const std::string &bytes) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << bytes;
}

uint32_t be32(const std::string &b, size_t at) {
    uint32_t v = 0;
    for (size_t i = 0; i < 4; i++) {
        v = (v << 8) | static_cast<uint8_t>(b[at + i]);
    }
    return v;
}

void put_be32(std::string &b, size_t at, uint32_t v) {
    for (size_t i = 0; i < 4; i++) {
        b[at + i] = static_cast<char>((v >> (8 * (3 - i))) & 0xffu);
    }
}

// One event's place in the file (LCM framing: sync, event number, timestamp, channel length,
// data length, channel, data; big-endian).
struct Event {
    size_t offset = 0; // of its sync word
    std::string channel;
    size_t data = 0; // offset of its data
};

// The run log of a short real SIL run, made once, and its events.
class LogReaderThrows : public ::testing::Test {
  protected:
    static std::string dir_;
    static std::string log_;
    static std::vector<Event> events_;

    static void SetUpTestSuite() {
        char tmpl[] = "/tmp/pfr-test-log-reader.XXXXXX";
        ASSERT_NE(mkdtemp(tmpl), nullptr);
        dir_ = tmpl;
        // --log full: a log with truths, whose damaged ticks read_log skips (a commands log
        // cannot be replayed past a missing tick; tests/run/test_log_levels.cpp).
        const std::string cmd = "'" + kPfr + "' run linear-1 --no-report --log full --out '" +
                                dir_ + "/run' >/dev/null 2>&1";
        const int st = std::system(cmd.c_str());
        ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << cmd;
        log_ = slurp(dir_ + "/run/run.lcmlog");
        size_t pos = 0;
        while (pos + 28 <= log_.size()) {
            Event e;
            e.offset = pos;
            const size_t ch = be32(log_, pos + 20), len = be32(log_, pos + 24);
            e.channel = log_.substr(pos + 28, ch);
            e.data = pos + 28 + ch;
            events_.push_back(e);
            pos = e.data + len;
        }
        ASSERT_EQ(pos, log_.size());
        ASSERT_GT(events_.size(), 40u);
    }
    static void TearDownTestSuite() {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }

    static size_t nth(const std::string &channel, size_t n) {
        for (size_t i = 0; i < events_.size(); i++) {
            if (events_[i].channel == channel && n-- == 0) {
                return i;
            }
        }
        ADD_FAILURE() << "no event " << n << " on " << channel;
        return 0;
    }

    // read_log of BYTES (as NAME) must throw LogError with WHAT in its message.
    static void expect_throws(const std::string &bytes, const std::string &what,
                              const std::string &name = "run.lcmlog") {
        const std::string p = dir_ + "/" + name;
        spit(p, bytes);
        try {
            (void)read_log(p);
            ADD_FAILURE() << "read_log did not throw (wanted '" << what << "')";
        } catch (const LogError &e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos)
                << "wanted '" << what << "' in: " << e.what();
        }
    }
};

std::string LogReaderThrows::dir_;
std::string LogReaderThrows::log_;
std::vector<Event> LogReaderThrows::events_;

TEST_F(LogReaderThrows, IntactLogReads) {
    const std::string p = dir_ + "/intact.lcmlog";
    spit(p, log_);
    const pfr::run::LogContents c = read_log(p);
    EXPECT_EQ(c.events, events_.size());
    EXPECT_EQ(c.final_state, "done");
}

// A closed log cut inside an event, at every few hundred bytes: each throws once it has read
// (and allocated for) every event before the cut.
TEST_F(LogReaderThrows, EveryCutOfAClosedLogFreesWhatItRead) {
    const size_t step = log_.size() / 60 + 1;
    int cuts = 0;
    for (size_t n = 1; n < log_.size(); n += step) {
        bool boundary = false;
        for (const Event &e : events_) {
            boundary = boundary || e.offset == n;
        }
        SCOPED_TRACE(n);
        // Between events: no PFR_RUN_END, the log's last event ("truncated after event N").
        expect_throws(log_.substr(0, n), boundary ? "truncated after event" : "truncated at event");
        cuts++;
    }
    EXPECT_GT(cuts, 40);
}

// drive_command_t: fingerprint 8, utime 8, tick 8, run_id 4, num_joints 1, volt/ref/model_pos/err
// 4 x 12, wp_index 4, done_first 4, done_count 4.
constexpr size_t kCmdNumJoints = 8 + 8 + 8 + 4;
constexpr size_t kCmdWpIndex = kCmdNumJoints + 1 + 48;
constexpr size_t kCmdDoneFirst = kCmdWpIndex + 4;
constexpr size_t kCmdDoneCount = kCmdDoneFirst + 4;

// A throw from each stage of the reader: the framing, the run-info record before and after it is
// decoded, its options (a JSON exception inside), a command halfway through the run (half the
// trace built), a second run, the end of the file.
TEST_F(LogReaderThrows, EveryRefusalFreesWhatItRead) {
    const auto with = [](size_t at, uint32_t v) {
        std::string b = log_;
        put_be32(b, at, v);
        return b;
    };
    expect_throws(with(events_[events_.size() / 2].offset, 0xdeadbeefu), "no sync word");
    expect_throws(with(events_[3].offset + 20, 0x7fffffffu), "channel length");
    expect_throws(with(events_[5].offset + 24, 0x7fffffffu), "data length");
    {
        std::string b = log_;
        b.insert(events_[9].offset, "junk");
        expect_throws(b, "no sync word");
    }
    const Event &info = events_[nth("PFR_RUN_INFO", 0)];
    const size_t strings = info.data + 8 + 8 + 4 + 4; // the path's length
    expect_throws(with(strings, 0x7fffffffu), "path length");
    size_t options = strings; // options_json's length: after path, mode and robot
    for (int i = 0; i < 3; i++) {
        options += 4 + be32(log_, options);
    }
    {
        std::string b = log_;
        b[options + 4] = 'x'; // its first character: no longer JSON
        expect_throws(b, "no usable kinematics");
    }
    const size_t num_waypoints = options + 4 + be32(log_, options) + 8 + 8;
    // -1: the generated decoder's vector resize threw std::length_error out of the reader that
    // read events through liblcm, past the event and the log handle it held (LeakSanitizer: 4
    // allocations, 7177 bytes); now refused before decoding.
    for (const uint32_t n : {0x7fffffffu, 0xffffffffu}) {
        expect_throws(with(num_waypoints, n), "num_waypoints");
    }
    {
        std::string b = log_;
        const double nan = std::numeric_limits<double>::quiet_NaN();
        uint64_t bits = 0;
        std::memcpy(&bits, &nan, sizeof bits);
        put_be32(b, num_waypoints - 8, static_cast<uint32_t>(bits >> 32)); // ro
        put_be32(b, num_waypoints - 4, static_cast<uint32_t>(bits));
        expect_throws(b, "ro ");
    }
    const size_t cmd = events_[nth("PFR_COMMAND", 200)].data;
    expect_throws(with(cmd + kCmdDoneCount, 0x7fffffffu), "done_count");
    {
        std::string b = with(cmd + kCmdDoneFirst, 0x7ffffff0u);
        put_be32(b, cmd + kCmdDoneCount, 1);
        expect_throws(b, "done_first");
    }
    expect_throws(with(cmd + kCmdWpIndex, 0x40000000u), "wp_index");
    {
        std::string b = log_;
        b[cmd + kCmdNumJoints] = 7;
        expect_throws(b, "num_joints 7");
    }
    expect_throws(log_ + log_, "more than one run");
    expect_throws(log_.substr(0, events_.back().offset + 30), "truncated at event");
    expect_throws("", "empty file");
}

// Reads that succeed after skipping or stopping early free what they read too: an undecodable
// command (skipped, named) and a .part log cut inside an event (an interrupted run).
TEST_F(LogReaderThrows, SkippedAndCutPartReadsFreeWhatTheyRead) {
    {
        std::string b = log_;
        const size_t i = nth("PFR_COMMAND", 20);
        b[events_[i].data] = static_cast<char>(b[events_[i].data] ^ 0x55); // its fingerprint
        const std::string p = dir_ + "/skipped.lcmlog";
        spit(p, b);
        const pfr::run::LogContents c = read_log(p);
        EXPECT_EQ(c.skipped_events, 1u);
    }
    const std::string p = dir_ + "/cut.lcmlog.part";
    spit(p, log_.substr(0, events_[events_.size() / 2].offset + 30));
    const pfr::run::LogContents c = read_log(p);
    EXPECT_FALSE(c.complete);
}

// Finding 6: a command with a damaged tick (+2^33, out of sequence) is skipped and named, and
// only its tick is missing (before, every later tick was); the end record cannot vouch for a log
// with a gap, so the read does not compare it.
TEST_F(LogReaderThrows, OutOfSequenceCommandLosesOnlyItsTick) {
    const std::string intact = dir_ + "/intact-oos.lcmlog";
    spit(intact, log_);
    const pfr::run::LogContents whole = read_log(intact);
    ASSERT_TRUE(whole.have_end);
    EXPECT_EQ(whole.end.ticks, static_cast<int64_t>(whole.ticks));
    EXPECT_EQ(whole.end.log_hash, static_cast<int64_t>(whole.log_hash));
    EXPECT_EQ(whole.end.outcome, "done");
    std::string b = log_;
    const size_t i = nth("PFR_COMMAND", 50);
    b[events_[i].data + 16 + 3] ^= 0x02;
    const std::string p = dir_ + "/oos.lcmlog";
    spit(p, b);
    const pfr::run::LogContents c = read_log(p);
    EXPECT_EQ(c.skipped_events, 1u);
    EXPECT_NE(c.first_skipped.find("event " + std::to_string(i) + ": PFR_COMMAND tick"),
              std::string::npos)
        << c.first_skipped;
    EXPECT_EQ(c.gap_ticks, 1u);
    EXPECT_EQ(c.ticks, whole.ticks);
    EXPECT_EQ(c.trace.samples.size(), whole.trace.samples.size() - 1);
    EXPECT_EQ(c.final_state, "done");
}

// A log that lost only its last ticks (a recording stopped early) was refused as altered: now
// PFR_RUN_END's tick count makes them missing ticks at the end (tail_ticks, in gap_ticks), and the
// summary says so.
TEST_F(LogReaderThrows, LostTailIsCountedAsMissingTicks) {
    size_t commands = 0;
    for (const auto &e : events_) {
        commands += e.channel == "PFR_COMMAND" ? 1 : 0;
    }
    const std::string intact = dir_ + "/intact-tail.lcmlog";
    spit(intact, log_);
    const pfr::run::LogContents whole = read_log(intact);
    const size_t cut = nth("PFR_COMMAND", commands - 8), end = nth("PFR_RUN_END", 0);
    const std::string p = dir_ + "/tail.lcmlog";
    spit(p, log_.substr(0, events_[cut].offset) + log_.substr(events_[end].offset));
    const pfr::run::LogContents c = read_log(p);
    EXPECT_EQ(c.tail_ticks, 8u);
    EXPECT_EQ(c.gap_ticks, 8u);
    EXPECT_EQ(c.ticks + 8u, whole.ticks);
    EXPECT_EQ(c.trace.samples.size() + 8u, whole.trace.samples.size());
    EXPECT_EQ(c.end.outcome, "done");
    pfr::run::RunMeta meta;
    meta.mode = "sil";
    meta.outcome = "done";
    const auto sum = pfr::run::make_summary(c, meta);
    EXPECT_EQ(sum.value("log_tail_ticks", 0ull), 8u);
    EXPECT_EQ(sum.value("log_gap_ticks", 0ull), 8u);
}

} // namespace
