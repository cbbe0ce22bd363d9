// pfr-pil: the Cortex-M3 MCU app under QEMU (or on a real board's serial port), bridged to the
// LCM channels of pfr-mcu, so pfr-plant runs processor-in-the-loop unchanged.
// SPDX-License-Identifier: MIT
#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "pfr/common/atomic_write.hpp"
#include "pfr/common/text.hpp"
#include "pil.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;

void on_signal(int) {
    g_stop = 1;
}

// <dir of this executable>/../arm/pfr-fw-app.elf: build/bin/pfr-pil -> build/arm (make firmware).
std::string default_image() {
    char buf[4096];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
    std::string dir = ".";
    if (n > 0) {
        const std::string p(buf, static_cast<std::size_t>(n));
        const auto slash = p.rfind('/');
        if (slash != std::string::npos) {
            dir = p.substr(0, slash);
        }
    }
    return dir + "/../arm/pfr-fw-app.elf";
}

nlohmann::json stats_json(const pfr::pil::Bridge &b, const std::string &port, long qemu_pid,
                          int icount_shift) {
    const auto &s = b.stats();
    const auto &c = b.reader().counts;
    return {{"port", port},
            {"qemu_pid", qemu_pid},
            {"icount_shift", icount_shift},
            {"board_up_s", s.board_up_s},
            {"lcm_in", s.lcm_in},
            {"deduplicated", s.deduplicated},
            {"oversize", s.oversize},
            {"queue_full", s.queue_full},
            {"frames_to_board", s.frames_to_board},
            {"bytes_to_board", s.bytes_to_board},
            {"frames_from_board", s.frames_from_board},
            {"bytes_from_board", s.bytes_from_board},
            {"published", s.published},
            {"unexpected_channel", s.unexpected_channel},
            {"reply_timeouts", s.reply_timeouts},
            {"corrupted_to_board", s.corrupted_to_board},
            {"corrupted_from_board", s.corrupted_from_board},
            {"console_lines", b.reader().console_lines},
            {"bad_frames_from_board",
             {{"crc", c[LINK_BAD_CRC]},
              {"cobs", c[LINK_BAD_COBS]},
              {"too_long", c[LINK_BAD_TOO_LONG]},
              {"too_short", c[LINK_BAD_TOO_SHORT]},
              {"channel", c[LINK_BAD_CHANNEL]}}}};
}

} // namespace

