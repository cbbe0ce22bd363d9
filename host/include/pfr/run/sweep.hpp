// Sweeps: grids of SIL runs, each a `pfr run` with some options set, run in parallel, recorded as
// rows that do not depend on the number of jobs or their order; shards of a grid for many
// machines and their merge. The thesis' studies (Ch. VI) are grids of this kind.
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace pfr::run {

// One grid axis: a run option without its dashes ("interval", "excitation", "sensor-seed") or a
// robot-file key with a dot ("servo.k1": passed as --set servo.k1=V), and its values as typed.
struct SweepAxis {
    std::string key;
    std::vector<std::string> values;
};

// A grid: the base `pfr run` arguments (PATH first), the axes (the last varies fastest), and
// runs per point with the sensor seed of repetition r = seed_from + r (Monte Carlo over noise).
struct SweepGrid {
    std::string
        kind; // interval, valmin, vmii, grid, ...: what made it (recorded, checked by merge)
    std::vector<std::string> base;
    std::vector<SweepAxis> axes;
    int runs_per_point = 1;
    uint64_t seed_from = 1;
    // Number of runs: product of the axes' sizes times runs_per_point.
    std::size_t size() const;
    // The `pfr run` arguments of run `index` (0 .. size()-1), base first.
    std::vector<std::string> args_of(std::size_t index) const;
    // The axis values of run `index`, in axis order, and its repetition.
    std::vector<std::string> values_of(std::size_t index) const;
    int rep_of(std::size_t index) const;
    nlohmann::json to_json() const;
    static SweepGrid from_json(const nlohmann::json &j); // throws std::invalid_argument
};

// What one run gives the sweep (the summary.json keys of the same name, in SIL).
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
};

// Parses "K/N" (1 <= K <= N); throws std::invalid_argument naming `option`.
std::pair<std::size_t, std::size_t> parse_shard(const std::string &spec,
                                                const std::string &option = "--shard");

// Checks every axis: known key, non-empty values, each value accepted by `pfr run` (parsing one
// run per value, none run). Throws std::invalid_argument naming the key and value.
void check_grid(const SweepGrid &g);

// Runs the runs i of the grid with i % shard_n == shard_k - 1 on `jobs` threads (0: every core),
// SIL, no files; a run that fails to start or ends badly is a row with its outcome. `progress`
// gets (done, total) after each run. Rows come back in index order.
std::vector<SweepRow> run_grid(const SweepGrid &g, unsigned jobs, std::size_t shard_k = 1,
                               std::size_t shard_n = 1,
                               const std::function<void(std::size_t, std::size_t)> &progress = {});

// sweep.json: {pfr_sweep, grid, shard (if not 1/1), rows}; byte-identical for the same grid and
// rows whatever the jobs, order or sharding (merge_sweeps of all shards equals the unsharded one).
nlohmann::json sweep_json(const SweepGrid &g, const std::vector<SweepRow> &rows,
                          std::size_t shard_k = 1, std::size_t shard_n = 1);
std::vector<SweepRow> rows_from_json(const nlohmann::json &j); // throws std::invalid_argument
// sweep.csv: one line per run: index, the axis values, rep, outcome, ticks, points,
// completion_time_s, peak path error X/Y/Z in mil, command_hash.
std::string sweep_csv(const SweepGrid &g, const std::vector<SweepRow> &rows);

// Merges shards' sweep.json: the same grid and format version in all, every run exactly once.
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
