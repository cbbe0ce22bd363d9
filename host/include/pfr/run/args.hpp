// Command-line options shared by `pfr run` and `pfr-plant`, and the RunSpec they describe.
// SPDX-License-Identifier: MIT
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "pfr/run/eventlog.hpp"
#include "pfr/run/hil.hpp"
#include "pfr/run/session.hpp"
#include "pfr/run_info_t.hpp"

namespace pfr::run {

struct RunArgs {
    std::string path; // shipped name or TOML file
    std::string robot = "cartesian";
    std::string method = "position";
    std::string excitation = "step";
    double interval_s = 0.008;
    double tv_s = 0.0075;
    double valmin_rad = 0.001;
    double tick_s = 50e-6;
    int sample_divider = 5;
    int substeps = 1;
    double settle_s = 0.0;
    double max_time_s = 0.0;
    bool adapt_km = false;
    // Sensors as the MCU sees them (plant::SensorOptions); all off by default.
    uint32_t encoder_counts = 0;  // encoder counts per motor revolution, 0 = ideal
    double tach_resolution = 0.0; // rad/s per tach step, 0 = ideal
    double encoder_noise = 0.0;   // rad, standard deviation
    double tach_noise = 0.0;      // rad/s, standard deviation
    uint64_t sensor_seed = 1;     // seed of the sensor noise
    std::string out = "out/run";
    std::string lcm_url;
    int32_t run_id = 0; // 0: a fresh one per run (a long-lived pfr-mcu tells runs apart by it)
    // HIL node options.
    double command_timeout_ms = 10.0;
    int max_rerequests = 50;
    bool realtime = false;
    double drop = 0.0; // test only
    double dup = 0.0;  // test only
    uint64_t seed = 1;
};

// Adds the path argument and the run options to `app` (both commands share them).
void add_run_options(CLI::App *app, RunArgs &a);
// Adds the plant node's transport options (timeouts, pacing, fault injection).
void add_hil_options(CLI::App *app, RunArgs &a);

// A new run identifier (1..2^31-1) from the clock and the process id.
int32_t fresh_run_id();

// Loads the path and builds the spec. Throws std::invalid_argument with a message naming the
// file/line/key or option for bad input.
RunSpec make_spec(const RunArgs &a);
HilOptions make_hil_options(const RunArgs &a);
// The arguments `pfr run --mode hil` gives the pfr-plant it starts: every run and HIL option of
// `a` (add_run_options, add_hil_options: an option added there is forwarded here), a run id
// (a fresh one unless set) and --progress.
std::vector<std::string> plant_node_argv(const RunArgs &a);
// The run's options as JSON (for run_info_t and summary.json's "config").
std::string options_json(const RunArgs &a, const RunSpec &spec);
// Sends every message of `session` to `log`, starting with the run_info_t record (mode sil/hil).
void log_run(Session &session, EventLogWriter &log, const RunArgs &a, const std::string &mode);

// The run_info_t record that opens every log.
pfr::run_info_t make_run_info(const RunArgs &a, const RunSpec &spec, const std::string &mode);

} // namespace pfr::run