int main(int argc, char **argv) {
    std::string image = default_image();
    std::string qemu = "qemu-system-arm";
    std::string lcm_url;
    std::string serial;
    unsigned baud = 115200;
    bool exit_with_parent = false;
    double corrupt = 0.0;
    uint64_t seed = 1;
    double boot_timeout_s = 20.0;
    std::string stats_file;
    int icount_shift = pfr::pil::kDefaultIcountShift;
    std::vector<std::string> qemu_args;
    bool verbose = false;

    CLI::App app{
        "pfr-pil: processor-in-the-loop. Boots the Cortex-M3 MCU app (pfr-fw-app.elf) under "
        "qemu-system-arm -M lm3s6965evb, or talks to a real board on a serial port, and bridges "
        "its UART0 frames (COBS + CRC-32C around the lcm-gen encodings) to the LCM channels "
        "pfr-mcu uses: PFR_STATE, PFR_CONFIG, PFR_WAYPOINTS, PFR_CONTROL to the board, "
        "PFR_COMMAND and PFR_STATUS from it. pfr-plant cannot tell it from pfr-mcu. Console "
        "lines of the board go to stderr. Serves run after run until SIGINT/SIGTERM (exit 0); "
        "exit 1 when the board fails (QEMU exits, the port closes, no link within the boot "
        "timeout), 2 for bad options."};
    auto *img =
        app.add_option("--image", image, "board image to boot under QEMU")->capture_default_str();
    app.add_option("--qemu", qemu, "the QEMU executable")->capture_default_str();
    auto *icount =
        app.add_option("--icount", icount_shift,
                       "QEMU -icount shift: virtual time 2^N ns per instruction, so the board's "
                       "cycle counts measure instructions; -1: no -icount (virtual time follows "
                       "the host)")
            ->capture_default_str()
            ->check(CLI::Range(-1, 10));
    auto *qarg = app.add_option("--qemu-arg", qemu_args,
                                "one more QEMU argument, repeatable, e.g. --qemu-arg=-d "
                                "--qemu-arg=exec,nochain (tools/pil-profile)")
                     ->allow_extra_args(false);
    app.add_option("--lcm-url", lcm_url, "LCM provider URL (default: LCM's default udpm)");
    auto *ser = app.add_option("--serial", serial,
                               "a real board on this serial device instead of QEMU (termios raw "
                               "8N1, no flow control), e.g. /dev/ttyACM0");
    app.add_option("--baud", baud, "line rate of --serial")
        ->capture_default_str()
        ->needs(ser)
        ->check([](const std::string &s) {
            try {
                return pfr::pil::SerialPort::baud_supported(static_cast<unsigned>(std::stoul(s)))
                           ? std::string()
                           : "not a termios rate (e.g. 115200, 921600)";
            } catch (const std::exception &) {
                return std::string("not a whole number");
            }
        });
    app.add_flag("--exit-with-parent", exit_with_parent,
                 "end when the process that started this one ends (as pfr-mcu's)");
    app.add_option("--corrupt", corrupt,
                   "test only: flip each byte, both ways, with this probability")
        ->check(CLI::Range(0.0, 0.5));
    app.add_option("--seed", seed, "seed of the --corrupt sequence")->capture_default_str();
    app.add_option("--boot-timeout", boot_timeout_s,
                   "seconds to wait for the board's first 0x00 (its link up)")
        ->capture_default_str()
        ->check(CLI::Range(0.1, 600.0));
    app.add_option("--stats", stats_file, "write the bridge's counters as JSON to FILE at exit");
    app.add_flag("-v,--verbose", verbose, "a line on stderr per frame");
    app.set_version_flag("--version", "pfr-pil " PFR_VERSION_STRING);
    app.footer("Exit status: 0 stopped by a signal (pfr run sends SIGTERM) with its --stats "
               "written; 1 an error (QEMU or the serial port cannot be opened, the board's line "
               "failed, the stats cannot be written); 2 bad options.");
    img->excludes(ser);
    icount->excludes(ser);
    qarg->excludes(ser);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError &e) {
        return app.exit(e) == 0 ? 0 : 2;
    }
    if (exit_with_parent) {
        if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || getppid() == 1) {
            std::cerr << "pfr-pil: --exit-with-parent: the parent is gone\n";
            return 1;
        }
    }
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGHUP, &sa, nullptr);
    signal(SIGPIPE, SIG_IGN);

    std::unique_ptr<pfr::pil::Port> port;
    long qemu_pid = -1;
    try {
        if (!serial.empty()) {
            port = std::make_unique<pfr::pil::SerialPort>(serial, baud);
        } else {
            auto q = std::make_unique<pfr::pil::QemuPort>(qemu, image, icount_shift, qemu_args);
            qemu_pid = q->pid();
            port = std::move(q);
        }
    } catch (const std::invalid_argument &e) {
        std::cerr << "pfr-pil: " << pfr::printable(e.what()) << "\n";
        return 2;
    } catch (const std::exception &e) {
        std::cerr << "pfr-pil: " << pfr::printable(e.what()) << "\n";
        return 1;
    }
    pfr::pil::BridgeOptions opt;
    opt.lcm_url = lcm_url;
    opt.corrupt = corrupt;
    opt.seed = seed;
    opt.boot_timeout_s = boot_timeout_s;
    opt.verbose = verbose;
    int rc = 0;
    std::string why;
    std::unique_ptr<pfr::pil::Bridge> bridge;
    try {
        bridge = std::make_unique<pfr::pil::Bridge>(*port, opt);
        std::cerr << "pfr-pil: bridging " << port->describe() << " <-> LCM"
                  << (lcm_url.empty() ? std::string() : " " + lcm_url) << "\n";
        if (!bridge->run(&g_stop, &why)) {
            std::cerr << "pfr-pil: " << why << "\n";
            rc = 1;
        }
    } catch (const std::exception &e) {
        std::cerr << "pfr-pil: " << pfr::printable(e.what()) << "\n";
        rc = 1;
    }
    port.reset(); // QEMU stopped and reaped before we say we are done
    if (bridge) {
        const auto j = stats_json(*bridge, serial.empty() ? "qemu" : serial, qemu_pid,
                                  serial.empty() ? icount_shift : -1);
        if (!stats_file.empty()) {
            try {
                pfr::io::write_file_atomic(stats_file, j.dump(2) + "\n", ".part");
            } catch (const pfr::io::WriteError &e) {
                std::cerr << "pfr-pil: " << pfr::printable(e.what()) << "\n";
                rc = 1;
            }
        }
        const auto &s = bridge->stats();
        const auto &c = bridge->reader().counts;
        uint64_t bad = 0;
        for (int k = LINK_BAD_CRC; k < LINK_STATUS_COUNT; k++) {
            bad += c[static_cast<std::size_t>(k)];
        }
        std::fprintf(stderr,
                     "pfr-pil: %llu frames to the board, %llu from it, %llu bad from it, %llu "
                     "unanswered\n",
                     static_cast<unsigned long long>(s.frames_to_board),
                     static_cast<unsigned long long>(s.frames_from_board),
                     static_cast<unsigned long long>(bad),
                     static_cast<unsigned long long>(s.reply_timeouts));
    }
    return rc;
}
