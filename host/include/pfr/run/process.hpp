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
