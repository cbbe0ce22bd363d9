// HIL integration tests: real pfr, pfr-plant and pfr-mcu processes over LCM, in private netns.
// SPDX-License-Identifier: MIT
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <lcm/eventlog.h>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "pfr/drive_command_t.hpp"
#include "pfr/mcu_status_t.hpp"
#include "pfr/run/eventlog.hpp"
#include "pfr/run/outputs.hpp"
#include "pfr/run/process.hpp"
#include "pfr_channels.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using pfr::run::Child;

namespace {

const std::string kPfr = PFR_BIN;
const std::string kMcu = PFR_MCU_BIN;
const std::string kPlant = PFR_PLANT_BIN;
const std::string kInject = PFR_INJECT_BIN;

double secs_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

void sleep_ms(int ms) {
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

// A fresh directory under /tmp, removed at the end unless the test failed (kept for a post-mortem).
class TempDir {
  public:
    TempDir() {
        char tmpl[] = "/tmp/pfr-test-hil.XXXXXX";
        const char *d = mkdtemp(tmpl);
        if (d == nullptr) {
            throw std::runtime_error("mkdtemp failed");
        }
        path_ = d;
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
    const std::string &path() const { return path_; }

  private:
    std::string path_;
};

std::string shell_quote(const std::string &s) {
    std::string q = "'";
    for (char c : s) {
        if (c == '\'') {
            q += "'\\''";
        } else {
            q += c;
        }
    }
    return q + "'";
}

// Starts EXE ARGS; with err_file (and/or out_file) set, through /bin/sh -c 'exec ... 2>FILE' so
// the child's pid is still the program's own (signals reach it directly).
std::unique_ptr<Child> spawn(const std::string &exe, const std::vector<std::string> &args,
                             const std::string &err_file = "", const std::string &out_file = "") {
    if (err_file.empty() && out_file.empty()) {
        return std::make_unique<Child>(exe, args);
    }
    std::string cmd = "exec " + shell_quote(exe);
    for (const auto &a : args) {
        cmd += " " + shell_quote(a);
    }
    if (!err_file.empty()) {
        cmd += " 2>" + shell_quote(err_file);
    }
    if (!out_file.empty()) {
        cmd += " >" + shell_quote(out_file);
    }
    return std::make_unique<Child>("/bin/sh", std::vector<std::string>{"-c", cmd});
}

// Waits up to timeout_s for the child to exit; returns its status, or -1 on timeout (the child
// is then left to its destructor, which kills it).
int wait_for(Child &c, double timeout_s) {
    const auto t0 = Clock::now();
    int st = 0;
    while (!c.poll(&st)) {
        if (secs_since(t0) > timeout_s) {
            return -1;
        }
        sleep_ms(2);
    }
    return st;
}

// Runs a command to its end (bounded); returns its exit status, -1 on timeout.
int run(const std::string &exe, const std::vector<std::string> &args, double timeout_s,
        const std::string &err_file = "") {
    auto c = spawn(exe, args, err_file);
    return wait_for(*c, timeout_s);
}

std::string slurp(const std::string &path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

nlohmann::json read_json(const std::string &path) {
    std::ifstream f(path);
    if (!f) {
        ADD_FAILURE() << "missing " << path;
        return nlohmann::json::object();
    }
    auto j = nlohmann::json::parse(f, nullptr, false);
    if (!j.is_object()) {
        ADD_FAILURE() << path << " is not a JSON object";
        return nlohmann::json::object();
    }
    return j;
}

off_t file_size(const std::string &path) {
    std::error_code ec;
    const auto n = fs::file_size(path, ec);
    return ec ? -1 : static_cast<off_t>(n);
}

// `pfr run PATH --mode MODE --out DIR --no-report -q OPTIONS...`; returns the exit status.
int pfr_run(const std::string &path, const std::string &mode, const std::string &out,
            const std::vector<std::string> &opts, double timeout_s = 120.0) {
    std::vector<std::string> a = {"run", path, "--mode", mode, "--out", out, "--no-report"};
    a.insert(a.end(), opts.begin(), opts.end());
    return run(kPfr, a, timeout_s);
}

std::string joined(const std::vector<std::string> &v) {
    std::string s;
    for (const auto &w : v) {
        s += (s.empty() ? "" : " ") + w;
    }
    return s;
}

// Lines of TEXT that contain WHAT.
int count_lines(const std::string &text, const std::string &what) {
    std::istringstream in(text);
    int n = 0;
    for (std::string line; std::getline(in, line);) {
        n += line.find(what) != std::string::npos ? 1 : 0;
    }
    return n;
}

// A two-waypoint path file (a ~0.02 s run) in TMP; returns its file name.
std::string write_tiny_path(const TempDir &tmp) {
    const std::string p = tmp / "tiny.toml";
    std::ofstream f(p);
    f << "description = \"two steps of 0.05 in on x and y\"\n"
         "max_step = 0.05\n"
         "[[segment]]\n"
         "kind = \"line\"\n"
         "to = [0.1, 0.1, 0.0]\n";
    return p;
}

// The largest rx_rejected the MCU reported in the log's PFR_STATUS events (-1: none decoded).
int32_t max_rx_rejected(const std::string &log_path, int *statuses) {
    *statuses = 0;
    lcm_eventlog_t *log = lcm_eventlog_create(log_path.c_str(), "r");
    if (log == nullptr) {
        ADD_FAILURE() << "cannot open " << log_path;
        return -1;
    }
    int32_t best = -1;
    for (;;) {
        lcm_eventlog_event_t *ev = lcm_eventlog_read_next_event(log);
        if (ev == nullptr) {
            break;
        }
        const std::string ch(ev->channel, static_cast<size_t>(ev->channellen));
        if (ch == PFR_CH_STATUS) {
            pfr::mcu_status_t st{};
            if (st.decode(ev->data, 0, ev->datalen) >= 0) {
                (*statuses)++;
                best = std::max(best, st.rx_rejected);
            }
        }
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(log);
    return best;
}

// done_order must be exactly 0, 1, ..., n-1 (n = its own length); returns the first mismatch.
::testing::AssertionResult in_order_prefix(const std::vector<uint32_t> &order) {
    for (size_t i = 0; i < order.size(); i++) {
        if (order[i] != i) {
            return ::testing::AssertionFailure()
                   << "done_order[" << i << "] = " << order[i] << ", expected " << i;
        }
    }
    return ::testing::AssertionSuccess();
}

// ---------------------------------------------------------------------------------------------
// 1. SIL and HIL agree bit for bit on the command stream.

struct Case {
    std::string name;
    std::string path;
    std::vector<std::string> opts;
};

void PrintTo(const Case &c, std::ostream *os) {
    *os << c.path << " " << joined(c.opts);
}

class RunHilAgreement : public ::testing::TestWithParam<Case> {};

// GIVEN a path and servo options, WHEN it runs in SIL (firmware in-process) and in HIL (pfr-mcu
// and pfr-plant over LCM), THEN both complete, advance every waypoint once in order, and give the
// same command_hash over every command's voltages.
TEST_P(RunHilAgreement, SilAndHilGiveSameCommandHash) {
    pfr::run::enter_private_netns();
    const Case &c = GetParam();
    TempDir tmp;
    const auto t0 = Clock::now();
    ASSERT_EQ(pfr_run(c.path, "sil", tmp / "sil", c.opts), 0) << c.path << " " << joined(c.opts);
    const double t_sil = secs_since(t0);
    ASSERT_EQ(pfr_run(c.path, "hil", tmp / "hil", c.opts), 0) << c.path << " " << joined(c.opts);
    const double t_hil = secs_since(t0) - t_sil;
    const auto sil = read_json(tmp / "sil/summary.json");
    const auto hil = read_json(tmp / "hil/summary.json");
    for (const auto *s : {&sil, &hil}) {
        EXPECT_EQ(s->value("outcome", std::string()), "done");
        EXPECT_TRUE(s->value("every_waypoint_once_in_order", false));
    }
    EXPECT_EQ(sil.value("mode", std::string()), "sil");
    EXPECT_EQ(hil.value("mode", std::string()), "hil");
    EXPECT_EQ(sil.value("ticks", 0ull), hil.value("ticks", 0ull));
    EXPECT_EQ(sil.value("points", 0), hil.value("points", 0));
    const auto hs = sil.value("command_hash", std::string("sil?"));
    const auto hh = hil.value("command_hash", std::string("hil?"));
    EXPECT_EQ(hs, hh);
    // Provenance: the log records the pfr run command (not pfr-plant's), and HIL's summary the
    // link's counters from the plant node.
    const auto prov = hil["config"]["provenance"];
    const auto cl = prov.value("command_line", std::string());
    EXPECT_NE(cl.find(" run " + c.path), std::string::npos) << cl;
    EXPECT_EQ(cl.find("pfr-plant"), std::string::npos) << cl;
    ASSERT_TRUE(hil.contains("link")) << hil.dump(2);
    // Counted, not asserted zero: a loaded machine makes the plant re-request now and then.
    EXPECT_GE(hil["link"].value("rerequests", -1), 0) << hil["link"].dump();
    EXPECT_TRUE(hil["link"].contains("stale_commands")) << hil["link"].dump();
    EXPECT_FALSE(sil.contains("link"));
    std::printf("%s %s: sil %s (%.2f s), hil %s (%.2f s), %llu ticks\n", c.path.c_str(),
                joined(c.opts).c_str(), hs.c_str(), t_sil, hh.c_str(), t_hil,
                static_cast<unsigned long long>(hil.value("ticks", 0ull)));
}

INSTANTIATE_TEST_SUITE_P(
    Paths, RunHilAgreement,
    ::testing::Values(
        Case{"linear1_position_step", "linear-1", {}},
        Case{"linear1_velocity_ramp",
             "linear-1",
             {"--method", "velocity", "--excitation", "ramp", "--interval", "0.01"}},
        Case{"linear2_position_ramp", "linear-2", {"--excitation", "ramp"}},
        // Quantized, noisy sensors: pfr run must hand them to pfr-plant.
        Case{"linear1_noisy_sensors",
             "linear-1",
             {"--encoder-counts", "8192", "--tach-resolution", "0.01", "--encoder-noise", "1e-4",
              "--tach-noise", "0.05", "--sensor-seed", "7"}},
        // The articulated arm: scheduled KM in the chunks, its own configuration.
        Case{"artic_linear1_position_step", "linear-1", {"--robot", "articulated", "--sph-limit"}},
        Case{"artic_linear1_velocity_ramp_lagrange_gravity",
             "linear-1",
             {"--robot", "articulated", "--sph-limit", "--method", "velocity", "--excitation",
              "ramp", "--interval", "0.04", "--dynamics", "lagrange", "--gravity"}},
        // The PTOS servo profile (issue 14): its configuration over the bus, the RAMP's rate
        // fed forward, and across the articulated arm's poses (KM scheduled per waypoint).
        Case{"linear1_position_step_ptos", "linear-1", {"--servo", "ptos"}},
        Case{"linear2_velocity_ramp_ptos",
             "linear-2",
             {"--servo", "ptos", "--method", "velocity", "--excitation", "ramp", "--tv-frac", "1"}},
        Case{"artic_linear1_position_step_ptos",
             "linear-1",
             {"--robot", "articulated", "--sph-limit", "--servo", "ptos"}},
        // Each waypoint's own time in the chunks (--max-dv: corner slow-down, issue 14).
        Case{"linear1_velocity_ramp_ptos_max_dv",
             "linear-1",
             {"--servo", "ptos", "--method", "velocity", "--excitation", "ramp", "--tv-frac", "1",
              "--interval", "0.01", "--max-dv", "2"}}),
    [](const ::testing::TestParamInfo<Case> &i) { return i.param.name; });

// ---------------------------------------------------------------------------------------------
// 2. The circle in HIL.

// GIVEN the circle (503 points), position method, STEP, VALMIN 0.001, WHEN it runs in HIL,
// THEN it completes, the log shows every waypoint advanced exactly once in order, the hash equals
// SIL's, and the peak path error per axis is bounded (goal 0.6 mil; asserted 1.0 mil).
TEST(RunHilCircle, PositionStepEveryWaypointOnceInOrderAndPathError) {
    pfr::run::enter_private_netns();
    TempDir tmp;
    const std::vector<std::string> opts = {"--method", "position", "--excitation",
                                           "step",     "--valmin", "0.001"};
    const auto t0 = Clock::now();
    ASSERT_EQ(pfr_run("circle", "hil", tmp / "hil", opts), 0);
    const double wall = secs_since(t0);
    const auto log = pfr::run::read_log(tmp / "hil/run.lcmlog");
    const auto &wps = log.trace.waypoints_in;
    ASSERT_EQ(wps.size(), 503u);
    ASSERT_EQ(log.done_order.size(), wps.size());
    EXPECT_TRUE(in_order_prefix(log.done_order));
    EXPECT_EQ(log.final_state, "done");
    // Path error (the thesis' definition): at each advance, waypoint minus tip, per axis.
    std::array<double, 3> peak{0, 0, 0};
    for (const auto &a : log.trace.advances) {
        for (size_t j = 0; j < 3; j++) {
            peak[j] = std::max(peak[j], std::fabs(a.waypoint_in[j] - a.tip_in[j]));
        }
    }
    const auto summary = read_json(tmp / "hil/summary.json");
    EXPECT_EQ(summary.value("outcome", std::string()), "done");
    EXPECT_TRUE(summary.value("every_waypoint_once_in_order", false));
    EXPECT_EQ(summary.value("points", 0), 503);
    EXPECT_EQ(summary.value("ticks", 0ull), log.ticks);
    EXPECT_EQ(summary.value("command_hash", std::string()), pfr::run::hash_hex(log.command_hash));
    ASSERT_TRUE(summary.contains("peak_path_error_in"));
    const auto &pe = summary["peak_path_error_in"];
    ASSERT_EQ(pe.size(), 3u);
    std::printf("circle HIL: %llu ticks, %.2f s wall, peak path error [%.3f %.3f %.3f] mil "
                "(summary [%.3f %.3f %.3f]); goal 0.6 mil per axis\n",
                static_cast<unsigned long long>(log.ticks), wall, peak[0] * 1e3, peak[1] * 1e3,
                peak[2] * 1e3, pe[0].get<double>() * 1e3, pe[1].get<double>() * 1e3,
                pe[2].get<double>() * 1e3);
    for (size_t j = 0; j < 3; j++) {
        EXPECT_NEAR(pe[j].get<double>(), peak[j], 1e-12) << "axis " << j;
        EXPECT_LE(peak[j], 1.0e-3) << "axis "
                                   << "xyz"[j];
        EXPECT_GT(peak[j], 0.0) << "axis "
                                << "xyz"[j];
    }
    // SIL gives the same command stream.
    ASSERT_EQ(pfr_run("circle", "sil", tmp / "sil", opts), 0);
    const auto sil = read_json(tmp / "sil/summary.json");
    EXPECT_EQ(sil.value("command_hash", std::string("sil?")),
              summary.value("command_hash", std::string("hil?")));
    std::printf("circle hash: sil %s hil %s\n", sil.value("command_hash", std::string()).c_str(),
                summary.value("command_hash", std::string()).c_str());
}

// ---------------------------------------------------------------------------------------------
// 3-6. Faults.

// Waits until the plant's log under construction exists and grows, then ~0.5 s more of running.
// Returns false (with a failure) if the run never got going.
bool wait_running(const std::string &part, Child &plant, double timeout_s = 10.0) {
    const auto t0 = Clock::now();
    int st = 0;
    while (file_size(part) <= 0) {
        if (plant.poll(&st)) {
            ADD_FAILURE() << "pfr-plant exited (" << st << ") before its log appeared";
            return false;
        }
        if (secs_since(t0) > timeout_s) {
            ADD_FAILURE() << part << " did not appear within " << timeout_s << " s";
            return false;
        }
        sleep_ms(5);
    }
    const off_t first = file_size(part);
    sleep_ms(500);
    if (plant.poll(&st)) {
        ADD_FAILURE() << "pfr-plant exited (" << st << ") after 0.5 s: the run is too short";
        return false;
    }
    const off_t later = file_size(part);
    if (later <= first) {
        ADD_FAILURE() << part << " did not grow in 0.5 s (" << first << " -> " << later << ")";
        return false;
    }
    std::printf("log grew %lld -> %lld bytes in 0.5 s\n", static_cast<long long>(first),
                static_cast<long long>(later));
    return true;
}

// GIVEN pfr-mcu and pfr-plant running the circle in lock-step, WHEN pfr-mcu is SIGKILLed
// mid-run, THEN pfr-plant stops within 1 s (asserted 1.5 s on a loaded machine) with exit status
// 1 and an error saying pfr-mcu stopped answering, and its log up to that point is intact:
// renamed from .part, readable, ticks > 0, every completed waypoint in order.
TEST(RunHilFaults, KillMcuPlantStopsWithinOneSecondLogIntact) {
    pfr::run::enter_private_netns();
    TempDir tmp;
    const std::string out = tmp / "out";
    auto mcu = spawn(kMcu, {});
    auto plant = spawn(kPlant, {"circle", "--out", out}, tmp / "plant.err");
    ASSERT_TRUE(wait_running(out + "/run.lcmlog.part", *plant));
    ASSERT_EQ(kill(mcu->pid(), SIGKILL), 0);
    const auto t_kill = Clock::now();
    const int rc = wait_for(*plant, 5.0);
    const double stop_s = secs_since(t_kill);
    EXPECT_EQ(mcu->wait(), 128 + SIGKILL);
    std::printf("pfr-plant stopped %.3f s after pfr-mcu was killed (goal < 1 s)\n", stop_s);
    ASSERT_NE(rc, -1) << "pfr-plant still running 5 s after pfr-mcu was killed";
    EXPECT_LT(stop_s, 1.5);
    EXPECT_EQ(rc, 1);
    const std::string err = slurp(tmp / "plant.err");
    std::printf("pfr-plant stderr: %s", err.c_str());
    EXPECT_NE(err.find("stopped answering"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(out + "/run.lcmlog.part"));
    ASSERT_TRUE(fs::exists(out + "/run.lcmlog"));
    pfr::run::LogContents log;
    ASSERT_NO_THROW(log = pfr::run::read_log(out + "/run.lcmlog"));
    EXPECT_GT(log.ticks, 0u);
    EXPECT_GT(log.done_order.size(), 0u);
    EXPECT_LT(log.done_order.size(), log.trace.waypoints_in.size());
    EXPECT_TRUE(in_order_prefix(log.done_order));
    EXPECT_EQ(log.trace.samples.size(), log.ticks);
    const auto pj = read_json(out + "/plant.json");
    EXPECT_EQ(pj.value("outcome", std::string()), "mcu-lost");
    EXPECT_EQ(pj.value("ticks", 0ull), log.ticks);
    EXPECT_EQ(pj.value("command_hash", std::string("plant?")),
              pfr::run::hash_hex(log.command_hash));
    std::printf("log: %llu ticks, %zu waypoints done, final state %s\n",
                static_cast<unsigned long long>(log.ticks), log.done_order.size(),
                log.final_state.c_str());
}

namespace {
// Children of `parent` named `comm` (from /proc/PID/stat), and whether `pid` still runs (a zombie
// or a vanished process does not).
std::vector<pid_t> children_named(pid_t parent, const std::string &comm) {
    std::vector<pid_t> out;
    for (const auto &e : fs::directory_iterator("/proc")) {
        const std::string name = e.path().filename().string();
        if (name.find_first_not_of("0123456789") != std::string::npos) {
            continue;
        }
        const std::string st = slurp(e.path() / "stat");
        const auto l = st.find('(');
        const auto r = st.rfind(')');
        if (l == std::string::npos || r == std::string::npos || r + 4 >= st.size()) {
            continue;
        }
        std::istringstream rest(st.substr(r + 2));
        char state = 0;
        long ppid = 0;
        rest >> state >> ppid;
        if (ppid == parent && st.substr(l + 1, r - l - 1) == comm) {
            out.push_back(static_cast<pid_t>(std::stol(name)));
        }
    }
    return out;
}
bool running(pid_t pid) {
    const std::string st = slurp("/proc/" + std::to_string(pid) + "/stat");
    const auto r = st.rfind(')');
    return r != std::string::npos && r + 2 < st.size() && st[r + 2] != 'Z';
}
} // namespace

// GIVEN `pfr run --mode hil` running the circle (on its private namespace, or with --lcm-url on a
// network it is given: issue 16 finding 7, where the MCU was left an orphan), WHEN it is
// SIGKILLed, THEN the pfr-mcu it started (--exit-with-parent) ends within a second instead of
// living on as an orphan.
class RunHilKill : public ::testing::TestWithParam<bool> {};

TEST_P(RunHilKill, KillPfrRunItsMcuEnds) {
    pfr::run::enter_private_netns(); // with --lcm-url too: the URL's network is this namespace's
    TempDir tmp;
    const std::string out = tmp / "out";
    std::vector<std::string> args = {"run", "circle", "--mode", "hil", "--no-report", "--out", out};
    if (GetParam()) {
        args.insert(args.end(), {"--lcm-url", "udpm://239.255.76.67:7667?ttl=0"});
    }
    auto run_proc = spawn(kPfr, args);
    std::vector<pid_t> mcu;
    for (int i = 0; i < 100 && (mcu.empty() || !fs::exists(out + "/run.lcmlog.part")); i++) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        mcu = children_named(run_proc->pid(), "pfr-mcu");
    }
    ASSERT_EQ(mcu.size(), 1u);
    ASSERT_EQ(kill(run_proc->pid(), SIGKILL), 0);
    EXPECT_EQ(run_proc->wait(), 128 + SIGKILL);
    const auto t_kill = Clock::now();
    while (running(mcu[0]) && secs_since(t_kill) < 5.0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const double gone_s = secs_since(t_kill);
    std::printf("pfr-mcu ended %.3f s after its pfr run was killed\n", gone_s);
    EXPECT_LT(gone_s, 1.0);
    // pfr-plant then loses its MCU and ends by itself.
}

INSTANTIATE_TEST_SUITE_P(RunHilFaults, RunHilKill, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool> &i) {
                             return i.param ? std::string("lcm_url") : std::string("private");
                         });

// GIVEN `pfr run --mode hil` under way, WHEN SIGINT reaches pfr run alone (kill PID: it forwards
// it to its plant) or its whole process group (kill -PGID, as Ctrl-C does: pfr run, pfr-plant and
// pfr-mcu each get one, the plant a second one forwarded), THEN the run stops cleanly: exit 130,
// the plant's log closed and readable, summary.json and plant.json with outcome interrupted,
// and its pfr-mcu gone.
TEST(RunHilFaults, SigintStopsTheRunCleanly) {
    pfr::run::enter_private_netns();
    for (const bool group : {false, true}) {
        SCOPED_TRACE(group ? "SIGINT to the process group" : "SIGINT to pfr run alone");
        TempDir tmp;
        const std::string out = tmp / "out";
        // setsid: the run is its own process group, as a shell's job is.
        auto run_proc = spawn("/usr/bin/setsid",
                              {kPfr, "run", "circle", "--method", "velocity", "--interval", "0.1",
                               "--mode", "hil", "--no-report", "--out", out},
                              tmp / "run.err");
        std::vector<pid_t> mcu;
        for (int i = 0; i < 200 && (mcu.empty() || !fs::exists(out + "/run.lcmlog.part")); i++) {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
            mcu = children_named(run_proc->pid(), "pfr-mcu");
        }
        ASSERT_EQ(mcu.size(), 1u);
        ASSERT_TRUE(wait_running(out + "/run.lcmlog.part", *run_proc));
        ASSERT_EQ(kill(group ? -run_proc->pid() : run_proc->pid(), SIGINT), 0);
        const int rc = wait_for(*run_proc, 10.0);
        EXPECT_EQ(rc, 130) << slurp(tmp / "run.err");
        EXPECT_TRUE(fs::exists(out + "/run.lcmlog"));
        EXPECT_FALSE(fs::exists(out + "/run.lcmlog.part"));
        const auto sum = read_json(out + "/summary.json");
        EXPECT_EQ(sum.value("outcome", std::string()), "interrupted") << sum.dump(2);
        EXPECT_EQ(read_json(out + "/plant.json").value("outcome", std::string()), "interrupted");
        EXPECT_GT(sum.value("ticks", 0ull), 0ull);
        const auto t0 = Clock::now();
        while (running(mcu[0]) && secs_since(t0) < 5.0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        EXPECT_FALSE(running(mcu[0]));
    }
}

// GIVEN pfr-plant waiting for an MCU that never comes (its start-up handshake), WHEN SIGTERM
// reaches it, THEN it stops at once (issue 16 finding 9: it waited out its start-up timeout):
// exit 130, its log closed, plant.json with outcome interrupted.
TEST(RunHilFaults, SigtermEndsThePlantsWaitForAnMcu) {
    pfr::run::enter_private_netns();
    TempDir tmp;
    const std::string out = tmp / "out";
    auto plant = spawn(kPlant, {"linear-1", "--out", out}, tmp / "plant.err");
    ASSERT_TRUE(wait_running(out + "/run.lcmlog.part", *plant));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto t0 = Clock::now();
    ASSERT_EQ(kill(plant->pid(), SIGTERM), 0);
    EXPECT_EQ(wait_for(*plant, 10.0), 130) << slurp(tmp / "plant.err");
    EXPECT_LT(secs_since(t0), 2.0);
    EXPECT_TRUE(fs::exists(out + "/run.lcmlog"));
    EXPECT_EQ(read_json(out + "/plant.json").value("outcome", std::string()), "interrupted");
}

// GIVEN pfr-mcu (--watchdog-ms 200) and pfr-plant running the circle, WHEN pfr-plant is
// SIGKILLed mid-run, THEN within the watchdog time (asserted 1 s) pfr-mcu says "watchdog" on
// stderr and publishes a command with 0 V on every joint, state fault (3), fault EXTERNAL (5);
// and it keeps running, reporting the trip in its status heartbeat.
TEST(RunHilFaults, KillPlantMcuWatchdogDrivesZeroVolts) {
    pfr::run::enter_private_netns();
    TempDir tmp;
    const std::string out = tmp / "out";
    auto mcu = spawn(kMcu, {"--watchdog-ms", "200"}, tmp / "mcu.err");
    auto plant = spawn(kPlant, {"circle", "--out", out}, tmp / "plant.err");
    ASSERT_TRUE(wait_running(out + "/run.lcmlog.part", *plant));

    struct Seen {
        double fault_cmd_s = -1, fault_status_s = -1;
        pfr::drive_command_t cmd{};
        pfr::mcu_status_t status{};
        Clock::time_point t_kill;
        bool killed = false;
        void on_cmd(const lcm::ReceiveBuffer *, const std::string &,
                    const pfr::drive_command_t *c) {
            if (killed && fault_cmd_s < 0 && c->state == 3) {
                fault_cmd_s = secs_since(t_kill);
                cmd = *c;
            }
        }
        void on_status(const lcm::ReceiveBuffer *, const std::string &,
                       const pfr::mcu_status_t *s) {
            if (killed && fault_status_s < 0 && s->watchdog_trips > 0) {
                fault_status_s = secs_since(t_kill);
                status = *s;
            }
        }
    } seen;
    lcm::LCM lc;
    ASSERT_TRUE(lc.good());
    lc.subscribe(PFR_CH_COMMAND, &Seen::on_cmd, &seen);
    lc.subscribe(PFR_CH_STATUS, &Seen::on_status, &seen);
    // Drain what is queued so far (commands of the running loop).
    for (const auto t = Clock::now(); secs_since(t) < 0.2 && lc.handleTimeout(0) > 0;) {
    }

    ASSERT_EQ(kill(plant->pid(), SIGKILL), 0);
    seen.t_kill = Clock::now();
    seen.killed = true;
    EXPECT_EQ(plant->wait(), 128 + SIGKILL);
    double msg_s = -1;
    while (secs_since(seen.t_kill) < 1.5) {
        lc.handleTimeout(5);
        if (msg_s < 0 && slurp(tmp / "mcu.err").find("watchdog") != std::string::npos) {
            msg_s = secs_since(seen.t_kill);
        }
        if (msg_s >= 0 && seen.fault_cmd_s >= 0 && seen.fault_status_s >= 0) {
            break;
        }
    }
    std::printf("after killing pfr-plant: watchdog message at %.3f s, 0 V fault command at "
                "%.3f s, status with the trip at %.3f s (watchdog 200 ms)\n",
                msg_s, seen.fault_cmd_s, seen.fault_status_s);
    const std::string err = slurp(tmp / "mcu.err");
    std::printf("pfr-mcu stderr: %s", err.c_str());
    ASSERT_GE(msg_s, 0.0) << "no watchdog message from pfr-mcu: " << err;
    EXPECT_LT(msg_s, 1.0);
    EXPECT_GE(msg_s, 0.15) << "the watchdog fired before its time";
    ASSERT_GE(seen.fault_cmd_s, 0.0) << "no fault command on " << PFR_CH_COMMAND;
    EXPECT_LT(seen.fault_cmd_s, 1.0);
    for (int j = 0; j < 3; j++) {
        EXPECT_EQ(seen.cmd.volt[j], 0) << "joint " << j;
    }
    EXPECT_EQ(seen.cmd.state, 3);
    EXPECT_EQ(seen.cmd.fault, 5);
    ASSERT_GE(seen.fault_status_s, 0.0) << "no status reporting the watchdog trip";
    EXPECT_EQ(seen.status.watchdog_trips, 1);
    EXPECT_EQ(seen.status.state, 3);
    EXPECT_EQ(seen.status.fault, 5);
    // It keeps running: one trip only, however long the plant stays away ...
    sleep_ms(300);
    int st = 0;
    ASSERT_FALSE(mcu->poll(&st)) << "pfr-mcu exited with status " << st;
    EXPECT_EQ(count_lines(slurp(tmp / "mcu.err"), "pfr-mcu: watchdog"), 1)
        << slurp(tmp / "mcu.err");
    // ... and ready for the host's next run (a new run id), which completes.
    const std::string path = write_tiny_path(tmp);
    EXPECT_EQ(run(kPlant, {path, "--out", tmp / "again", "--run-id", "2"}, 30.0), 0);
    const auto pj = read_json(tmp / "again/plant.json");
    EXPECT_EQ(pj.value("outcome", std::string()), "done") << pj.dump();
    EXPECT_FALSE(mcu->poll(&st)) << "pfr-mcu exited with status " << st;
}

// GIVEN linear-1 in HIL with 5 % of the messages dropped and 5 % duplicated in both nodes,
// WHEN it runs, THEN it completes with the same command_hash as SIL, every waypoint once in order.
TEST(RunHilFaults, DroppedAndDuplicatedMessagesSameHash) {
    pfr::run::enter_private_netns();
    TempDir tmp;
    ASSERT_EQ(pfr_run("linear-1", "sil", tmp / "sil", {}), 0);
    const auto t0 = Clock::now();
    ASSERT_EQ(
        pfr_run("linear-1", "hil", tmp / "hil", {"--drop", "0.05", "--dup", "0.05", "--seed", "3"}),
        0);
    const double wall = secs_since(t0);
    const auto sil = read_json(tmp / "sil/summary.json");
    const auto hil = read_json(tmp / "hil/summary.json");
    const auto pj = read_json(tmp / "hil/plant.json");
    EXPECT_EQ(hil.value("outcome", std::string()), "done");
    EXPECT_TRUE(hil.value("every_waypoint_once_in_order", false));
    EXPECT_EQ(sil.value("command_hash", std::string("sil?")),
              hil.value("command_hash", std::string("hil?")));
    EXPECT_GT(pj.value("dropped", 0), 0);
    EXPECT_GT(pj.value("duplicated", 0), 0);
    EXPECT_GT(pj.value("rerequests", 0), 0);
    std::printf("linear-1 with 5 %% drop/dup: sil %s hil %s, %.2f s; plant dropped %d duplicated "
                "%d rerequests %d chunk retransmits %d stale commands %d\n",
                sil.value("command_hash", std::string()).c_str(),
                hil.value("command_hash", std::string()).c_str(), wall, pj.value("dropped", 0),
                pj.value("duplicated", 0), pj.value("rerequests", 0),
                pj.value("chunk_retransmits", 0), pj.value("stale_commands", 0));
}

// GIVEN a HIL run of linear-1, WHEN pfr-test-inject floods every channel with foreign types,
// truncated buffers and random bytes meanwhile, THEN the run completes with SIL's hash, the MCU's
// status in the log counts rx_rejected > 0, and the plant counts "rejected" > 0.
TEST(RunHilFaults, MalformedMessagesCountedAndIgnored) {
    pfr::run::enter_private_netns();
    TempDir tmp;
    ASSERT_EQ(pfr_run("linear-1", "sil", tmp / "sil", {}), 0);
    auto inject = spawn(kInject, {"3"}, "", tmp / "inject.out");
    sleep_ms(100); // the flood is on before the run starts, and lasts beyond its end
    const auto t0 = Clock::now();
    // pfr run would make a namespace of its own, away from the flood: --lcm-url keeps it in this
    // test's (LCM's default URL, the one pfr-test-inject publishes on).
    auto pfr = spawn(kPfr, {"run", "linear-1", "--mode", "hil", "--out", tmp / "hil", "--no-report",
                            "--lcm-url", "udpm://239.255.76.67:7667?ttl=0"});
    const int rc = wait_for(*pfr, 60.0);
    const double wall = secs_since(t0);
    int st = 0;
    const bool inject_still_on = !inject->poll(&st);
    EXPECT_EQ(wait_for(*inject, 10.0), 0);
    ASSERT_EQ(rc, 0);
    if (!inject_still_on) {
        std::printf("note: the run (%.2f s) outlasted the injection\n", wall);
    }
    const auto sil = read_json(tmp / "sil/summary.json");
    const auto hil = read_json(tmp / "hil/summary.json");
    const auto pj = read_json(tmp / "hil/plant.json");
    EXPECT_EQ(hil.value("outcome", std::string()), "done");
    EXPECT_TRUE(hil.value("every_waypoint_once_in_order", false));
    EXPECT_EQ(sil.value("command_hash", std::string("sil?")),
              hil.value("command_hash", std::string("hil?")));
    int statuses = 0;
    const int32_t mcu_rejected = max_rx_rejected(tmp / "hil/run.lcmlog", &statuses);
    EXPECT_GT(statuses, 0);
    EXPECT_GT(mcu_rejected, 0);
    EXPECT_GT(pj.value("rejected", 0), 0);
    std::printf("malformed flood (%s messages): run %.2f s, hash sil %s hil %s; MCU rx_rejected "
                "%d (max over %d statuses), plant rejected %d\n",
                slurp(tmp / "inject.out").c_str(), wall,
                sil.value("command_hash", std::string()).c_str(),
                hil.value("command_hash", std::string()).c_str(), mcu_rejected, statuses,
                pj.value("rejected", 0));
}

// GIVEN -q WHEN a HIL run completes THEN nothing is written to stdout or stderr: not the summary
// line, nor the plant's progress lines, nor pfr-mcu's "ready".
TEST(RunHilQuiet, QuietSilencesTheChildrenToo) {
    TempDir tmp;
    const std::string cmd = shell_quote(kPfr) + " run linear-1 --mode hil --no-report -q --out " +
                            shell_quote(tmp / "run") + " >" + shell_quote(tmp / "out") + " 2>" +
                            shell_quote(tmp / "err");
    ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(tmp / "err");
    EXPECT_EQ(slurp(tmp / "out"), "");
    EXPECT_EQ(slurp(tmp / "err"), "");
    EXPECT_EQ(read_json(tmp / "run/summary.json").value("outcome", std::string()), "done");
}

// GIVEN lcm-logger recording the bus (inside the run's namespace) WHEN a HIL run goes by THEN
// the recording is a whole pfr log: PFR_RUN_INFO and every tick's PFR_TRUTH are published beside
// the MCU's commands, so reading it gives the plant's own log's ticks, command hash, waypoint order
// and summary figures (every tick the recording holds is the plant's, field for field; a tick
// UDP lost on the way to the logger is counted and named in the verdict's warnings), and
// `pfr report` renders it.
TEST(RunHilLcm, AnLcmLoggerRecordingIsAPfrLog) {
    pfr::run::enter_private_netns();
    TempDir tmp;
    const std::string url = "udpm://239.255.76.67:7667?ttl=0"; // LCM's default, in this namespace
    // A 4 MB socket buffer: with the kernel default (208 KB) the logger, which writes to disk,
    // lost ~0.3 % of the messages of a 12 k-tick run here.
    auto logger =
        spawn("/usr/bin/lcm-logger",
              {"-q", "-f", "--lcm-url=" + url + "&recv_buf_size=4194304", tmp / "bus.lcmlog"});
    sleep_ms(300); // subscribed before the run starts
    const std::string cmd = shell_quote(kPfr) + " run linear-1 --mode hil --lcm-url " +
                            shell_quote(url) + " --no-report -q --out " + shell_quote(tmp / "run");
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    sleep_ms(300); // the last messages reach the logger
    ASSERT_EQ(kill(logger->pid(), SIGINT), 0);
    EXPECT_EQ(wait_for(*logger, 5.0), 0);
    pfr::run::LogContents own, bus;
    ASSERT_NO_THROW(own = pfr::run::read_log(tmp / "run/run.lcmlog"));
    ASSERT_NO_THROW(bus = pfr::run::read_log(tmp / "bus.lcmlog"));
    EXPECT_GT(own.ticks, 1000u);
    EXPECT_EQ(own.gap_ticks, 0u);
    // UDP can drop a datagram on the way to the logger (~0.3 % of a run's on a quiet machine, up
    // to ~20 % seen with both cores busy building: lcm-logger's socket buffer overflows): such
    // ticks are counted, and every tick the recording has is the plant's, field for field. The
    // bound only keeps the comparison from being vacuous; the loss rate is the machine's, not
    // pfr's.
    std::printf("recording: %llu of %llu ticks, %llu lost in transit to the logger\n",
                static_cast<unsigned long long>(bus.trace.samples.size()),
                static_cast<unsigned long long>(own.ticks),
                static_cast<unsigned long long>(bus.gap_ticks));
    // It may lose the run's last ticks too (seen once under make sanitize: 8 of 12411): the
    // recording's PFR_RUN_END says how many the run applied, and read_log counts them missing
    // (tail_ticks, part of gap_ticks) instead of refusing the recording.
    EXPECT_EQ(bus.trace.samples.size() + bus.gap_ticks, own.ticks);
    EXPECT_EQ(bus.ticks + bus.tail_ticks, own.ticks);
    EXPECT_LT(bus.gap_ticks, own.ticks / 2);
    std::size_t j = 0;
    for (const auto &b : bus.trace.samples) {
        while (j < own.trace.samples.size() && own.trace.samples[j].tick < b.tick) {
            j++;
        }
        ASSERT_LT(j, own.trace.samples.size());
        const auto &o = own.trace.samples[j];
        ASSERT_EQ(o.tick, b.tick);
        ASSERT_EQ(o.volt, b.volt) << b.tick;
        ASSERT_EQ(o.tip_in, b.tip_in) << b.tick;
        ASSERT_EQ(o.ref_q, b.ref_q) << b.tick;
    }
    pfr::run::RunMeta meta;
    meta.mode = "hil";
    meta.outcome = "done";
    const auto a = pfr::run::make_summary(own, meta);
    const auto b = pfr::run::make_summary(bus, meta);
    if (bus.gap_ticks == 0) { // a whole recording: the same run
        EXPECT_EQ(bus.command_hash, own.command_hash);
        EXPECT_EQ(bus.done_order, own.done_order);
        for (const char *k :
             {"peak_path_error_in", "peak_path_distance_in", "rms_path_distance_in",
              "completion_time_s", "every_waypoint_once_in_order", "command_hash"}) {
            EXPECT_EQ(a[k], b[k]) << k;
        }
    } else {
        EXPECT_EQ(b.value("log_gap_ticks", 0ull), bus.gap_ticks);
        EXPECT_EQ(b.value("log_tail_ticks", 0ull), bus.tail_ticks);
        EXPECT_FALSE(b["verdict"]["warnings"].empty());
    }
    const auto sum = read_json(tmp / "run/summary.json");
    EXPECT_EQ(a["command_hash"], sum["command_hash"]);
    const std::string rep = shell_quote(kPfr) + " report " + shell_quote(tmp / "bus.lcmlog") +
                            " --out " + shell_quote(tmp / "rep") + " >/dev/null";
    EXPECT_EQ(std::system(rep.c_str()), 0);
    EXPECT_TRUE(fs::exists(tmp / "rep/index.html"));
}

// GIVEN one long-lived pfr-mcu (as on a second machine with --lcm-url) and a finished run,
// WHEN pfr-plant runs the same path again (a fresh run id by default, or a new one given), THEN
// each run completes with the same command_hash; and WHEN it reuses the id of the run just
// finished, THEN it fails at once with a message saying so (the MCU cannot tell that config from
// a late re-send of the finished run's, so it keeps the old run).
TEST(RunHilLongLivedMcu, ServesConsecutiveRuns) {
    pfr::run::enter_private_netns();
    TempDir tmp;
    const std::string path = write_tiny_path(tmp);
    auto mcu = spawn(kMcu, {}, tmp / "mcu.err");
    ASSERT_EQ(run(kPlant, {path, "--out", tmp / "first"}, 30.0), 0);
    const auto first = read_json(tmp / "first/plant.json");
    EXPECT_EQ(first.value("outcome", std::string()), "done");
    ASSERT_EQ(run(kPlant, {path, "--out", tmp / "fresh-id"}, 30.0), 0);
    EXPECT_EQ(read_json(tmp / "fresh-id/plant.json").value("command_hash", std::string("3?")),
              first.value("command_hash", std::string("1?")));
    ASSERT_EQ(run(kPlant, {path, "--out", tmp / "new-id", "--run-id", "2"}, 30.0), 0);
    const auto new_id = read_json(tmp / "new-id/plant.json");
    EXPECT_EQ(new_id.value("command_hash", std::string("2?")),
              first.value("command_hash", std::string("1?")));
    // The same run id as a finished run: a clear error, not a hang or a misleading timeout.
    const std::string err = tmp / "same-id.err";
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(run(kPlant, {path, "--out", tmp / "same-id", "--run-id", "2"}, 30.0, err), 1);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
    EXPECT_NE(slurp(err).find("already ran run id 2"), std::string::npos) << slurp(err);
    int st = 0;
    EXPECT_FALSE(mcu->poll(&st)) << "pfr-mcu exited with status " << st;
}

// GIVEN one network namespace (this test's), WHEN two `pfr run --mode hil` start in it at once,
// THEN each makes its own namespace, so neither MCU takes the other's configuration: both finish
// done with the same hash (inheriting the enclosing namespace, one lost its MCU after 58 ticks).
TEST(RunHilParallel, TwoRunsInOneNamespaceDoNotCross) {
    pfr::run::enter_private_netns();
    TempDir tmp;
    std::vector<std::unique_ptr<Child>> runs;
    for (const char *d : {"a", "b"}) {
        runs.push_back(spawn(
            kPfr, {"run", "linear-1", "--mode", "hil", "--no-report", "--quiet", "--out", tmp / d},
            tmp / (std::string(d) + ".err")));
    }
    for (auto &r : runs) {
        EXPECT_EQ(r->wait(), 0);
    }
    const auto a = read_json(tmp / "a/summary.json");
    const auto b = read_json(tmp / "b/summary.json");
    EXPECT_EQ(a.value("outcome", std::string()), "done") << slurp(tmp / "a.err");
    EXPECT_EQ(b.value("outcome", std::string()), "done") << slurp(tmp / "b.err");
    EXPECT_EQ(a.value("command_hash", std::string("a?")),
              b.value("command_hash", std::string("b?")));
}

// ---------------------------------------------------------------------------------------------
// 7. Bad options.

// GIVEN a bad option or a missing path, WHEN pfr run / pfr-mcu / pfr-plant start, THEN each exits
// 2 at once with a message on stderr naming the option or file, and writes no summary.json.
TEST(RunHilBadOptions, ExitTwoWithClearMessage) {
    pfr::run::enter_private_netns(); // should one of them not exit, it stays in here
    TempDir tmp;
    struct Bad {
        std::string exe;
        std::vector<std::string> args;
        std::string names;
    };
    const std::string o = tmp / "out";
    // A path whose last waypoint (60 in) is beyond the MCU's position limit (50.27 in).
    const std::string far = tmp / "far.toml";
    std::ofstream(far) << "workspace = [1000, 1000, 1000]\nmax_step = 10\n[[segment]]\n"
                          "kind = \"line\"\nto = [60, 0, 0]\n";
    // A path that does not ask for spherical limiting (the shipped ones do): its start, the
    // origin, is outside the articulated arm's reach sphere.
    const std::string nosphli = tmp / "nosphli.toml";
    std::ofstream(nosphli) << "[[segment]]\nkind = \"line\"\nto = [0.9, 0.5, 0.5]\n";
    const std::vector<Bad> cases = {
        {kPfr, {"run", "linear-1", "--method", "foo", "--out", o + "1"}, "--method"},
        {kPfr, {"run", "nosuchpath", "--out", o + "2"}, "nosuchpath"},
        {kPfr, {"run", "linear-1", "--tv", "-1", "--out", o + "3"}, "--tv"},
        {kPfr, {"run", "linear-1", "--mode", "hil", "--drop", "2", "--out", o + "4"}, "--drop"},
        {kMcu, {"--drop", "2"}, "--drop"},
        {kMcu, {"--watchdog-ms", "0"}, "--watchdog-ms"},
        {kPfr,
         {"run", "linear-1", "--mode", "hil", "--startup-timeout-s", "0", "--out", o + "4s"},
         "--startup-timeout-s"},
        {kPlant,
         {"linear-1", "--startup-timeout-s", "nan", "--out", o + "4t"},
         "--startup-timeout-s"},
        {kPlant, {"linear-1", "--tick", "0", "--out", o + "5"}, "--tick"},
        {kPlant, {"nosuchpath", "--out", o + "6"}, "nosuchpath"},
        {kPfr,
         {"run", "linear-1", "--tick", "1e-3", "--sample-divider", "10000", "--out", o + "7"},
         "--sample-divider"},
        {kPfr, {"run", "linear-1", "--max-time", "1e300", "--out", o + "8"}, "--max-time"},
        {kPfr, {"run", far, "--out", o + "9"}, "position limit"},
        {kPlant, {far, "--out", o + "10"}, "position limit"},
        {kPfr, {"run", "linear-1", "--out", "/proc/self/pfr"}, "--out"},
        {kPfr, {"report", "/proc/self"}, "/proc/self/run.lcmlog"},
        {kPfr, {"run", "linear-1", "--encoder-noise", "-1", "--out", o + "11"}, "--encoder-noise"},
        {kPlant, {"linear-1", "--tach-noise", "nan", "--out", o + "12"}, "--tach-noise"},
        // The articulated arm: a point outside the reach sphere without limiting, a point in
        // the keep-out sphere, an unknown model, keep-out radii out of range, a bad robot.
        {kPfr, {"run", nosphli, "--robot", "articulated", "--out", o + "13"}, "reach sphere"},
        {kPfr,
         {"run", "linear-3", "--robot", "articulated", "--sph-limit", "--out", o + "14"},
         "waypoint 168"},
        {kPfr,
         {"run", "circle", "--robot", "articulated", "--sph-limit", "--dynamics", "newton", "--out",
          o + "15"},
         "--dynamics"},
        {kPfr,
         {"run", "circle", "--robot", "articulated", "--sph-limit", "--keep-out", "0", "--out",
          o + "16"},
         "--keep-out"},
        {kPlant,
         {"circle", "--robot", "articulated", "--sph-limit", "--keep-out", "0.5", "--out",
          o + "17"},
         "--keep-out"},
        {kPfr, {"run", "circle", "--robot", "nosuchrobot", "--out", o + "18"}, "nosuchrobot"},
        {kPfr,
         {"step", "--robot", "articulated", "--joint", "2", "--size", "0.1", "--pose", "0,1,9"},
         "--pose"},
        {kPfr,
         {"run", "circle", "--robot", "articulated", "--sph-limit", "--set", "servo.k1=9", "--out",
          o + "19"},
         "servo.k1"},
        // Issue 16 finding 2: a run whose time limit exceeds --max-ticks (here 10^11 ticks,
        // ~44 TB of log; and the path-derived 19.75 s at 1 us) is refused before it starts,
        // by pfr run and pfr-plant alike, naming the estimate and the option that raises it.
        {kPfr,
         {"run", "linear-1", "--tick", "1e-6", "--max-time", "1e5", "--no-report", "--out",
          o + "20"},
         "--max-ticks: this run may take up to 100000000000 ticks"},
        {kPfr, {"run", "linear-1", "--tick", "1e-6", "--out", o + "21"}, "19750000 ticks"},
        {kPlant, {"linear-1", "--tick", "1e-6", "--out", o + "22"}, "--max-ticks"},
        {kPfr, {"run", "linear-1", "--max-ticks", "999", "--out", o + "23"}, "--max-ticks"},
        {kPfr, {"run", "circle", "--max-ticks", "1000", "--out", o + "24"}, "GB of run.lcmlog"},
        {kPfr,
         {"run", "linear-1", "--max-dv", "0.2", "--out", o + "25"},
         "--max-dv: the velocity method's"},
        // Finding 9: an LCM URL liblcm has no provider for is bad input, before any output.
        {kPfr,
         {"run", "linear-1", "--mode", "hil", "--lcm-url", "bogus://x", "--out", o + "26"},
         "--lcm-url: \"bogus://x\" is not PROVIDER://"},
        {kPlant, {"linear-1", "--lcm-url", "udpm:/x", "--out", o + "27"}, "--lcm-url"},
        {kMcu, {"--lcm-url", "bogus://x"}, "--lcm-url"},
    };
    int i = 0;
    for (const auto &c : cases) {
        const std::string err = tmp / ("err" + std::to_string(i++));
        const std::string what = fs::path(c.exe).filename().string() + " " + joined(c.args);
        EXPECT_EQ(run(c.exe, c.args, 10.0, err), 2) << what;
        const std::string msg = slurp(err);
        EXPECT_NE(msg.find(c.names), std::string::npos) << what << ": stderr: " << msg;
        std::printf("%s -> %s", what.c_str(), msg.c_str());
    }
    for (int k = 1; k <= 27; k++) {
        EXPECT_FALSE(fs::exists(o + std::to_string(k) + "/summary.json")) << o << k;
        // Bad input is found before the run starts: no output directory either.
        if (k >= 13) {
            EXPECT_FALSE(fs::exists(o + std::to_string(k))) << o << k;
        }
    }
}

} // namespace
