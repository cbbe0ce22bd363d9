// Private network namespaces and child processes for HIL runs.
// SPDX-License-Identifier: MIT
#include "pfr/run/process.hpp"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sched.h>
#include <spawn.h>
#include <stdexcept>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char **environ;

namespace pfr::run {

namespace {
std::atomic<int> g_stop_signal{0};
std::atomic<pid_t> g_forward_pid{0};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<pid_t>::is_always_lock_free,
              "the handler must only touch lock-free atomics");

extern "C" void on_stop_signal(int sig, siginfo_t *info, void * /*context*/) {
    g_stop_signal.store(sig, std::memory_order_relaxed);
    // Ctrl-C reaches the whole foreground process group (si_code SI_KERNEL), the child included:
    // forward only a signal sent to this process alone (kill, SI_USER), or the child would get
    // two and take the second's default action.
    const pid_t child = g_forward_pid.load(std::memory_order_relaxed);
    if (child > 0 && info != nullptr && info->si_code == SI_USER) {
        kill(child, sig); // async-signal-safe
    }
}
} // namespace

void install_stop_handlers(bool second_ends) {
    struct sigaction sa {};
    sa.sa_sigaction = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    // The second signal takes the default action (ends the process at once).
    sa.sa_flags = SA_SIGINFO | SA_RESTART | (second_ends ? SA_RESETHAND : 0);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

void forward_stop_to(pid_t pid) {
    g_forward_pid.store(pid, std::memory_order_relaxed);
}

bool stop_requested() {
    return g_stop_signal.load(std::memory_order_relaxed) != 0;
}

int stop_signal() {
    return g_stop_signal.load(std::memory_order_relaxed);
}

std::string stop_message() {
    const int sig = stop_signal();
    return std::string("interrupted by ") +
           (sig == SIGINT ? "SIGINT" : (sig == SIGTERM ? "SIGTERM" : "a signal"));
}

namespace {
int run_quiet(const std::vector<std::string> &argv) {
    std::vector<char *> av;
    for (const auto &s : argv) {
        av.push_back(const_cast<char *>(s.c_str()));
    }
    av.push_back(nullptr);
    pid_t pid;
    if (posix_spawnp(&pid, av[0], nullptr, nullptr, av.data(), environ) != 0) {
        return -1;
    }
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

void write_file(const std::string &path, const std::string &text) {
    std::ofstream f(path);
    f << text;
    if (!f) {
        throw std::runtime_error("cannot write " + path);
    }
}
} // namespace

void enter_private_netns() {
    if (unshare(CLONE_NEWNET) != 0) {
        const int e1 = errno;
        const uid_t uid = getuid();
        const gid_t gid = getgid();
        if (unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) {
            const int e2 = errno;
            throw std::runtime_error(
                std::string("cannot create a private network namespace: unshare(CLONE_NEWNET): ") +
                std::strerror(e1) + "; with a user namespace: " + std::strerror(e2));
        }
        write_file("/proc/self/setgroups", "deny");
        write_file("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1");
        write_file("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1");
    }
    const std::vector<std::vector<std::string>> steps = {
        {"ip", "link", "set", "lo", "up"},
        {"ip", "link", "set", "lo", "multicast", "on"},
        {"ip", "route", "add", "224.0.0.0/4", "dev", "lo"}};
    for (const auto &s : steps) {
        if (run_quiet(s) != 0) {
            std::string cmd;
            for (const auto &w : s) {
                cmd += (cmd.empty() ? "" : " ") + w;
            }
            throw std::runtime_error("network namespace set-up failed: `" + cmd + "`");
        }
    }
}

std::string self_dir() {
    char buf[4096];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
    if (n <= 0) {
        return ".";
    }
    std::string p(buf, static_cast<size_t>(n));
    const auto slash = p.rfind('/');
    return slash == std::string::npos ? "." : p.substr(0, slash);
}

Child::Child(const std::string &exe, const std::vector<std::string> &args) {
    std::vector<std::string> all{exe};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char *> av;
    for (auto &s : all) {
        av.push_back(const_cast<char *>(s.c_str()));
    }
    av.push_back(nullptr);
    const int rc = posix_spawn(&pid_, exe.c_str(), nullptr, nullptr, av.data(), environ);
    if (rc != 0) {
        pid_ = -1;
        throw std::runtime_error("cannot start " + exe + ": " + std::strerror(rc));
    }
}

Child::~Child() {
    terminate();
}

bool Child::poll(int *status) {
    if (reaped_) {
        *status = status_;
        return true;
    }
    int st = 0;
    const pid_t r = waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
        reaped_ = true;
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        *status = status_;
        return true;
    }
    return false;
}

int Child::wait() {
    if (!reaped_ && pid_ > 0) {
        int st = 0;
        while (waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
        }
        reaped_ = true;
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    }
    return status_;
}

void Child::terminate() {
    if (pid_ <= 0 || reaped_) {
        return;
    }
    kill(pid_, SIGTERM);
    int st;
    for (int i = 0; i < 100; i++) { // up to 1 s, then force
        if (poll(&st)) {
            return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    kill(pid_, SIGKILL);
    wait();
}

} // namespace pfr::run
