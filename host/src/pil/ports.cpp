// The board's byte stream: QEMU's UART0 on pipes, or a serial device in raw mode.
// SPDX-License-Identifier: MIT
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "pil.hpp"

namespace pfr::pil {

namespace {

std::string errstr(int e) {
    return std::strerror(e);
}

int exit_status(int st) {
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

void close_fd(int *fd) {
    if (*fd >= 0) {
        close(*fd);
        *fd = -1;
    }
}

} // namespace

// -------------------------------------------------------------------------------------------

QemuPort::QemuPort(const std::string &qemu, const std::string &image, int icount_shift,
                   const std::vector<std::string> &extra_args)
    : image_(image), icount_shift_(icount_shift) {
    struct stat sb {};
    if (stat(image.c_str(), &sb) != 0 || !S_ISREG(sb.st_mode)) {
        throw std::runtime_error("no board image at " + image +
                                 " (the Cortex-M3 build makes pfr-fw-app.elf: `make firmware`)");
    }
    int in[2];  // us -> QEMU's stdin (UART0 RX)
    int out[2]; // QEMU's stdout (UART0 TX) -> us
    int err[2]; // exec failure report: closed by a successful exec (O_CLOEXEC)
    if (pipe2(in, O_CLOEXEC) != 0 || pipe2(out, O_CLOEXEC) != 0 || pipe2(err, O_CLOEXEC) != 0) {
        throw std::runtime_error("pipe: " + errstr(errno));
    }
    // Everything the child needs, built before fork (it may only make async-signal-safe calls).
    std::vector<std::string> args = {
        qemu,    "-M",       "lm3s6965evb", "-nodefaults",  "-display", "none", "-serial",
        "stdio", "-monitor", "none",        "-semihosting", "-kernel",  image};
    if (icount_shift >= 0) {
        args.insert(args.end(),
                    {"-icount", "shift=" + std::to_string(icount_shift) + ",align=off,sleep=on"});
    }
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    std::vector<char *> argv;
    for (auto &a : args) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ < 0) {
        throw std::runtime_error("fork: " + errstr(errno));
    }
    if (pid_ == 0) {
        // No orphan QEMU: it dies with the bridge, however the bridge ends.
        if (prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || getppid() != parent) {
            _exit(127);
        }
        dup2(in[0], 0);
        dup2(out[1], 1);
        execvp(argv[0], argv.data());
        const int e = errno;
        (void)!write(err[1], &e, sizeof(e));
        _exit(127);
    }
    close(in[0]);
    close(out[1]);
    close(err[1]);
    to_ = in[1];
    from_ = out[0];
    int e = 0;
    ssize_t r;
    while ((r = read(err[0], &e, sizeof(e))) < 0 && errno == EINTR) {
    }
    close(err[0]);
    if (r == static_cast<ssize_t>(sizeof(e))) {
        waitpid(pid_, nullptr, 0);
        reaped_ = true;
        close_fd(&to_);
        close_fd(&from_);
        throw std::runtime_error("cannot start " + qemu + ": " + errstr(e) +
                                 " (Debian: apt-get install qemu-system-arm)");
    }
    fcntl(to_, F_SETFL, fcntl(to_, F_GETFL) | O_NONBLOCK);
    fcntl(from_, F_SETFL, fcntl(from_, F_GETFL) | O_NONBLOCK);
}

QemuPort::~QemuPort() {
    stop();
    close_fd(&to_);
    close_fd(&from_);
}

bool QemuPort::alive(std::string *why) {
    if (reaped_) {
        if (why != nullptr) {
            *why = describe() + " is not running";
        }
        return false;
    }
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) == pid_) {
        reaped_ = true;
        if (why != nullptr) {
            *why = describe() + " exited with status " + std::to_string(exit_status(st)) +
                   (WIFSIGNALED(st) ? " (killed by signal " + std::to_string(WTERMSIG(st)) + ")"
                                    : std::string());
        }
        return false;
    }
    return true;
}

void QemuPort::stop() {
    if (pid_ <= 0 || reaped_) {
        return;
    }
    kill(pid_, SIGTERM);
    for (int i = 0; i < 100; i++) {
        if (waitpid(pid_, nullptr, WNOHANG) == pid_) {
            reaped_ = true;
            return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    kill(pid_, SIGKILL);
    while (waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
    }
    reaped_ = true;
}

std::string QemuPort::describe() const {
    return "qemu-system-arm (pid " + std::to_string(pid_) + ", " + image_ + ")";
}

// -------------------------------------------------------------------------------------------

namespace {

struct BaudRate {
    unsigned baud;
    speed_t speed;
};

constexpr BaudRate kBauds[] = {
    {1200, B1200},       {2400, B2400},       {4800, B4800},       {9600, B9600},
    {19200, B19200},     {38400, B38400},     {57600, B57600},     {115200, B115200},
    {230400, B230400},   {460800, B460800},   {500000, B500000},   {576000, B576000},
    {921600, B921600},   {1000000, B1000000}, {1152000, B1152000}, {1500000, B1500000},
    {2000000, B2000000}, {3000000, B3000000}, {4000000, B4000000},
};

} // namespace

bool SerialPort::baud_supported(unsigned baud) {
    for (const auto &b : kBauds) {
        if (b.baud == baud) {
            return true;
        }
    }
    return false;
}

SerialPort::SerialPort(const std::string &dev, unsigned baud) : baud_(baud), dev_(dev) {
    speed_t speed = B0;
    for (const auto &b : kBauds) {
        if (b.baud == baud) {
            speed = b.speed;
        }
    }
    if (speed == B0) {
        throw std::invalid_argument("--baud " + std::to_string(baud) +
                                    ": not a termios rate (e.g. 115200, 921600)");
    }
    fd_ = open(dev.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
        throw std::runtime_error("cannot open " + dev + ": " + errstr(errno));
    }
    termios t{};
    if (!isatty(fd_) || tcgetattr(fd_, &t) != 0) {
        const int e = errno;
        close_fd(&fd_);
        throw std::runtime_error(dev + " is not a serial port (tcgetattr: " + errstr(e) + ")");
    }
    // Raw bytes, 8N1, no flow control, the receiver on, modem lines ignored; read() returns
    // what is there (the fd is non-blocking and poll()ed).
    cfmakeraw(&t);
    t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
    t.c_cflag |= CS8 | CLOCAL | CREAD;
    t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    if (cfsetispeed(&t, speed) != 0 || cfsetospeed(&t, speed) != 0 ||
        tcsetattr(fd_, TCSANOW, &t) != 0) {
        const int e = errno;
        close_fd(&fd_);
        throw std::runtime_error("cannot set " + dev + " to raw " + std::to_string(baud) +
                                 " 8N1: " + errstr(e));
    }
    tcflush(fd_, TCIOFLUSH); // whatever the line held before is not ours
}

SerialPort::~SerialPort() {
    close_fd(&fd_);
}

std::string SerialPort::describe() const {
    return dev_ + " at " + std::to_string(static_cast<unsigned>(baud_)) + " baud";
}

} // namespace pfr::pil
