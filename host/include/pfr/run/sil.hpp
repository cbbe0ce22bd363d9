// SIL: the firmware app linked into this process, behind the in-process mailbox HAL, driven by a
// Session exactly as the plant node drives it over LCM (same messages, same bytes, same order).
// SPDX-License-Identifier: MIT
#pragma once

#include "pfr/run/eventlog.hpp"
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

// What read_log gives for the log of this finished session, built in memory instead (no log is
// written: sweeps summarise their runs this way). `info`: the run's PFR_RUN_INFO record
// (make_run_info); `final_state`: mcu_state_name of the last command's state. The trace is the
// session's own, every tick unless the run passed options.trace_cap (then evenly decimated, where
// read_log keeps every tick); `events` is 0 (no log).
LogContents sil_contents(const Session &s, const pfr::run_info_t &info,
                         const std::string &final_state);

} // namespace pfr::run
