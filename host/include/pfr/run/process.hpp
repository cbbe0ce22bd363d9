// Process plumbing for HIL runs: a private network namespace for LCM, child processes.
// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <sys/types.h>
#include <vector>

namespace pfr::run {

// Moves this process into a new network namespace whose only interface is `lo`, up, with
// multicast on and a 224.0.0.0/4 route, so LCM's default multicast stays inside it (and runs in
// parallel never see each other). As root it uses CLONE_NEWNET; otherwise a user namespace too.
// Always a fresh one, also inside another (tools/netns-run, a test's): two runs started in one
// namespace must not see each other either. Throws std::runtime_error saying what failed.
void enter_private_netns();

// Ctrl-C and kill: SIGINT / SIGTERM set a flag the run loops (SIL, the plant node) poll between
// ticks, so a run stops cleanly (log closed, summary written, outcome "interrupted"); a second
// signal ends the process at once (the default action) unless `second_ends` is false (the plant
// node: a signal to the whole process group reaches it twice, directly and forwarded by pfr run).
// forward_stop_to(pid > 0): the handler also sends a signal sent to this process alone (kill, not
// Ctrl-C, which reaches the whole group) to that process (pfr run: its plant node, which writes
// the log); 0: none.
void install_stop_handlers(bool second_ends = true);
void forward_stop_to(pid_t pid);
bool stop_requested();
// The signal that asked (SIGINT or SIGTERM), 0 if none.
int stop_signal();
// "interrupted by SIGINT" (or SIGTERM).
std::string stop_message();

// The directory of the running executable (for finding pfr-mcu and pfr-plant beside pfr).
std::string self_dir();

// A started child process; the destructor kills (SIGTERM, then SIGKILL) and reaps it.
class Child {
  public:
    Child(const std::string &exe, const std::vector<std::string> &args);
    ~Child();
    Child(const Child &) = delete;
    Child &operator=(const Child &) = delete;

    pid_t pid() const { return pid_; }
    // Waits for exit; returns the exit status (128 + signal when killed).
    int wait();
    // Non-blocking: true (and *status set) if it has exited.
    bool poll(int *status);
    void terminate();

  private:
    pid_t pid_ = -1;
    bool reaped_ = false;
    int status_ = 0;
};

} // namespace pfr::run
