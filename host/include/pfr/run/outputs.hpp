// What a run leaves behind besides its log: summary.json and trace.csv, written atomically.
// SPDX-License-Identifier: MIT
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pfr/run/eventlog.hpp"
#include "pfr/run/command_hash.hpp"

namespace pfr::run {

// The verdict's default tolerance, mil: the thesis' accuracy goal, "within the desired 0.001
// inches of accuracy" per axis (Goodway 1987, Ch. VI.D.1, Linear Motion; VI.D.2, Circular Motion:
// "well within the accuracy described by the desired Position Method value of 0.001 inches").
constexpr double kDefaultToleranceMil = 1.0;

// Throws std::invalid_argument "OPTION: ..." unless `mil` is a finite number > 0.
void check_tolerance_mil(double mil, const std::string &option = "--tolerance");

struct RunMeta {
    std::string mode;        // sil or hil
    std::string outcome;     // done, mcu-fault, ...
    std::string message;     // empty when done
    double wall_time_s = 0;  // the run itself (not the post-processing)
    uint64_t plant_hash = 0; // the hash the plant computed while running (must equal the log's)
    // PIL: pfr-pil's counters (its --stats JSON), null otherwise. Its icount_shift (>= 0: QEMU
    // under -icount) turns the board's tick counts into instructions.
    nlohmann::json bridge;
    // HIL, PIL: the plant node's link counters (plant.json: rerequests, missed_deadlines,
    // dropped, duplicated, rejected, stale_commands, chunk_retransmits), null in SIL.
    nlohmann::json link = nullptr;
    // The verdict's tolerance on the path error at advances, per axis, mil (> 0).
    double tolerance_mil = kDefaultToleranceMil;
};

// pfr-pil's --stats JSON (OUT/pil.json of a PIL run), or null when the file is missing or not a
// JSON object: the summary then has no "bridge" and counts stay in the board's units.
nlohmann::json read_bridge_stats(const std::string &path);

// The summary of a run from its log: the keys of DESIGN.md's summary.json, the tip's distance to
// the desired path over every tick (peak, RMS), and the verdict against meta.tolerance_mil:
// {"result": "pass"|"fail", "criterion", "reasons" (why it failed; empty on a pass), "warnings"
// (what does not fail it: the distance between advances above the tolerance)}. A run fails when
// its outcome is not done, when not every waypoint was done once in order, or when the path
// error at advances (peak_path_error_in, the thesis' criterion) exceeds the tolerance on an axis.
// Per joint also the drive: copper_loss_j (I^2 R summed over every tick x tick_s, R the run
// record's motors' r_ohm, null without them), peak_current_a, drive_sign_changes and
// drive_sign_changes_per_s (the drive voltage's sign against the last non-zero one).
nlohmann::json make_summary(const LogContents &log, const RunMeta &meta);

// Creates DIR (and its parents) if missing and checks a file can be written in it; throws
// std::invalid_argument "OPTION: cannot ... DIR: reason" (bad input: exit 2) otherwise.
void prepare_output_dir(const std::string &dir, const std::string &option = "--out");

// What a run writes besides the report (report::report_file_names()): run.lcmlog, trace.csv,
// summary.json, plant.json (HIL, PIL), pil.json (PIL).
const std::vector<std::string> &run_file_names();

// prepare_output_dir for a new run, which must not leave a previous run's files beside its own:
// removes from DIR every file a pfr run or report writes (run_file_names(), the report's, and
// their .part/.tmp temporaries) and returns their names. Refuses, std::invalid_argument "OPTION:
// DIR ... FILE" (exit 2), a DIR that holds a file but no summary.json, run.lcmlog or
// run.lcmlog.part, i.e. is not a pfr run's. Subdirectories (other runs, as make demo nests
// out/demo/articulated) and files with other names are left alone.
std::vector<std::string> prepare_run_dir(const std::string &dir,
                                         const std::string &option = "--out");

// Writes `text` to PATH via PATH.part + rename (pfr::io::write_file_atomic: a device or FIFO is
// written through, a symbolic link's target replaced); throws std::runtime_error naming the file
// and the system's error.
void write_file_atomic(const std::string &path, const std::string &text);

// trace.csv's default row limit (--trace decimated).
inline constexpr size_t kTraceCsvRows = 10000;
// The samples trace.csv writes: all when max_rows is 0 or not fewer than the samples; else every
// k-th from the first (k the smallest that leaves at most max_rows), the last, and the sample of
// each waypoint advance's tick, in order.
std::vector<size_t> trace_csv_rows(const Trace &trace, size_t max_rows);
// trace.csv: one row per sample of trace_csv_rows (t, ref, model, tip, tip velocity, volts,
// currents, waypoint, joints).
void write_trace_csv(const std::string &path, const Trace &trace, size_t max_rows = 0);

} // namespace pfr::run
