// Sweeps: grids of SIL runs, each a `pfr run` with some options set, run in parallel, recorded as
// rows that do not depend on the number of jobs or their order; shards of a grid for many
// machines and their merge. The thesis' studies (Ch. VI) are grids of this kind.
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "pfr/run/options.hpp"

namespace pfr::run {

// One grid axis: a run option without its dashes ("interval", "excitation", "sensor-seed") or a
// robot-file key with a dot ("servo.k1": passed as --set servo.k1=V), and its values as typed.
struct SweepAxis {
    std::string key;
    std::vector<std::string> values;
};

// A grid: the base `pfr run` arguments (PATH first), the axes (the last varies fastest), and
// runs per point with the sensor seed of repetition r = seed_from + r (Monte Carlo over noise).
// Kind "steps" is Table 4.2's grid of single-axis steps (see steps_grid) instead of `pfr run`s.
struct SweepGrid {
    std::string
        kind; // interval, valmin, vmii, grid, steps: what made it (recorded, checked by merge)
    std::vector<std::string> base;
    std::vector<SweepAxis> axes;
    int runs_per_point = 1;
    uint64_t seed_from = 1;
    double tolerance_mil = 1.0; // each run's verdict (summary.json's), > 0
    // Number of runs: product of the axes' sizes times runs_per_point.
    std::size_t size() const;
    // The `pfr run` arguments of run `index` (0 .. size()-1), base first.
    std::vector<std::string> args_of(std::size_t index) const;
    // The command that reproduces run `index` with its own full report ("pfr run ..." or, for
    // steps, "pfr step ..."), as words.
    std::vector<std::string> command_of(std::size_t index) const;
    // The axis values of run `index`, in axis order, and its repetition.
    std::vector<std::string> values_of(std::size_t index) const;
    int rep_of(std::size_t index) const;
    nlohmann::json to_json() const;
    static SweepGrid from_json(const nlohmann::json &j); // throws std::invalid_argument
};

// Table 4.2 as a grid (kind "steps"): axis "step" = "PROGRAM:SIZE" (each row of the table whose
// program is in `programs`; empty: all) and axis "axis" = x, y, z. Throws std::invalid_argument
// for an unknown program.
// `servos` (thesis, ptos), when given, adds a third axis "servo": each step with each profile.
SweepGrid steps_grid(const std::vector<std::string> &programs = {},
                     const std::vector<std::string> &servos = {});
// The options of one Table 4.2 step: the program's timing and the servo profile (PTOS: the
// cartesian robot file's servo.alpha, servo.omega and model KM, servo.ptos_km).
RunOptions step_options(const std::string &program, const std::string &servo);

// What one run gives the sweep: its summary.json's keys of the same names (SIL), or for a steps
// grid the step's completion time beside the thesis'.
struct SweepRow {
    std::size_t index = 0;
    std::string outcome; // done, timeout, mcu-fault, ..., or "bad-input" (the message says why)
    std::string message;
    uint64_t ticks = 0;
    std::size_t points = 0;
    double completion_time_s = -1.0;            // -1 when not every waypoint was done in order
    std::array<double, 3> peak_path_error_in{}; // at advances, per axis (tip space)
    bool in_order = false;
    std::string command_hash;
    std::string verdict;                // pass or fail (summary.json's verdict.result), or empty
    double peak_path_distance_in = NAN; // tip to the desired path, every tick (NaN: none)
    double rms_path_distance_in = NAN;
    // The drive per joint (summary.json's keys of the same names: copper_loss_j NaN when the
    // run's motor resistance is unknown or it never ran; peak_current_a NaN when no tick ran).
    // drive_metrics is false for a row read from a sweep.json written before these existed: it
    // then has none of them (sweep_json leaves the keys out, sweep_csv the cells empty).
    bool drive_metrics = true;
    std::array<double, 3> copper_loss_j{NAN, NAN, NAN};
    std::array<double, 3> peak_current_a{NAN, NAN, NAN};
    std::array<uint64_t, 3> drive_sign_changes{};
    std::array<double, 3> drive_sign_changes_per_s{NAN, NAN, NAN};
    // Through +-1 % VSAT (summary.json's drive_reversals_per_s); NaN: not recorded.
    std::array<double, 3> drive_reversals_per_s{NAN, NAN, NAN};
    double thesis_s = NAN; // steps: Table 4.2's time for this step and axis
    double bound_s = NAN;  // steps: the time-optimal move's (StepResult::bound_s)
    double settle_s = NAN; // steps: the plant settled within VALMIN (StepResult::settle_s; NaN:
                           // never)
    std::string report;    // the run's own index.html relative to the sweep's --out, if written
};

// Where run `index`'s own outputs go under a sweep's --out when --run-reports: "runs/NNNN".
std::string run_report_dir(std::size_t index);

// Parses "K/N" (1 <= K <= N); throws std::invalid_argument naming `option`.
std::pair<std::size_t, std::size_t> parse_shard(const std::string &spec,
                                                const std::string &option = "--shard");

// Checks every axis: known key, non-empty values, each value accepted by `pfr run` (parsing one
// run per value, none run). Throws std::invalid_argument naming the key and value. Without
// `run_outputs` (--run-reports) a run keeps no log or trace, so --log and --trace are refused.
void check_grid(const SweepGrid &g, bool run_outputs = true);

// Runs the runs i of the grid with i % shard_n == shard_k - 1 on `jobs` threads (0: every core),
// SIL; a run that fails to start or ends badly is a row with its outcome. Without `reports_dir`
// nothing is written (each run is summarised in memory, every tick up to 2^21 of them); with it
// each run leaves what `pfr run` leaves (log, trace.csv, summary.json, report) in
// reports_dir/run_report_dir(i) and its row names that index.html. Either way the rows are the
// same. `progress` gets (done, total) after each run. Rows come back in index order.
std::vector<SweepRow> run_grid(const SweepGrid &g, unsigned jobs, std::size_t shard_k = 1,
                               std::size_t shard_n = 1,
                               const std::function<void(std::size_t, std::size_t)> &progress = {},
                               const std::string &reports_dir = "");

// The velocity-method input interval study's bisection (Ch. VI.D, the VMII): the shortest
// interval in [lo, hi] whose run has every waypoint done in order and a peak path error (at
// advances, any axis) under `error_in`, to within `resolution`, assuming the error grows as the
// interval shrinks (every run tried is returned, so a violation is visible). `base`: the `pfr run`
// arguments without --interval. interval_s < 0: even `hi` is over the bound. `on_run` (optional)
// gets each run's interval and row as it ends. Throws std::invalid_argument for a bad base.
struct VmiiResult {
    double interval_s = -1.0;
    double lo = 0, hi = 0;      // the final bracket
    SweepGrid grid;             // kind vmii, axis interval = the intervals tried, in order
    std::vector<SweepRow> rows; // one per interval tried, index = the order tried
};
VmiiResult find_vmii(const std::vector<std::string> &base, double error_in, double lo, double hi,
                     double resolution,
                     const std::function<void(const std::string &, const SweepRow &)> &on_run = {},
                     double tolerance_mil = 1.0);

// sweep.json: {pfr_sweep, grid, shard (if not 1/1), rows}; byte-identical for the same grid and
// rows whatever the jobs, order or sharding (merge_sweeps of all shards equals the unsharded one).
nlohmann::json sweep_json(const SweepGrid &g, const std::vector<SweepRow> &rows,
                          std::size_t shard_k = 1, std::size_t shard_n = 1);
std::vector<SweepRow> rows_from_json(const nlohmann::json &j); // throws std::invalid_argument
// sweep.csv: one line per run: index, the axis values, rep, outcome, verdict, ticks, points,
// completion_time_s, peak path error X/Y/Z in mil, peak and RMS distance in mil, in order,
// command_hash, then per joint x, y, z: copper_loss_*_j, peak_current_*_a, sign_changes_*,
// sign_changes_*_per_s (empty cells: null, or a row from before them) (steps: index, step,
// axis, outcome, time_s, thesis_s, deviation_pct).
std::string sweep_csv(const SweepGrid &g, const std::vector<SweepRow> &rows);

// Merges shards' sweep.json: the same grid and format version in all, every run exactly once,
// and rows with the drive metrics in all shards or in none (shards written by one pfr).
// Throws std::invalid_argument naming the file (first of `names`) at fault.
nlohmann::json merge_sweeps(const std::vector<nlohmann::json> &shards,
                            const std::vector<std::string> &names);

// Progress on stderr: a bar with percent and ETA on a TTY, a line every few seconds otherwise.
class SweepProgress {
  public:
    explicit SweepProgress(std::string what, bool quiet = false);
    void operator()(std::size_t done, std::size_t total);

  private:
    std::string what_;
    bool quiet_, tty_;
    double t0_, last_ = -1e9;
};

} // namespace pfr::run
