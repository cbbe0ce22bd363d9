// PIL bridge: the board's framed UART (QEMU's or a real serial port) <-> the LCM channels of a
// pfr run, so pfr-plant talks to the Cortex-M3 image exactly as to pfr-mcu.
// SPDX-License-Identifier: MIT
#pragma once

#include <sys/types.h>

#include <array>
#include <chrono>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "link.h"

namespace pfr::pil {

using Bytes = std::vector<uint8_t>;
using Clock = std::chrono::steady_clock;

// The byte stream to and from a board: two file descriptors (the same one for a serial port),
// both non-blocking.
class Port {
  public:
    virtual ~Port() = default;
    virtual int read_fd() const = 0;
    virtual int write_fd() const = 0;
    // False, with *why, once the board is gone (QEMU exited). Reaps a dead child.
    virtual bool alive(std::string *why) = 0;
    // Seconds a byte takes on the line (0: no line rate, as under QEMU).
    virtual double byte_time_s() const = 0;
    virtual std::string describe() const = 0;
};

// QEMU's -icount shift pfr-pil uses by default: virtual time advances 2^5 = 32 ns per guest
// instruction, so the board's 50 MHz SysTick counts 1.6 per instruction (counts * 20 / 32 =
// instructions), a resolution of under one instruction, and virtual time never depends on how
// fast the host runs the guest (it would without -icount).
constexpr int kDefaultIcountShift = 5;

// qemu-system-arm -M lm3s6965evb on an image, UART0 on pipes to this process. The child gets
// SIGKILL when this process dies (PR_SET_PDEATHSIG); the destructor kills and reaps it.
class QemuPort : public Port {
  public:
    // icount_shift >= 0: -icount shift=N,align=off,sleep=on (virtual time from the instruction
    // count; an idle, sleeping guest follows host time); < 0: no -icount. Throws
    // std::runtime_error when the image is missing or QEMU cannot be started.
    QemuPort(const std::string &qemu, const std::string &image,
             int icount_shift = kDefaultIcountShift,
             const std::vector<std::string> &extra_args = {});
    ~QemuPort() override;
    QemuPort(const QemuPort &) = delete;
    QemuPort &operator=(const QemuPort &) = delete;
    int read_fd() const override { return from_; }
    int write_fd() const override { return to_; }
    bool alive(std::string *why) override;
    double byte_time_s() const override { return 0.0; }
    std::string describe() const override;
    pid_t pid() const { return pid_; }
    int icount_shift() const { return icount_shift_; }
    // SIGTERM, then SIGKILL after 1 s; reaps. Idempotent.
    void stop();

  private:
    pid_t pid_ = -1;
    bool reaped_ = false;
    int to_ = -1;
    int from_ = -1;
    std::string image_;
    int icount_shift_;
};

// A serial device (a board's UART through a USB adapter, or a pseudo-terminal) in raw mode,
// 8N1, no flow control, at baud.
class SerialPort : public Port {
  public:
    // Throws std::runtime_error if dev cannot be opened or set up; std::invalid_argument for a
    // baud rate termios does not have.
    SerialPort(const std::string &dev, unsigned baud);
    ~SerialPort() override;
    SerialPort(const SerialPort &) = delete;
    SerialPort &operator=(const SerialPort &) = delete;
    int read_fd() const override { return fd_; }
    int write_fd() const override { return fd_; }
    bool alive(std::string *) override { return true; }
    double byte_time_s() const override { return 10.0 / baud_; }
    std::string describe() const override;
    // True when termios knows this rate.
    static bool baud_supported(unsigned baud);

  private:
    int fd_ = -1;
    double baud_ = 115200.0;
    std::string dev_;
};

// Test-only fault injection: each byte flipped (XOR with 1..255) with probability p.
class Corruptor {
  public:
    Corruptor(double p, uint64_t seed);
    // Returns how many bytes of b[0..n) it changed.
    uint64_t apply(uint8_t *b, std::size_t n);

