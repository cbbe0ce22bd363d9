// SIL: the firmware app linked into this process, behind the in-process mailbox HAL, driven by a
// Session exactly as the plant node drives it over LCM (same messages, same bytes, same order).
// SPDX-License-Identifier: MIT
#pragma once

#include "pfr/run/session.hpp"

namespace pfr::run {

struct RunResult {
    Outcome outcome = Outcome::kRunning;
    std::string message;
    uint64_t ticks = 0;
    double completion_time_s = -1.0;
    uint64_t command_hash = 0;
    double wall_time_s = 0.0;
};

// The result of a finished session; wall_time_s is the caller's measurement.
RunResult result_of(const Session &s, double wall_time_s);

// Runs `session` to its end. `on_tick` (optional) is called after every applied command, with the
// command, before the plant state moves on (e.g. for step timings). Thread-safe: each thread has
// its own mailbox, so sweeps may run SIL sessions in parallel.
RunResult run_sil(Session &session,
                  const std::function<void(const pfr::drive_command_t &)> &on_tick = {});

} // namespace pfr::run
