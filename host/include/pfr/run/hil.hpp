// HIL, plant side: the Session driven over LCM against a separate MCU process, in lock-step.
// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "pfr/run/session.hpp"
#include "pfr/run/sil.hpp"

namespace pfr::run {

struct HilOptions {
    std::string lcm_url;             // empty: LCM's default
    double command_timeout_s = 0.01; // re-publish the state when no command came in this time
    int max_rerequests = 50;         // then the MCU is declared lost (0.5 s by default)
    double startup_timeout_s = 5.0;  // for the MCU to take the configuration and start
    double retransmit_s = 0.02;      // waypoint chunks not acked in this time are re-sent
    bool realtime = false;           // pace ticks on the wall clock, count missed deadlines
    double drop_prob = 0.0;          // test only: drop each outgoing message with this chance
    double dup_prob = 0.0;           // test only: send each outgoing message twice with this chance
    uint64_t seed = 1;               // of the drop/duplicate sequence
    bool progress = false;           // a progress line on stderr (runs longer than a second)
    // Publish PFR_RUN_INFO (these bytes, once, before the configuration) and every tick's
    // PFR_TRUTH on the bus too, so an lcm-logger recording of the run is a whole pfr log.
    bool publish_truth = true;
    std::vector<uint8_t> run_info;
};

struct HilStats {
    uint64_t rerequests = 0;       // states re-published for a missing command
    uint64_t missed_deadlines = 0; // realtime mode: ticks that started late
    uint64_t dropped = 0, duplicated = 0;
    uint64_t rejected = 0; // messages that did not decode (counted, ignored)
};

// Runs the session to its end over LCM. Never throws for MCU misbehaviour: the session's
// outcome says what happened. Throws std::runtime_error if LCM cannot be opened.
RunResult run_hil_plant(Session &session, const HilOptions &opt, HilStats *stats = nullptr);

} // namespace pfr::run