  private:
    double uniform();
    double p_;
    uint64_t s_;
};

// Splits the board's bytes at 0x00 into frames (firmware/link decoder), console text (a segment
// of printable ASCII ending in LF: hal_console's lines) and bad frames (counted per reason).
class BoardReader {
  public:
    struct Event {
        enum Kind { kFrame, kConsole, kBad } kind;
        uint8_t ch = 0;
        Bytes payload;          // kFrame
        std::string text;       // kConsole: the line without CR LF
        link_status_t bad = {}; // kBad: why
    };
    void feed(const uint8_t *p, std::size_t n, std::vector<Event> *out);
    // End of stream: text left without its 0x00 (e.g. a fault message before QEMU exits).
    void finish(std::vector<Event> *out);
    // A 0x00 has come: the board's link is up and it takes bytes.
    bool saw_delimiter() const { return delimiters_ > 0; }
    std::array<uint64_t, LINK_STATUS_COUNT> counts{}; // per link_status_t (LINK_NONE unused)
    uint64_t console_lines = 0;

  private:
    void segment(std::vector<Event> *out);
    Bytes seg_;
    bool seg_overflow_ = false;
    uint64_t delimiters_ = 0;
    link_decoder_t dec_{};
};

struct BridgeOptions {
    std::string lcm_url;  // empty: LCM's default
    double corrupt = 0.0; // test only: per-byte flip probability, both ways
    uint64_t seed = 1;    // of the corruption sequence
    // Bytes in flight to the board at most: its RX ring is 512 (the UART's 16-byte FIFO is
    // slack on top), so a waypoint chunk (424) and a state (59) fit together.
    std::size_t window = 500;
    double boot_timeout_s = 20.0; // for the board's first 0x00
    double reply_timeout_s = 0.1; // a frame unanswered this long (plus its line time) is let go
    bool verbose = false;         // a line per frame on stderr
};

struct BridgeStats {
    uint64_t lcm_in = 0;       // LCM messages taken for the board
    uint64_t deduplicated = 0; // identical to one still waiting: not queued twice
    uint64_t oversize = 0;     // longer than LINK_MAX_PAYLOAD: dropped
    uint64_t queue_full = 0;   // the queue to the board was full: dropped
    uint64_t frames_to_board = 0, bytes_to_board = 0;
    uint64_t frames_from_board = 0, bytes_from_board = 0;
    uint64_t published = 0;          // board frames published on LCM
    uint64_t unexpected_channel = 0; // board frames on a channel the MCU never sends
    uint64_t reply_timeouts = 0;     // frames let go without a reply
    uint64_t corrupted_to_board = 0, corrupted_from_board = 0;
    double board_up_s = -1.0; // seconds from start to the board's first 0x00
};

// The bridge loop. Inputs of the MCU (PFR_STATE, PFR_CONFIG, PFR_WAYPOINTS, PFR_CONTROL) are
// framed to the board in arrival order; its frames on PFR_COMMAND / PFR_STATUS are published.
// Flow control: nothing goes before the board's first 0x00, and at most `window` bytes are in
// flight, each frame until its reply (a state's command, the others' status; the board answers
// in order, so a reply also settles everything sent before) or its reply timeout.
class Bridge {
  public:
    // Throws std::runtime_error if LCM cannot be opened.
    Bridge(Port &port, const BridgeOptions &opt);
    ~Bridge();
    Bridge(const Bridge &) = delete;
    Bridge &operator=(const Bridge &) = delete;
    // Runs until *stop becomes non-zero (returns true) or the board fails (returns false, with
    // *why: QEMU exited, the port closed, no 0x00 within the boot timeout).
    bool run(const volatile std::sig_atomic_t *stop, std::string *why);
    const BridgeStats &stats() const { return st_; }
    const BoardReader &reader() const { return rx_; }

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    Port &port_;
    BridgeOptions opt_;
    BridgeStats st_;
    BoardReader rx_;
};

// The LCM channel name of a HAL channel (pfr_channels.h), as firmware/port/host uses it.
const char *lcm_channel(uint8_t hal_ch);

} // namespace pfr::pil
