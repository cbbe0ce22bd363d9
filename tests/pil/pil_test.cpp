// PIL tests: pfr-pil + the Cortex-M3 app image under QEMU closing the loop with the real
// pfr-plant; the --serial path with a pseudo-terminal pair standing in for the board; the
// bridge's stream splitting; bad options. LCM processes run in a private network namespace.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pfr/drive_command_t.hpp"
#include "pfr/mcu_status_t.hpp"
#include "pfr/run/eventlog.hpp"
#include "pfr/run/outputs.hpp"
#include "pfr/run/process.hpp"
#include "pfr/sensor_state_t.hpp"
#include "pfr_channels.h"
#include "pil.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using pfr::pil::Bytes;
using pfr::run::Child;

namespace {

const std::string kPfr = PFR_BIN;
const std::string kPlant = PFR_PLANT_BIN;
const std::string kPil = PFR_PIL_BIN;
const std::string kElf = PFR_PIL_APP_ELF;
const std::string kQemu = PFR_QEMU;

double secs_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

void sleep_ms(int ms) {
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

bool exists(const std::string &p) {
    struct stat st {};
    return stat(p.c_str(), &st) == 0;
}

// A fresh directory under /tmp, removed at the end unless the test failed.
class TempDir {
  public:
    TempDir() {
        char tmpl[] = "/tmp/pfr-test-pil.XXXXXX";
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

  private:
    std::string path_;
};

std::string shell_quote(const std::string &s) {
    std::string q = "'";
    for (char c : s) {
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
}

// EXE ARGS with stderr to err_file, through `sh -c 'exec ...'` so the pid is the program's.
std::unique_ptr<Child> spawn(const std::string &exe, const std::vector<std::string> &args,
                             const std::string &err_file, const std::string &out_file = "") {
    std::string cmd = "exec " + shell_quote(exe);
    for (const auto &a : args) {
        cmd += " " + shell_quote(a);
    }
    cmd += " 2>" + shell_quote(err_file);
    if (!out_file.empty()) {
        cmd += " >" + shell_quote(out_file);
    }
    return std::make_unique<Child>("/bin/sh", std::vector<std::string>{"-c", cmd});
}

int wait_for(Child &c, double timeout_s) {
    const auto t0 = Clock::now();
    int st = 0;
    while (!c.poll(&st)) {
        if (secs_since(t0) > timeout_s) {
            return -1;
        }
        sleep_ms(5);
    }
    return st;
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

::testing::AssertionResult have_board() {
    if (kQemu.empty() || kQemu.find("NOTFOUND") != std::string::npos || !exists(kQemu)) {
        return ::testing::AssertionFailure()
               << "qemu-system-arm not found; install it (tools/install-deps.sh), re-run cmake";
    }
    if (!exists(kElf)) {
        return ::testing::AssertionFailure()
               << "no app image at " << kElf << ": run `make firmware` first (`make test` does)";
    }
    return ::testing::AssertionSuccess();
}

struct PilRun {
    nlohmann::json plant;  // pfr-plant's plant.json
    nlohmann::json bridge; // pfr-pil --stats
    pfr::run::LogContents log;
    double wall_s = 0.0;
    std::string bridge_err;
};

// pfr-pil (QEMU on the app image) and pfr-plant PATH in this namespace; the plant runs to its
// end, then the bridge is stopped with SIGTERM and must exit 0 with QEMU gone.
void run_pil(const TempDir &tmp, const std::string &path,
             const std::vector<std::string> &plant_opts, const std::vector<std::string> &pil_opts,
             PilRun *out) {
    std::vector<std::string> pa = {"--image", kElf, "--stats", tmp / "pil.json"};
    pa.insert(pa.end(), pil_opts.begin(), pil_opts.end());
    auto pil = spawn(kPil, pa, tmp / "pil.err");
    std::vector<std::string> args = {path, "--out", tmp / "pil"};
    args.insert(args.end(), plant_opts.begin(), plant_opts.end());
    const auto t0 = Clock::now();
    auto plant = spawn(kPlant, args, tmp / "plant.err");
    const int rc = wait_for(*plant, 600.0);
    out->wall_s = secs_since(t0);
    int st = 0;
    EXPECT_FALSE(pil->poll(&st)) << "pfr-pil ended during the run (" << st
                                 << "): " << slurp(tmp / "pil.err");
    kill(pil->pid(), SIGTERM);
    const int prc = wait_for(*pil, 10.0);
    out->bridge_err = slurp(tmp / "pil.err");
    std::printf("pfr-pil stderr:\n%s", out->bridge_err.c_str());
    ASSERT_EQ(rc, 0) << "pfr-plant: " << slurp(tmp / "plant.err");
    EXPECT_EQ(prc, 0) << "pfr-pil after SIGTERM";
    out->plant = read_json(tmp / "pil/plant.json");
    out->bridge = read_json(tmp / "pil.json");
    const long qpid = out->bridge.value("qemu_pid", -1L);
    ASSERT_GT(qpid, 0);
    EXPECT_NE(kill(static_cast<pid_t>(qpid), 0), 0) << "QEMU (pid " << qpid << ") outlived pfr-pil";
    ASSERT_NO_THROW(out->log = pfr::run::read_log(tmp / "pil/run.lcmlog"));
}

::testing::AssertionResult in_order(const std::vector<uint32_t> &order, std::size_t n) {
    if (order.size() != n) {
        return ::testing::AssertionFailure()
               << order.size() << " waypoints done, " << n << " in the path";
    }
    for (std::size_t i = 0; i < order.size(); i++) {
        if (order[i] != i) {
            return ::testing::AssertionFailure()
                   << "done_order[" << i << "] = " << order[i] << ", expected " << i;
        }
    }
    return ::testing::AssertionSuccess();
}

// ---------------------------------------------------------------------------------------------
// 1. The loop closed through the Cortex-M3 image: the same command stream as SIL.

// GIVEN linear-1 (position method, STEP) with noisy encoders and tachs in SIL, WHEN the same run
// goes through pfr-plant and pfr-pil with the bridge flipping bytes at P = 1e-3 both ways, THEN
// it still completes, every waypoint once in order, with SIL's ticks and command hash (lost
// commands are re-requested with the same noisy state, lost chunks re-sent); both ends counted
// bad frames: the bridge's decoder, and the board's link decoder (its last status in the log).
TEST(PilQemu, Linear1NoisySensorsCorruptLineSameHashAsSil) {
    ASSERT_TRUE(have_board());
    pfr::run::enter_private_netns();
    TempDir tmp;
    const std::vector<std::string> noise = {"--encoder-noise", "2e-4", "--tach-noise", "0.02",
                                            "--sensor-seed",   "5"};
    std::vector<std::string> sa = {"run",   "linear-1",  "--mode",      "sil",
                                   "--out", tmp / "sil", "--no-report", "-q"};
    sa.insert(sa.end(), noise.begin(), noise.end());
    Child sil(kPfr, sa);
    ASSERT_EQ(sil.wait(), 0);
    const auto s = read_json(tmp / "sil/summary.json");
    PilRun r;
    run_pil(tmp, "linear-1", noise, {"--corrupt", "1e-3", "--seed", "7"}, &r);
    if (HasFatalFailure()) {
        return;
    }
    EXPECT_EQ(r.plant.value("outcome", std::string()), "done");
    EXPECT_TRUE(in_order(r.log.done_order, r.log.trace.waypoints_in.size()));
    EXPECT_EQ(r.log.final_state, "done");
    EXPECT_EQ(r.plant.value("ticks", 0ull), s.value("ticks", 1ull));
    EXPECT_EQ(r.plant.value("command_hash", std::string("pil?")),
              s.value("command_hash", std::string("sil?")));
    EXPECT_EQ(r.plant.value("command_hash", std::string("pil?")),
              pfr::run::hash_hex(r.log.command_hash));
    // The noise is on: the same path without it has another hash.
    Child clean(kPfr,
                {"run", "linear-1", "--mode", "sil", "--out", tmp / "clean", "--no-report", "-q"});
    ASSERT_EQ(clean.wait(), 0);
    EXPECT_NE(read_json(tmp / "clean/summary.json").value("command_hash", std::string()),
              s.value("command_hash", std::string()));
    EXPECT_NE(r.bridge_err.find("pfr-pil: board: pfr-fw lm3s6965 "), std::string::npos);
    uint64_t host_bad = 0;
    for (const auto &[k, v] : r.bridge["bad_frames_from_board"].items()) {
        host_bad += v.get<uint64_t>();
    }
    ASSERT_TRUE(r.log.have_status) << "no MCU status in the log";
    int64_t board_bad = 0;
    for (const int32_t n : r.log.last_status.link_bad) {
        board_bad += n;
    }
    EXPECT_GT(r.bridge.value("corrupted_to_board", 0ull), 0u);
    EXPECT_GT(r.bridge.value("corrupted_from_board", 0ull), 0u);
    EXPECT_GT(host_bad, 0u);
    EXPECT_GT(board_bad, 0);
    // Every bad frame the board's decoder saw reached the app as a transport error.
    EXPECT_GE(r.log.last_status.rx_rejected, board_bad);
    std::printf(
        "linear-1 PIL, noisy sensors, P = 1e-3: %s, hash pil %s sil %s, %.2f s; bytes flipped "
        "to/from board %llu/%llu, bad frames counted by the bridge %llu, by the board %lld "
        "(crc %d cobs %d too_long %d too_short %d channel %d), plant re-requests %llu\n",
        r.plant.value("outcome", std::string()).c_str(),
        r.plant.value("command_hash", std::string()).c_str(),
        s.value("command_hash", std::string()).c_str(), r.wall_s,
        r.bridge.value("corrupted_to_board", 0ull), r.bridge.value("corrupted_from_board", 0ull),
        static_cast<unsigned long long>(host_bad), static_cast<long long>(board_bad),
        r.log.last_status.link_bad[0], r.log.last_status.link_bad[1], r.log.last_status.link_bad[2],
        r.log.last_status.link_bad[3], r.log.last_status.link_bad[4],
        r.plant.value("rerequests", 0ull));
}

// The children of pid (from /proc), e.g. the QEMU a pfr-pil started.
std::vector<pid_t> children_of(pid_t pid) {
    std::ifstream f("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
    std::vector<pid_t> v;
    for (long c; f >> c;) {
        v.push_back(static_cast<pid_t>(c));
    }
    return v;
}

// GIVEN pfr-plant running linear-1 through pfr-pil, WHEN QEMU is SIGKILLed mid-run, THEN the
// bridge exits 1 saying QEMU died, the plant declares the MCU lost (exit 1, "stopped
// answering") within 2 s, and nothing is left running.
TEST(PilQemu, QemuKilledMidRunPlantDeclaresMcuLost) {
    ASSERT_TRUE(have_board());
    pfr::run::enter_private_netns();
    TempDir tmp;
    auto pil = spawn(kPil, {"--image", kElf}, tmp / "pil.err");
    auto plant = spawn(kPlant, {"linear-1", "--out", tmp / "out"}, tmp / "plant.err");
    // Running: the log under construction grows.
    const auto t0 = Clock::now();
    const auto log_size = [&] {
        std::error_code ec;
        const auto n = fs::file_size(tmp / "out/run.lcmlog.part", ec);
        return ec ? 0u : n;
    };
    while (log_size() < 200000u && secs_since(t0) < 30.0) {
        sleep_ms(20);
    }
    ASSERT_LT(secs_since(t0), 30.0) << "the run did not get going: " << slurp(tmp / "plant.err");
    const auto kids = children_of(pil->pid());
    ASSERT_EQ(kids.size(), 1u) << "pfr-pil should have one child, QEMU";
    ASSERT_EQ(kill(kids[0], SIGKILL), 0);
    const auto t_kill = Clock::now();
    const int prc = wait_for(*pil, 5.0);
    const int rc = wait_for(*plant, 5.0);
    const double stop_s = secs_since(t_kill);
    const std::string perr = slurp(tmp / "pil.err");
    const std::string err = slurp(tmp / "plant.err");
    std::printf("QEMU killed: pfr-pil exit %d, pfr-plant exit %d %.2f s later\npfr-pil: %s"
                "pfr-plant: %s",
                prc, rc, stop_s, perr.c_str(), err.c_str());
    EXPECT_EQ(prc, 1);
    EXPECT_NE(perr.find("exited with status"), std::string::npos) << perr;
    EXPECT_EQ(rc, 1);
    EXPECT_LT(stop_s, 2.0);
    EXPECT_NE(err.find("stopped answering"), std::string::npos) << err;
    EXPECT_NE(kill(kids[0], 0), 0) << "QEMU still there";
}

bool gone_within(pid_t pid, double timeout_s) {
    const auto t0 = Clock::now();
    while (kill(pid, 0) == 0) {
        if (secs_since(t0) > timeout_s) {
            return false;
        }
        sleep_ms(10);
    }
    return true;
}

// Waits for pid's only child (QEMU) to appear; 0 if it does not within 5 s.
pid_t qemu_of(pid_t pid) {
    const auto t0 = Clock::now();
    while (secs_since(t0) < 5.0) {
        const auto kids = children_of(pid);
        if (kids.size() == 1u) {
            return kids[0];
        }
        sleep_ms(10);
    }
    return 0;
}

// GIVEN pfr-pil running QEMU, WHEN pfr-pil is SIGKILLed (no chance to clean up), THEN QEMU ends
// too (PR_SET_PDEATHSIG); and GIVEN pfr-pil --exit-with-parent, WHEN its parent ends, THEN it and
// its QEMU end.
TEST(PilQemu, NoOrphanQemu) {
    ASSERT_TRUE(have_board());
    pfr::run::enter_private_netns();
    TempDir tmp;
    {
        auto pil = spawn(kPil, {"--image", kElf}, tmp / "pil.err");
        const pid_t q = qemu_of(pil->pid());
        ASSERT_GT(q, 0);
        ASSERT_EQ(kill(pil->pid(), SIGKILL), 0);
        EXPECT_EQ(pil->wait(), 128 + SIGKILL);
        EXPECT_TRUE(gone_within(q, 2.0)) << "QEMU outlived a SIGKILLed pfr-pil";
    }
    {
        const std::string cmd = "exec 2>" + shell_quote(tmp / "pil2.err") + "; " +
                                shell_quote(kPil) + " --exit-with-parent --image " +
                                shell_quote(kElf) + " & echo $! >" + shell_quote(tmp / "pid") +
                                "; sleep 2";
        Child sh("/bin/sh", {"-c", cmd});
        const auto t0 = Clock::now();
        while (slurp(tmp / "pid").empty() && secs_since(t0) < 5.0) {
            sleep_ms(10);
        }
        const auto pil = static_cast<pid_t>(std::stol(slurp(tmp / "pid")));
        const pid_t q = qemu_of(pil);
        ASSERT_GT(q, 0);
        EXPECT_EQ(sh.wait(), 0);
        EXPECT_TRUE(gone_within(pil, 3.0)) << "pfr-pil --exit-with-parent outlived its parent";
        EXPECT_TRUE(gone_within(q, 3.0)) << "its QEMU too";
        std::printf("pfr-pil --exit-with-parent after its parent ended:\n%s",
                    slurp(tmp / "pil2.err").c_str());
    }
}

// ---------------------------------------------------------------------------------------------
// 2. --serial: a pseudo-terminal pair stands in for the board.

// Reads the master until a valid frame arrives or the deadline passes.
bool read_frame(int fd, link_decoder_t *d, pfr::pil::Bytes *payload, uint8_t *ch,
                Clock::time_point deadline) {
    while (Clock::now() < deadline) {
        pollfd p{fd, POLLIN, 0};
        if (poll(&p, 1, 20) <= 0) {
            continue;
        }
        uint8_t b;
        if (read(fd, &b, 1) != 1) {
            sleep_ms(5);
            continue;
        }
        link_frame_t f{};
        if (link_feed(d, b, &f) == LINK_FRAME) {
            payload->assign(f.payload, f.payload + f.len);
            *ch = static_cast<uint8_t>(f.ch);
            return true;
        }
    }
    return false;
}

void write_all(int fd, const Bytes &b) {
    std::size_t off = 0;
    while (off < b.size()) {
        const ssize_t w = write(fd, b.data() + off, b.size() - off);
        if (w > 0) {
            off += static_cast<std::size_t>(w);
        } else {
            sleep_ms(1);
        }
    }
}

Bytes frame(uint8_t ch, const Bytes &payload) {
    Bytes out(LINK_FRAME_MAX(payload.size()));
    out.resize(link_encode(ch, payload.data(), payload.size(), out.data(), out.size()));
    return out;
}

struct CommandSink {
    std::vector<Bytes> got;
    void on(const lcm::ReceiveBuffer *rb, const std::string &) {
        const auto *p = static_cast<const uint8_t *>(rb->data);
        got.emplace_back(p, p + rb->data_size);
    }
};

// GIVEN pfr-pil --serial on the slave end of a pty, and this test playing the board on the
// master end (framing with firmware/link), WHEN the "board" says a console line and its link's
// 0x00, a sensor state is published on PFR_STATE, and the board answers with a drive-command
// frame, THEN the state arrives at the board as one frame on HAL_CH_STATE with the LCM bytes
// unchanged, the command is published on PFR_COMMAND unchanged, and the console line is on the
// bridge's stderr, not on LCM.
TEST(PilSerial, PtyStandsInForBoardOneExchangeEachWay) {
    pfr::run::enter_private_netns();
    TempDir tmp;
    int master = -1;
    int slave = -1;
    char name[256] = {};
    ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
    termios t{};
    ASSERT_EQ(tcgetattr(slave, &t), 0);
    cfmakeraw(&t); // no echo of what the "board" writes before the bridge sets raw mode itself
    ASSERT_EQ(tcsetattr(slave, TCSANOW, &t), 0);
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
    auto pil = spawn(kPil, {"--serial", name, "--baud", "115200", "--stats", tmp / "pil.json"},
                     tmp / "pil.err");

    lcm::LCM lcm;
    ASSERT_TRUE(lcm.good());
    CommandSink sink;
    lcm.subscribe(PFR_CH_COMMAND, &CommandSink::on, &sink);

    pfr::sensor_state_t state{};
    state.utime = 123;
    state.tick = 42;
    state.run_id = 7;
    state.num_joints = 3;
    for (int j = 0; j < 3; j++) {
        state.pos[j] = 1000 * (j + 1);
        state.vel[j] = -77 * (j + 1);
    }
    Bytes state_bytes(static_cast<std::size_t>(state.getEncodedSize()));
    state.encode(state_bytes.data(), 0, static_cast<int>(state_bytes.size()));

    // The bridge flushes the line when it opens it: repeat boot line and state until through.
    const std::string banner = "pfr-fw fake-board 0.0\r\n";
    Bytes boot(banner.begin(), banner.end());
    boot.push_back(0u);
    link_decoder_t dec;
    link_decoder_init(&dec);
    Bytes got;
    uint8_t ch = 0xFF;
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    bool through = false;
    while (!through && Clock::now() < deadline) {
        write_all(master, boot);
        lcm.publish(PFR_CH_STATE, &state);
        through =
            read_frame(master, &dec, &got, &ch, Clock::now() + std::chrono::milliseconds(200));
    }
    ASSERT_TRUE(through) << "no frame from the bridge within 10 s: " << slurp(tmp / "pil.err");
    EXPECT_EQ(ch, HAL_CH_STATE);
    EXPECT_EQ(got, state_bytes) << "the state's lcm-gen bytes, unchanged";

    pfr::drive_command_t cmd{};
    cmd.utime = 123;
    cmd.tick = 42;
    cmd.run_id = 7;
    cmd.num_joints = 3;
    cmd.volt[0] = 5 << 16;
    cmd.volt[2] = -(3 << 16);
    cmd.wp_index = 2;
    cmd.chunk_ack = 1;
    Bytes cmd_bytes(static_cast<std::size_t>(cmd.getEncodedSize()));
    cmd.encode(cmd_bytes.data(), 0, static_cast<int>(cmd_bytes.size()));
    write_all(master, frame(HAL_CH_COMMAND, cmd_bytes));
    const auto t1 = Clock::now();
    while (sink.got.empty() && secs_since(t1) < 5.0) {
        lcm.handleTimeout(50);
    }
    ASSERT_EQ(sink.got.size(), 1u) << "PFR_COMMAND publications";
    EXPECT_EQ(sink.got[0], cmd_bytes);

    kill(pil->pid(), SIGTERM);
    EXPECT_EQ(wait_for(*pil, 10.0), 0);
    const std::string err = slurp(tmp / "pil.err");
    std::printf("pfr-pil stderr:\n%s", err.c_str());
    EXPECT_NE(err.find("pfr-pil: board: pfr-fw fake-board 0.0\n"), std::string::npos) << err;
    const auto j = read_json(tmp / "pil.json");
    EXPECT_EQ(j.value("published", 0ull), 1u);
    EXPECT_GE(j.value("console_lines", 0ull), 1u);
    for (const auto &[k, v] : j["bad_frames_from_board"].items()) {
        EXPECT_EQ(v.get<uint64_t>(), 0u) << k;
    }
    close(master);
    close(slave);
}

// ---------------------------------------------------------------------------------------------
// 3. The bridge's pieces.

// GIVEN a byte stream from the board of console text, frames, garbage and a corrupted frame,
// split arbitrarily, THEN the reader yields exactly the lines, the valid frames in order and the
// bad ones counted by reason; a frame made only of printable bytes ending in LF is still a frame.
TEST(PilReader, SplitsConsoleFramesAndBadFrames) {
    const Bytes f1 = frame(HAL_CH_STATUS, Bytes{1, 2, 3, 0, 0, 5});
    const Bytes f2 = frame(HAL_CH_COMMAND, Bytes(300, 0x41));
    Bytes f3 = frame(HAL_CH_COMMAND, Bytes{9, 9, 9});
    f3[2] ^= 0x10; // CRC
    Bytes in;
    const std::string banner = "pfr-fw lm3s6965 0.1.0 app\r\n";
    in.insert(in.end(), banner.begin(), banner.end());
    in.push_back(0u);
    in.insert(in.end(), f1.begin(), f1.end());
    in.insert(in.end(), {0u, 0u}); // idle delimiters
    in.insert(in.end(), f3.begin(), f3.end());
    in.insert(in.end(), {0x01u, 0x07u, 0x00u}); // bad COBS
    in.insert(in.end(), f2.begin(), f2.end());
    const std::string wd = "pfr-mcu: watchdog\r\n";
    in.insert(in.end(), wd.begin(), wd.end());
    in.push_back(0u);
    for (std::size_t step : {std::size_t{1}, std::size_t{7}, in.size()}) {
        pfr::pil::BoardReader r;
        std::vector<pfr::pil::BoardReader::Event> ev;
        EXPECT_FALSE(r.saw_delimiter());
        for (std::size_t i = 0; i < in.size(); i += step) {
            r.feed(in.data() + i, std::min(step, in.size() - i), &ev);
        }
        EXPECT_TRUE(r.saw_delimiter());
        ASSERT_EQ(ev.size(), 6u) << "step " << step;
        using K = pfr::pil::BoardReader::Event;
        EXPECT_EQ(ev[0].kind, K::kConsole);
        EXPECT_EQ(ev[0].text, "pfr-fw lm3s6965 0.1.0 app");
        EXPECT_EQ(ev[1].kind, K::kFrame);
        EXPECT_EQ(ev[1].ch, HAL_CH_STATUS);
        EXPECT_EQ(ev[1].payload, (Bytes{1, 2, 3, 0, 0, 5}));
        EXPECT_EQ(ev[2].kind, K::kBad);
        EXPECT_EQ(ev[2].bad, LINK_BAD_CRC);
        EXPECT_EQ(ev[3].kind, K::kBad);
        EXPECT_EQ(ev[3].bad, LINK_BAD_COBS);
        EXPECT_EQ(ev[4].kind, K::kFrame);
        EXPECT_EQ(ev[4].payload, Bytes(300, 0x41));
        EXPECT_EQ(ev[5].kind, K::kConsole);
        EXPECT_EQ(ev[5].text, "pfr-mcu: watchdog");
        EXPECT_EQ(r.counts[LINK_FRAME], 2u);
        EXPECT_EQ(r.counts[LINK_BAD_CRC], 1u);
        EXPECT_EQ(r.counts[LINK_BAD_COBS], 1u);
        EXPECT_EQ(r.console_lines, 2u);
    }
}

// GIVEN P = 1e-3 over 10^6 bytes, THEN about 1000 bytes change (each one really changed), and
// the same seed gives the same bytes.
TEST(PilCorruptor, FlipsAboutPOfTheBytesReproducibly) {
    Bytes a(1000000, 0x55);
    Bytes b = a;
    pfr::pil::Corruptor c1(1e-3, 7);
    pfr::pil::Corruptor c2(1e-3, 7);
    const uint64_t n = c1.apply(a.data(), a.size());
    EXPECT_EQ(c2.apply(b.data(), b.size()), n);
    EXPECT_EQ(a, b);
    EXPECT_GT(n, 850u);
    EXPECT_LT(n, 1150u);
    EXPECT_EQ(static_cast<uint64_t>(
                  std::count_if(a.begin(), a.end(), [](uint8_t x) { return x != 0x55; })),
              n);
}

// ---------------------------------------------------------------------------------------------
// 4. Options.

// GIVEN bad options, THEN pfr-pil exits 2 naming the option; a missing image is a runtime
// failure (1) that names it; --help exits 0 and lists every option.
TEST(PilOptions, BadOptionsExitTwoMissingImageOne) {
    TempDir tmp;
    struct Bad {
        std::vector<std::string> args;
        int rc;
        std::string says;
    };
    const std::vector<Bad> cases = {
        {{"--corrupt", "0.9"}, 2, "--corrupt"},
        {{"--corrupt", "x"}, 2, "--corrupt"},
        {{"--serial", "/dev/null", "--baud", "12345"}, 2, "--baud"},
        {{"--baud", "115200"}, 2, "--serial"},
        {{"--serial", "/dev/null", "--image", kElf}, 2, "--image"},
        {{"--no-such-option"}, 2, "no-such-option"},
        {{"--image", tmp / "nope.elf"}, 1, "nope.elf"},
        {{"--serial", tmp / "nope-tty"}, 1, "nope-tty"},
        {{"--serial", "/dev/null"}, 1, "not a serial port"},
    };
    for (const auto &c : cases) {
        std::string all;
        for (const auto &a : c.args) {
            all += " " + a;
        }
        auto p = spawn(kPil, c.args, tmp / "err");
        EXPECT_EQ(wait_for(*p, 10.0), c.rc) << all;
        const std::string err = slurp(tmp / "err");
        EXPECT_NE(err.find(c.says), std::string::npos) << all << ": " << err;
    }
    auto h = spawn(kPil, {"--help"}, tmp / "err", tmp / "out");
    EXPECT_EQ(wait_for(*h, 10.0), 0);
    const std::string help = slurp(tmp / "out");
    for (const char *o : {"--image", "--lcm-url", "--serial", "--baud", "--exit-with-parent",
                          "--corrupt", "--seed"}) {
        EXPECT_NE(help.find(o), std::string::npos) << o;
    }
}

// `pfr run PATH --mode M` for sil, hil and pil (each in its own private network namespace,
// which pfr run makes); returns the three summaries.
std::map<std::string, nlohmann::json> run_three_modes(const TempDir &tmp, const std::string &path,
                                                      const std::vector<std::string> &opts) {
    std::map<std::string, nlohmann::json> out;
    for (const char *mode : {"sil", "hil", "pil"}) {
        std::vector<std::string> a = {"run",   path,       "--mode",      mode,
                                      "--out", tmp / mode, "--no-report", "-q"};
        a.insert(a.end(), opts.begin(), opts.end());
        Child c(kPfr, a);
        EXPECT_EQ(c.wait(), 0) << mode;
        out[mode] = read_json(tmp / (std::string(mode) + "/summary.json"));
    }
    return out;
}

// HIL and PIL gave SIL's ticks and command hash.
void expect_same_as_sil(std::map<std::string, nlohmann::json> &s) {
    for (const char *mode : {"hil", "pil"}) {
        EXPECT_EQ(s[mode].value("command_hash", std::string(mode)),
                  s["sil"].value("command_hash", std::string("sil?")))
            << mode;
        EXPECT_EQ(s[mode].value("ticks", 0ull), s["sil"].value("ticks", 1ull)) << mode;
    }
}

// What every PIL summary must say of the board over a clean line: the run completed, both
// ends' link decoders saw no bad frame and the board lost no byte, and ctl_tick was timed on
// every tick: its mean within one control tick at 50 MHz (50 us is 2500 cycles, and a Cortex-M3
// needs at least one per instruction), its max within max_bound instructions.
void expect_clean_pil_summary(const nlohmann::json &p, double max_bound) {
    EXPECT_EQ(p.value("mode", std::string()), "pil");
    EXPECT_EQ(p.value("outcome", std::string()), "done");
    EXPECT_TRUE(p.value("every_waypoint_once_in_order", false));
    ASSERT_TRUE(p.contains("mcu")) << p.dump(2);
    const auto &m = p["mcu"];
    for (const auto &[k, v] : m["link_bad_frames"].items()) {
        EXPECT_EQ(v.get<int64_t>(), 0) << "bad frames at the board: " << k;
    }
    EXPECT_EQ(m.value("link_rx_lost", -1), 0);
    EXPECT_EQ(m.value("watchdog_trips", -1), 0);
    EXPECT_EQ(m.value("ticks", 0ll), p.value("ticks", 1ll));
    ASSERT_TRUE(p.contains("bridge"));
    for (const auto &[k, v] : p["bridge"]["bad_frames_from_board"].items()) {
        EXPECT_EQ(v.get<uint64_t>(), 0u) << "bad frames from the board: " << k;
    }
    EXPECT_EQ(p["bridge"].value("icount_shift", -1), 5);
    ASSERT_TRUE(p.contains("mcu_cycles_per_tick"));
    const auto &c = p["mcu_cycles_per_tick"];
    EXPECT_EQ(m["tick_counts"].value("n", 0ll), p.value("ticks", 1ll)) << "every tick timed";
    EXPECT_EQ(m["tick_counts"].value("counter_hz", 0), 50000000);
    EXPECT_GT(c.value("mean", 0.0), 100.0); // a 3-joint tick is hundreds of instructions
    EXPECT_LE(c.value("mean", 0.0), c.value("max", 0.0));
    EXPECT_LT(c.value("mean", 1e9), 2500.0);
    EXPECT_LT(c.value("max", 1e9), max_bound);
    std::printf(
        "%s PIL: %lld ticks, wall %.2f s (%.0f ticks/s), instructions per tick mean %.1f "
        "max %.1f (%.0f%% of a 50 us tick at 50 MHz)\n",
        p.value("path", std::string()).c_str(), p.value("ticks", 0ll), p.value("wall_time_s", 0.0),
        p.value("ticks", 0.0) / std::max(p.value("wall_time_s", 1.0), 1e-9), c.value("mean", 0.0),
        c.value("max", 0.0), 100.0 * c.value("fraction_of_tick_at_50mhz_max", 0.0));
}

// GIVEN the circle (velocity method, 503 points) WHEN `pfr run circle` in sil, hil and pil
// THEN all three complete with the same ticks and command hash, and the PIL summary carries the
// board's clean link counters and its measured tick cost.
TEST(PilRun, CircleSilHilPilSameHash) {
    ASSERT_TRUE(have_board());
    TempDir tmp;
    auto s = run_three_modes(tmp, "circle", {});
    if (HasFailure()) {
        return;
    }
    expect_same_as_sil(s);
    // The cartesian circle's costliest tick fits in one 50 us tick at 50 MHz (measured 1493).
    expect_clean_pil_summary(s["pil"], 2500.0);
}

// GIVEN a short articulated move (15 joint waypoints, velocity method, 0.3 s interval, the
// listing's dynamics) WHEN run in sil, hil and pil THEN the same ticks and command hash: the
// scheduled KM chunks and the resync of Ch. VII go through the board as through pfr-mcu.
TEST(PilRun, ArticulatedSilHilPilSameHash) {
    ASSERT_TRUE(have_board());
    TempDir tmp;
    const std::string path = tmp / "short.toml";
    std::ofstream(path) << "max_step = 0.02\n[spherical]\nlimit = true\n[[segment]]\n"
                           "kind = \"line\"\nto = [0.3, 0.3, 0.3]\n";
    auto s = run_three_modes(tmp, path, {"--robot", "articulated"});
    if (HasFailure()) {
        return;
    }
    EXPECT_EQ(s["sil"].value("robot", std::string()), "articulated");
    EXPECT_EQ(s["sil"].value("points", 0), 15);
    expect_same_as_sil(s);
    // Over budget, measured 2926: at a waypoint switch the pose-scheduled KM of each joint is
    // converted in the tick (servo_set_km); a regression bound until issue 15 cuts it.
    expect_clean_pil_summary(s["pil"], 3200.0);
}

// GIVEN a right-angle corner (0.2 in along x, then along y; velocity method, RAMP over the
// interval, PTOS) slowed down with --max-dv 0.2: every waypoint carries its own time in ticks
// WHEN run in sil, hil and pil THEN the same ticks and command hash: the board's sequencer takes
// each waypoint's time (and its scaled RAMP) as the SIL firmware does, and the run is longer than
// the fixed interval's (so the times were used).
TEST(PilRun, CornerSlowDownSilHilPilSameHash) {
    ASSERT_TRUE(have_board());
    TempDir tmp;
    const std::string path = tmp / "corner.toml";
    std::ofstream(path) << "max_step = 0.01\n[[segment]]\nkind = \"line\"\nto = [0.2, 0, 0]\n"
                           "[[segment]]\nkind = \"line\"\nto = [0.2, 0.2, 0]\n";
    const std::vector<std::string> opts = {"--method",  "velocity", "--excitation", "ramp",
                                           "--tv-frac", "1",        "--servo",      "ptos"};
    std::vector<std::string> slow = opts;
    slow.insert(slow.end(), {"--max-dv", "0.2"});
    auto s = run_three_modes(tmp, path, slow);
    if (HasFailure()) {
        return;
    }
    expect_same_as_sil(s);
    Child fixed(kPfr, [&] {
        std::vector<std::string> a = {"run", path, "--out", tmp / "fixed", "--no-report", "-q"};
        a.insert(a.end(), opts.begin(), opts.end());
        return a;
    }());
    ASSERT_EQ(fixed.wait(), 0);
    const auto f = read_json(tmp / "fixed/summary.json");
    EXPECT_EQ(f.value("points", 0), s["sil"].value("points", 1));
    EXPECT_GT(s["sil"].value("completion_time_s", 0.0), f.value("completion_time_s", 1e9));
    expect_clean_pil_summary(s["pil"], 2500.0);
}

} // namespace
