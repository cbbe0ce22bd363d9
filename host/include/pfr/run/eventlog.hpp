// Run logs in the LCM event-log format (readable by lcm-logplayer), written atomically, and read
// back into a Trace for reports and checks.
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "pfr/mcu_status_t.hpp"
#include "pfr/run/trace.hpp"
#include "pfr/run_end_t.hpp"
#include "pfr/run_info_t.hpp"

namespace pfr::run {

// Writes events to PATH.part and renames it to PATH on close(), so a log is either whole or
// absent under its name. Throws std::runtime_error naming the file on any I/O error.
class EventLogWriter {
  public:
    explicit EventLogWriter(std::string path);
    ~EventLogWriter(); // if close() was not called: the log stays PATH.part (incomplete)
    EventLogWriter(const EventLogWriter &) = delete;
    EventLogWriter &operator=(const EventLogWriter &) = delete;

    void write(const std::string &channel, const std::vector<uint8_t> &bytes, int64_t utime);
    void close();
    uint64_t events() const { return events_; }
    const std::string &path() const { return path_; }

  private:
    std::string path_;
    void *log_ = nullptr; // lcm_eventlog_t
    uint64_t events_ = 0;
};

// A log that cannot be used: missing, empty, truncated, or not a pfr run.
struct LogError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct LogContents {
    pfr::run_info_t info;
    Trace trace;                      // every tick (no decimation), advances from the commands
    uint64_t ticks = 0;               // commands applied (one per tick)
    uint64_t command_hash = 0;        // FNV-1a 64 over the applied commands' voltages, as Session
    std::vector<uint32_t> done_order; // waypoint indices in the order they completed
    uint64_t events = 0;
    std::string final_state; // idle/running/done/fault of the last command
    // The MCU's last status of this run (HIL, PIL: the plant waits for one after the last tick;
    // SIL logs none): its counters and tick timing go to summary.json's "mcu".
    bool have_status = false;
    pfr::mcu_status_t last_status{};
    // False for a PATH.part log (EventLogWriter's name until close(): the run was killed or is
    // still going): what it holds up to its last whole event, an interrupted run.
    bool complete = true;
    // Ticks whose command or truth is missing (0 in a plant's own log; a recording of the bus by
    // lcm-logger can lose UDP datagrams): skipped; the command hash and the trace cover the rest.
    uint64_t gap_ticks = 0;
    // Of gap_ticks, those after the log's last tick: PFR_RUN_END says the run applied more ticks
    // than the log holds, and nothing else is wrong (a recording stopped before the run's last
    // datagrams arrived). ticks counts the log's ticks only.
    uint64_t tail_ticks = 0;
    // pfr events that do not decode (a damaged log): skipped, counted, the first one named
    // ("LOG: event N: PFR_COMMAND does not decode").
    uint64_t skipped_events = 0;
    std::string first_skipped;
    // PFR_RUN_END, the last event of a log of version 3 on: the run's ticks, command hash, log
    // hash and outcome. When every tick is there and no event was skipped, read_log checks the
    // log against it (a mismatch is a LogError: the log was altered).
    bool have_end = false;
    pfr::run_end_t end{};
    uint64_t log_hash = 0; // FNV-1a 64 over each applied command's and truth's bytes
    // What the log keeps (options_json's log_level, version 4 on; "full" before): "full", or
    // "commands", whose truth read_log replays from the commands (PlantReplay).
    std::string level = "full";
};

// The MCU's sequencer state as the log and summary name it: idle, running, done, fault ("?").
const char *mcu_state_name(int state);

// Reads a run log. Commands are taken once per tick, in tick order (re-sent duplicates are
// skipped), each paired with the plant truth of that tick. Throws LogError naming the file. A log
// named *.part may end in a cut-off event (ignored; complete = false).
//
// The log is untrusted input. Its framing is read here, not by liblcm: every event starts with
// the sync word where the previous one ends, its channel length is in [1, 63] (LCM's channel
// limit), its data length bounded and within the file; a closed log that ends inside an event is
// "truncated at event N". The run-info record is checked before it is decoded (string lengths,
// num_waypoints <= 10^7 and equal to the waypoints it holds) and after (tick_s, ro, waypoints
// finite); every command's done_first/done_count/wp_index/num_joints against its num_waypoints,
// at most num_waypoints completions in all; a second run-info record (two runs in one log) is
// refused. A log of version 3 on ends with PFR_RUN_END: a closed log without it is "truncated
// after event N" (a recording of the bus too), and a whole log (no gap, no
// skipped event) must hold exactly the ticks, command hash and log hash it records. An
// out-of-sequence command (a damaged tick) is skipped and named. Events are numbered from 0 in file
// order (EventLogWriter's event number); a violation throws LogError naming the event and the
// field. Nothing is allocated by a number from the file beyond what the file's size holds.
LogContents read_log(const std::string &path);

} // namespace pfr::run
