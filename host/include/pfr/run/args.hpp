// Command-line options shared by `pfr run` and `pfr-plant`, and the RunSpec they describe.
// SPDX-License-Identifier: MIT
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "pfr/path/path.hpp"
#include "pfr/run/eventlog.hpp"
#include "pfr/run/hil.hpp"
#include "pfr/run/session.hpp"
#include "pfr/run_info_t.hpp"

namespace pfr::run {

struct RunArgs {
    std::string path;                // shipped name or TOML file
    std::string robot = "cartesian"; // shipped robot name or robot TOML file
    std::vector<std::string> sets;   // --set KEY=VALUE overrides of the robot file, in order
    // Robot-file overrides by their own options (empty / NaN: the robot file's value).
    std::string dynamics;     // --dynamics: arm.dynamics
    bool gravity = false;     // --gravity: arm.gravity = true
    std::string elbow;        // --elbow: kinematics_options.elbow
    double keep_out = NAN;    // --keep-out: kinematics_options.keep_out
    bool no_keep_out = false; // --no-keep-out: kinematics_options.keep_out = 0 (the thesis' way)
    bool car_limit = false;   // --car-limit
    double car_scale = NAN;   // --car-scale
    bool sph_limit = false;   // --sph-limit
    double sph_scale = NAN;   // --sph-scale
    double usp_scale = NAN;   // --usp-scale
    std::string km_schedule;  // --km-schedule: servo.km_schedule
    std::string servo;        // --servo: servo.profile
    std::string method = "position";
    std::string excitation = "step";
    // --points N: N of the path's waypoints, evenly spaced along its table, the last kept (0:
    // all; Section VI.E's position-accuracy runs "utilized only 50 position steps").
    std::size_t points = 0;
    double interval_s = NAN; // NaN: the robot file's servo.interval
    // Servo timing: NaN / 0 = the robot file's value.
    double tv_s = NAN;
    double tv_frac = NAN; // --tv-frac: TV = this x --interval (velocity method); excludes --tv
    double max_dv = 0.0;  // --max-dv: velocity method, corner slow-down, in/s (0: off)
    uint64_t max_ticks = kDefaultMaxTicks; // --max-ticks: the cap on a run's ticks
    double valmin_rad = NAN;
    double tick_s = NAN;
    int sample_divider = 0;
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
    // --log: what OUT/run.lcmlog keeps. full: every message (~443 B per tick); commands: the
    // run's records and the MCU's commands (~139 B per tick), the plant's truth replayed from
    // them when read (PlantReplay, checked against PFR_RUN_END's log hash); none: no log kept
    // (the commands log is written while the run goes and removed once its outputs are).
    std::string log = "commands";
    // --trace: OUT/trace.csv's rows. decimated: at most kTraceCsvRows ticks, evenly spaced, the
    // first and last and every waypoint advance among them; full: every tick; none: no file.
    std::string trace = "decimated";
    std::string lcm_url;
    int32_t run_id = 0; // 0: a fresh one per run (a long-lived pfr-mcu tells runs apart by it)
    // HIL node options.
    double command_timeout_ms = 10.0;
    // HIL/PIL: how long to wait for the MCU to take the configuration and the first chunks.
    double startup_timeout_s = 5.0;
    int max_rerequests = 50;
    bool realtime = false;
    double drop = 0.0; // test only
    double dup = 0.0;  // test only
    uint64_t seed = 1;
    // The command that started the run, as a shell would read it (provenance in the log): pfr run
    // records its own (invocation()), pfr-plant gets it by --command-line, a sweep the row's.
    std::string command_line;
    // What closes the loop against the plant node, as its log and summary record it: hil
    // (pfr-mcu) or pil (pfr-pil: the Cortex-M3 image).
    std::string log_mode = "hil";
};

// --points: n of the waypoints w, evenly spaced along the table, the last kept (n = 0: all).
// Throws std::invalid_argument "--points N: FILE has only M waypoints" when n > M.
std::vector<Vec3> subsample_waypoints(const std::vector<Vec3> &w, std::size_t n,
                                      const std::string &file);

// Words joined as a POSIX shell reads them back (a word with a special character single-quoted).
std::string shell_join(const std::vector<std::string> &words);
// This process's command line (/proc/self/cmdline), shell_join-ed; empty if unreadable.
std::string invocation();

// v as a command-line number that reads back as the same double ("%.17g").
std::string num17(double v);

// Adds the path argument and the run options to `app` (both commands share them).
void add_run_options(CLI::App *app, RunArgs &a);
// Adds the plant node's transport options (timeouts, pacing, fault injection).
void add_hil_options(CLI::App *app, RunArgs &a);

// A new run identifier (1..2^31-1) from the clock and the process id.
int32_t fresh_run_id();

// Adds the robot options (--robot, --set, --dynamics, --gravity, conversion and KM options).
void add_robot_options(CLI::App *app, RunArgs &a);
// The robot of `a`: its file with every override of `a` applied. Throws std::invalid_argument
// naming the file/line/key or option.
robot::Robot load_robot(const RunArgs &a);
// The same with the path file's [spherical] settings (SPHLI/SPHSC/USPSC) applied first, for an
// articulated robot; the command line's options still win.
robot::Robot load_robot(const RunArgs &a, const pfr::path::Path &p);
// The robot's servo data into run options: gains, KM, VSAT, position limit, timing (tick,
// divider, VALMIN, TV), RO and the MCU's robot kind.
void apply_robot(const robot::Robot &rb, RunOptions &o);
// The robot's servo profile alone into `o`: profile, the profile's model KM (Robot::model_km),
// PTOS's alpha and omega (apply_robot does this too; pfr step and Table 4.2's steps, which keep
// their own timing, use it alone).
void apply_servo_profile(const robot::Robot &rb, RunOptions &o);
// The robot-file overrides `a`'s own options stand for ("arm.dynamics=lagrange", ...), then
// a.sets.
std::vector<std::string> robot_sets(const RunArgs &a);

// Loads the path and builds the spec. Throws std::invalid_argument with a message naming the
// file/line/key or option for bad input.
RunSpec make_spec(const RunArgs &a);
HilOptions make_hil_options(const RunArgs &a);
// Options given that do nothing in `mode` (sil, hil, pil) with the rest of `a` (e.g. --drop in
// SIL, --tv with STEP excitation, --interval with the position method): one sentence each, for
// a warning (issue 16: they were ignored silently).
std::vector<std::string> ineffective_options(const RunArgs &a, const std::string &mode);

// The arguments `pfr run --mode hil` gives the pfr-plant it starts: every run and HIL option of
// `a` (add_run_options, add_hil_options: an option added there is forwarded here), a run id
// (a fresh one unless set) and --progress.
std::vector<std::string> plant_node_argv(const RunArgs &a);
// The run's options as JSON (for run_info_t and summary.json's "config").
std::string options_json(const RunArgs &a, const RunSpec &spec);
// What a run's log keeps: "full" for --log full and for a spec without a robot (nothing to
// replay its plant from), else "commands" (--log none writes a commands log and removes it).
std::string log_level(const RunArgs &a, const RunSpec &spec);
// Sends the messages of `session` to `log` (every one, or log_level's "commands": all but
// PFR_TRUTH and PFR_STATE), starting with the run_info_t record (mode sil/hil).
// Returns the PFR_RUN_INFO record it logged (the HIL plant publishes the same on the bus).
pfr::run_info_t log_run(Session &session, EventLogWriter &log, const RunArgs &a,
                        const std::string &mode);
// The same record for a recording that keeps every message (log_level "full"), e.g. the bus
// copy a plant publishes with the truths; every other field unchanged.
pfr::run_info_t as_full_log(pfr::run_info_t ri);

// The run_info_t record that opens every log.
pfr::run_info_t make_run_info(const RunArgs &a, const RunSpec &spec, const std::string &mode);

} // namespace pfr::run
