// What a run leaves behind besides its log: summary.json and trace.csv, written atomically.
// SPDX-License-Identifier: MIT
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "pfr/run/eventlog.hpp"

namespace pfr::run {

struct RunMeta {
    std::string mode;        // sil or hil
    std::string outcome;     // done, mcu-fault, ...
    std::string message;     // empty when done
    double wall_time_s = 0;  // the run itself (not the post-processing)
    uint64_t plant_hash = 0; // the hash the plant computed while running (must equal the log's)
    // PIL: pfr-pil's counters (its --stats JSON), null otherwise. Its icount_shift (>= 0: QEMU
    // under -icount) turns the board's tick counts into instructions.
    nlohmann::json bridge;
};

// pfr-pil's --stats JSON (OUT/pil.json of a PIL run), or null when the file is missing or not a
// JSON object: the summary then has no "bridge" and counts stay in the board's units.
nlohmann::json read_bridge_stats(const std::string &path);

// The summary of a run from its log: the keys of DESIGN.md's summary.json.
nlohmann::json make_summary(const LogContents &log, const RunMeta &meta);

// Creates DIR (and its parents) if missing and checks a file can be written in it; throws
// std::invalid_argument "OPTION: cannot ... DIR: reason" (bad input: exit 2) otherwise.
void prepare_output_dir(const std::string &dir, const std::string &option = "--out");

// Writes `text` to PATH via PATH.part + rename; throws std::runtime_error naming the file.
void write_file_atomic(const std::string &path, const std::string &text);

// trace.csv: one row per tick (t, ref, model, tip, tip velocity, volts, currents, waypoint).
void write_trace_csv(const std::string &path, const Trace &trace);

// "0x" + 16 hex digits.
std::string hash_hex(uint64_t h);

} // namespace pfr::run
