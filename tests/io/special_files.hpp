// Test helpers for outputs that are not regular files: a private device node, a FIFO read while
// something writes it.
// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <cerrno>
#include <chrono>
#include <fcntl.h>
#include <filesystem>
#include <functional>
#include <poll.h>
#include <string>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/types.h>
#include <thread>
#include <unistd.h>

namespace pfr_test {

// A character device with the numbers of /dev/full (1, 7) or /dev/null (1, 3): a node of our own
// in `dir` when we may make one (root), so a regression that replaces its target cannot replace
// the system's node; otherwise the system's, which a non-root process cannot replace. Empty if
// neither can be written.
inline std::filesystem::path char_device(const std::filesystem::path &dir, unsigned minor_no) {
    const std::filesystem::path own = dir / (minor_no == 7 ? "full" : "null");
    if (::mknod(own.c_str(), S_IFCHR | 0600, makedev(1, minor_no)) == 0) {
        const int fd = ::open(own.c_str(), O_WRONLY | O_CLOEXEC);
        if (fd >= 0) {
            ::close(fd);
            return own;
        }
        ::unlink(own.c_str());
    }
    const std::filesystem::path sys = minor_no == 7 ? "/dev/full" : "/dev/null";
    struct stat st {};
    if (::getuid() != 0 && ::stat(sys.c_str(), &st) == 0 && S_ISCHR(st.st_mode)) {
        return sys;
    }
    return {};
}

inline bool is_char_device(const std::filesystem::path &p) {
    struct stat st {};
    return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

inline bool is_fifo(const std::filesystem::path &p) {
    struct stat st {};
    return ::lstat(p.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}

// Makes the FIFO `fifo`, runs `writer` on a thread while reading the FIFO, and returns what was
// read. The FIFO is opened for reading first (non-blocking), so the writer's open does not wait
// and a writer that replaces the FIFO instead of writing it cannot hang the test: it is then
// read as empty. The 60 s bound is only a guard against a writer that never returns.
inline std::string read_fifo_while(const std::filesystem::path &fifo,
                                   const std::function<void()> &writer) {
    if (::mkfifo(fifo.c_str(), 0600) != 0) {
        return "mkfifo failed";
    }
    const int fd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        return "open failed";
    }
    std::atomic<bool> done{false};
    std::thread t([&] {
        writer();
        done = true;
    });
    std::string got;
    char buf[4096];
    const auto guard = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    for (;;) {
        const bool finished = done; // read before draining: all the writer wrote is in the pipe
        pollfd p{fd, POLLIN, 0};
        (void)::poll(&p, 1, 20);
        ssize_t n;
        while ((n = ::read(fd, buf, sizeof buf)) > 0) {
            got.append(buf, static_cast<std::size_t>(n));
        }
        if (finished || std::chrono::steady_clock::now() > guard) {
            break;
        }
        if (n == 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(2)); // no writer yet, or gone
        }
    }
    t.join();
    ::close(fd);
    return got;
}

} // namespace pfr_test
