// `pfr report` on corrupted copies of a real run log (issue 16, findings 5 and 6): every bad
// framing, count or value is refused with exit 2, a message naming the event and the field, no
// output, and memory bounded (each report runs under a 1 GiB address-space limit).
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kPfr = PFR_BIN;
// The address-space limit every `pfr report` runs under: a report of a 5 MB log needs far less;
// an allocation sized by a corrupt count does not fit.
constexpr const char *kMemLimit = "1073741824";

std::string quote(const std::string &s) {
    std::string q = "'";
    for (char c : s) {
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
}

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

struct Result {
    int status = -1; // exit status; 128 + signal if killed
    std::string out, err;
};

// `CMD` in a shell, stdout and stderr captured in DIR.
Result sh(const std::string &cmd, const std::string &dir) {
    const std::string out = dir + "/stdout", err = dir + "/stderr";
    const int st = std::system((cmd + " >" + quote(out) + " 2>" + quote(err)).c_str());
    Result r;
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

// One event's place in the file (LCM framing: sync, eventnum, timestamp, channel length, data
// length, channel, data; big-endian).
struct Event {
    size_t offset = 0; // of its sync word
    std::string channel;
    size_t data = 0; // offset of its data
    size_t data_len = 0;
    size_t end() const { return data + data_len; }
};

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

void put_be_double(std::string &b, size_t at, double d) {
    uint64_t bits = 0;
    std::memcpy(&bits, &d, sizeof bits);
    for (size_t i = 0; i < 8; i++) {
        b[at + i] = static_cast<char>((bits >> (8 * (7 - i))) & 0xffu);
    }
}

std::vector<Event> frame(const std::string &b) {
    std::vector<Event> evs;
    size_t pos = 0;
    while (pos + 28 <= b.size()) {
        EXPECT_EQ(be32(b, pos), 0xEDA1DA01u) << "at byte " << pos;
        Event e;
        e.offset = pos;
        const size_t ch = be32(b, pos + 20), len = be32(b, pos + 24);
        e.channel = b.substr(pos + 28, ch);
        e.data = pos + 28 + ch;
        e.data_len = len;
        evs.push_back(e);
        pos = e.end();
    }
    EXPECT_EQ(pos, b.size());
    return evs;
}

// The run log of a short real SIL run, made once, and its events.
class HostileLog : public ::testing::Test {
  protected:
    static std::string dir_;
    static std::string log_;
    static std::vector<Event> events_;

    static void SetUpTestSuite() {
        char tmpl[] = "/tmp/pfr-test-hostile.XXXXXX";
        ASSERT_NE(mkdtemp(tmpl), nullptr);
        dir_ = tmpl;
        // --log full: the damage below is done to truths and commands of a log that has both.
        const Result r =
            sh(quote(kPfr) + " run linear-1 --no-report --log full --out " + quote(dir_ + "/run"),
               dir_);
        ASSERT_EQ(r.status, 0) << r.err;
        log_ = slurp(dir_ + "/run/run.lcmlog");
        ASSERT_GT(log_.size(), 1000u);
        events_ = frame(log_);
        ASSERT_GT(events_.size(), 40u);
    }
    static void TearDownTestSuite() {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }

    // The index of the n-th (from 0) event on CHANNEL.
    static size_t nth(const std::string &channel, size_t n) {
        for (size_t i = 0; i < events_.size(); i++) {
            if (events_[i].channel == channel && n-- == 0) {
                return i;
            }
        }
        ADD_FAILURE() << "no event " << n << " on " << channel;
        return 0;
    }

    // Offset of run_info_t.num_waypoints in the file (after the fingerprint, utime, run_id,
    // version and the four strings; tick_s and ro are the 16 bytes before it).
    static size_t num_waypoints_at() {
        const Event &e = events_[nth("PFR_RUN_INFO", 0)];
        size_t pos = e.data + 8 + 8 + 4 + 4;
        for (int i = 0; i < 4; i++) {
            pos += 4 + be32(log_, pos);
        }
        return pos + 16;
    }

    // `pfr report BYTES` (as NAME in a fresh directory) under the memory limit.
    Result report(const std::string &bytes, const std::string &name = "run.lcmlog") {
        const std::string d =
            dir_ + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
        fs::remove_all(d);
        fs::create_directories(d);
        spit(d + "/" + name, bytes);
        out_ = d + "/report";
        return sh("prlimit --as=" + std::string(kMemLimit) + " -- timeout 120 " + quote(kPfr) +
                      " report " + quote(d + "/" + name) + " --out " + quote(out_),
                  d);
    }

    // Exit 2, the message names the event and the field, and no report was written.
    void expect_refused(const Result &r, const std::string &event, const std::string &field) {
        EXPECT_EQ(r.status, 2) << r.err;
        EXPECT_NE(r.err.find(event), std::string::npos) << "wanted '" << event << "' in: " << r.err;
        EXPECT_NE(r.err.find(field), std::string::npos) << "wanted '" << field << "' in: " << r.err;
        std::error_code ec;
        EXPECT_TRUE(!fs::exists(out_, ec) || fs::is_empty(out_, ec)) << out_ << " not empty";
    }

    std::string out_;
};

std::string HostileLog::dir_;
std::string HostileLog::log_;
std::vector<Event> HostileLog::events_;

// drive_command_t: fingerprint 8, utime 8, tick 8, run_id 4, num_joints 1, volt/ref/model_pos/err
// 4 x 12, wp_index 4, done_first 4, done_count 4.
constexpr size_t kCmdNumJoints = 8 + 8 + 8 + 4;
constexpr size_t kCmdWpIndex = kCmdNumJoints + 1 + 48;
constexpr size_t kCmdDoneFirst = kCmdWpIndex + 4;
constexpr size_t kCmdDoneCount = kCmdDoneFirst + 4;

TEST_F(HostileLog, IntactLogReportsUnderTheMemoryLimit) {
    const Result r = report(log_);
    EXPECT_EQ(r.status, 0) << r.err;
}

// Finding 5: done_count 0x7fffffff grew the report past 5 GB; 30 M gave 4.2 GB and exit 0.
TEST_F(HostileLog, HugeDoneCountIsRefused) {
    for (const uint32_t count : {0x7fffffffu, 30000000u, 0xffffffffu}) {
        std::string b = log_;
        const size_t i = nth("PFR_COMMAND", 10);
        put_be32(b, events_[i].data + kCmdDoneCount, count);
        SCOPED_TRACE(count);
        expect_refused(report(b), "event " + std::to_string(i) + ":", "done_count");
    }
}

TEST_F(HostileLog, DoneFirstOutsideTheWaypointsIsRefused) {
    std::string b = log_;
    const size_t i = nth("PFR_COMMAND", 10);
    put_be32(b, events_[i].data + kCmdDoneFirst, 0x7ffffff0u);
    put_be32(b, events_[i].data + kCmdDoneCount, 1);
    expect_refused(report(b), "event " + std::to_string(i) + ":", "done_first");
}

// One waypoint completed on every tick: more completions than the run has waypoints.
TEST_F(HostileLog, MoreCompletionsThanWaypointsAreRefused) {
    std::string b = log_;
    for (size_t k = 5; k < 60; k++) {
        const size_t i = nth("PFR_COMMAND", k);
        put_be32(b, events_[i].data + kCmdDoneFirst, 0);
        put_be32(b, events_[i].data + kCmdDoneCount, 1);
    }
    expect_refused(report(b), "event ", "more than the run's num_waypoints");
}

TEST_F(HostileLog, CommandNumJointsAboveThreeIsRefused) {
    std::string b = log_;
    const size_t i = nth("PFR_COMMAND", 3);
    b[events_[i].data + kCmdNumJoints] = 7;
    expect_refused(report(b), "event " + std::to_string(i) + ":", "num_joints 7");
}

TEST_F(HostileLog, WaypointIndexOutsideTheRunIsRefused) {
    std::string b = log_;
    const size_t i = nth("PFR_COMMAND", 3);
    put_be32(b, events_[i].data + kCmdWpIndex, 0x40000000u);
    expect_refused(report(b), "event " + std::to_string(i) + ":", "wp_index");
}

// Finding 5: num_waypoints 200 M / 0x7fffffff / -1 gave 4.7 GB, bad_alloc, _M_default_append.
TEST_F(HostileLog, BadNumWaypointsIsRefused) {
    const size_t at = num_waypoints_at();
    const size_t info = nth("PFR_RUN_INFO", 0);
    const uint32_t real = be32(log_, at);
    for (const uint32_t n : {200000000u, 0x7fffffffu, 0xffffffffu, real + 1, real - 1}) {
        std::string b = log_;
        put_be32(b, at, n);
        SCOPED_TRACE(n);
        expect_refused(report(b), "event " + std::to_string(info) + ":", "num_waypoints");
    }
}

TEST_F(HostileLog, RunInfoStringLengthIsChecked) {
    const Event &e = events_[nth("PFR_RUN_INFO", 0)];
    for (const uint32_t len : {0u, 0xffffffffu, 0x7fffffffu}) {
        std::string b = log_;
        put_be32(b, e.data + 8 + 8 + 4 + 4, len); // path's length
        SCOPED_TRACE(len);
        expect_refused(report(b), "event " + std::to_string(nth("PFR_RUN_INFO", 0)) + ":",
                       "path length");
    }
}

// Finding 5: ro = NaN or 0 and an infinite waypoint were accepted.
TEST_F(HostileLog, BadRoIsRefused) {
    const size_t at = num_waypoints_at() - 8;
    for (const double ro : {std::numeric_limits<double>::quiet_NaN(), 0.0, -0.5,
                            std::numeric_limits<double>::infinity()}) {
        std::string b = log_;
        put_be_double(b, at, ro);
        SCOPED_TRACE(ro);
        expect_refused(report(b), "event " + std::to_string(nth("PFR_RUN_INFO", 0)) + ":", "ro ");
    }
}

TEST_F(HostileLog, InfiniteWaypointIsRefused) {
    std::string b = log_;
    put_be_double(b, num_waypoints_at() + 4 + 8, std::numeric_limits<double>::infinity());
    expect_refused(report(b), "event " + std::to_string(nth("PFR_RUN_INFO", 0)) + ":",
                   "waypoints_in[0][1]");
}

// Finding 5: a channel length of 0x7fffffff segfaulted inside liblcm 1.3.1's reader.
TEST_F(HostileLog, HugeChannelLengthIsRefused) {
    for (const uint32_t len : {0x7fffffffu, 0xffffffffu, 0u, 64u}) {
        std::string b = log_;
        put_be32(b, events_[17].offset + 20, len);
        SCOPED_TRACE(len);
        expect_refused(report(b),
                       "event 17:", "channel length " + std::to_string(static_cast<int32_t>(len)));
    }
}

TEST_F(HostileLog, HugeDataLengthIsRefused) {
    for (const uint32_t len : {0x7fffffffu, 0xfffffff0u}) {
        std::string b = log_;
        put_be32(b, events_[5].offset + 24, len);
        SCOPED_TRACE(len);
        expect_refused(report(b), "event 5:", "data length");
    }
}

// A data length that stays within the limits but runs into the next event: the next event's
// sync word is not where it should be (liblcm would search on and drop what it passes).
TEST_F(HostileLog, GarbageBetweenEventsIsRefused) {
    std::string b = log_;
    b.insert(events_[9].offset, "junk");
    expect_refused(report(b), "event 9:", "no sync word");
}

// Finding 6: a cut 1-3 bytes into a sync word gave no truncation message.
TEST_F(HostileLog, CutInsideAnEventIsTruncation) {
    const size_t n = events_.size() / 2;
    for (const size_t into : {1u, 2u, 3u, 4u, 20u, 28u, 40u}) {
        SCOPED_TRACE(into);
        expect_refused(report(log_.substr(0, events_[n].offset + into)),
                       "truncated at event " + std::to_string(n), "byte");
    }
}

// A .part log (the run was killed mid-write) may end anywhere: reported as interrupted.
TEST_F(HostileLog, CutPartLogIsReportedAsInterrupted) {
    const size_t n = events_.size() / 2;
    for (const size_t into : {0u, 2u, 30u}) {
        SCOPED_TRACE(into);
        const Result r = report(log_.substr(0, events_[n].offset + into), "run.lcmlog.part");
        EXPECT_EQ(r.status, 0) << r.err;
    }
}

// Finding 6: two concatenated run logs gave one merged trace labelled as the second run.
TEST_F(HostileLog, TwoRunsInOneLogAreRefused) {
    expect_refused(report(log_ + log_), "event " + std::to_string(events_.size()) + ":",
                   "more than one run");
}

// Finding 6: an undecodable command was dropped silently. Now it is counted and named.
TEST_F(HostileLog, UndecodableCommandIsNamed) {
    std::string b = log_;
    const size_t i = nth("PFR_COMMAND", 20);
    b[events_[i].data] = static_cast<char>(b[events_[i].data] ^ 0x55); // its fingerprint
    const Result r = report(b);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("event " + std::to_string(i) + ": PFR_COMMAND does not decode"),
              std::string::npos)
        << r.err;
}

// Finding 6: a log cut between two events read as a shorter whole run. The plant ends every log
// with PFR_RUN_END (run_info_t version 3): a closed log without it is truncated, and says how to
// report what it holds (as NAME.part: CutPartLogIsReportedAsInterrupted).
TEST_F(HostileLog, CutBetweenEventsIsTruncation) {
    ASSERT_EQ(events_.back().channel, "PFR_RUN_END");
    for (const size_t n : {events_.size() / 2, events_.size() - 1}) {
        SCOPED_TRACE(n);
        expect_refused(report(log_.substr(0, events_[n].offset)),
                       "truncated after event " + std::to_string(n - 1), "no PFR_RUN_END");
    }
}

// A log written before PFR_RUN_END existed (version 2) has none and still reads.
TEST_F(HostileLog, VersionTwoLogWithoutAnEndReads) {
    std::string b = log_.substr(0, events_.back().offset);
    put_be32(b, events_[nth("PFR_RUN_INFO", 0)].data + 8 + 8 + 4, 2);
    const Result r = report(b);
    EXPECT_EQ(r.status, 0) << r.err;
}

// Finding 6: byte flips that leave a log decodable gave "done" with altered values (a Y tip of
// -1.3e-62). PFR_RUN_END's log hash covers every applied command's and truth's bytes.
TEST_F(HostileLog, AlteredTruthOrCommandIsRefused) {
    const size_t end = nth("PFR_RUN_END", 0);
    // plant_truth_t: fingerprint 8, utime 8, tick 8, t 8, num_joints 1, then six double[3];
    // tip_pos is the fifth: its Y's last (least significant) byte. drive_command_t: ref[1]'s.
    constexpr size_t kTruthTipYLow = 8 + 8 + 8 + 8 + 1 + 4 * 24 + 8 + 7;
    constexpr size_t kCmdRefYLow = kCmdNumJoints + 1 + 12 + 4 + 3;
    for (const auto &[channel, at] : {std::pair<std::string, size_t>{"PFR_TRUTH", kTruthTipYLow},
                                      {"PFR_COMMAND", kCmdRefYLow}}) {
        SCOPED_TRACE(channel);
        std::string b = log_;
        const size_t i = events_[nth(channel, 100)].data + at;
        b[i] = static_cast<char>(b[i] ^ 0x01);
        expect_refused(report(b), "event " + std::to_string(end) + ": PFR_RUN_END", "altered");
    }
}

// A log that lost only its last ticks (an lcm-logger recording stopped while the run's last
// datagrams were on the way; seen under make sanitize: 8 of 12411) was refused as altered. Its
// PFR_RUN_END says how many ticks the run applied: the rest are counted missing, and it reports.
TEST_F(HostileLog, LostTailIsCountedNotRefused) {
    size_t commands = 0;
    for (const Event &e : events_) {
        commands += e.channel == "PFR_COMMAND" ? 1 : 0;
    }
    ASSERT_GT(commands, 20u);
    const size_t cut = nth("PFR_COMMAND", commands - 8), end = nth("PFR_RUN_END", 0);
    const Result r = report(log_.substr(0, events_[cut].offset) + log_.substr(events_[end].offset));
    EXPECT_EQ(r.status, 0) << r.err;
    // The report's verdict warns of them (pfr report writes no summary.json: index.html).
    const std::string html = slurp(out_ + "/index.html");
    EXPECT_NE(html.find("misses 8 ticks' command or truth: the run's last 8"), std::string::npos);
    EXPECT_NE(html.find("only 74 of 75 waypoints are done in the log, which misses 8 ticks"),
              std::string::npos);
    EXPECT_NE(html.find("not in the log"), std::string::npos);
    EXPECT_EQ(html.find("altered"), std::string::npos);
}

// The end record is untrusted too: its string lengths are checked before it is decoded.
TEST_F(HostileLog, RunEndStringLengthIsChecked) {
    const Event &e = events_[nth("PFR_RUN_END", 0)];
    std::string b = log_;
    put_be32(b, e.data + 8 + 8 + 4 + 8 + 8 + 8, 0x7fffffffu); // outcome's length
    expect_refused(report(b), "event " + std::to_string(events_.size() - 1), "outcome length");
}

// Finding 6: a command whose tick was damaged (out of sequence) took the place of every later
// one: every later tick dropped, exit 0, outcome "running". Now it alone is skipped and named.
TEST_F(HostileLog, OutOfSequenceCommandIsSkippedAndNamed) {
    std::string b = log_;
    const size_t i = nth("PFR_COMMAND", 50);
    b[events_[i].data + 16 + 3] ^= 0x02; // its tick (after fingerprint and utime) + 2^33
    const Result r = report(b);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("event " + std::to_string(i) +
                         ": PFR_COMMAND tick 8589934642 out of "
                         "sequence (the next command is tick 51)"),
              std::string::npos)
        << r.err;
    EXPECT_NE(slurp(out_ + "/index.html").find("done"), std::string::npos);
}

} // namespace
