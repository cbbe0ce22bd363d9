// Options of one run (servo, sequencer, timing) and their translation into the MCU configuration.
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "pfr/mcu_config_t.hpp"
#include "pfr/plant/sensors.hpp"
#include "pfr/run/trace.hpp"

namespace pfr::run {

enum class Method { kPosition = 0, kVelocity = 1 };
enum class Excitation { kStep = 0, kRamp = 1 };
// The firmware's servo profile (firmware/core/config.h servo_profile_t).
enum class ServoProfile { kThesis = 0, kPtos = 1 };

const char *to_string(Method m);
const char *to_string(Excitation e);
const char *to_string(ServoProfile p);

// The default cap on a run's ticks (RunOptions::max_ticks, pfr run --max-ticks).
inline constexpr uint64_t kDefaultMaxTicks = 4000000;
// What one tick costs, bytes, as measured on the circle (run.lcmlog with --log full and with the
// default --log commands, trace.csv with --trace full): for estimates.
inline constexpr double kLogBytesPerTick = 443.0;
inline constexpr double kCommandsLogBytesPerTick = 139.0;
inline constexpr double kTraceCsvBytesPerTick = 290.0;

struct RunOptions {
    Method method = Method::kPosition;
    Excitation excitation = Excitation::kStep;
    double tick_s = 50e-6;     // servo tick (the thesis' DELT), s
    int sample_divider = 5;    // model resync every this many ticks (T = DELS = 250 us)
    int plant_substeps = 1;    // RK4 steps per tick in the plant
    double tv_s = 0.0075;      // RAMP rise time TV, s
    double interval_s = 0.008; // velocity method: time per waypoint (TSTEP), s
    double valmin_rad = 0.001; // position method threshold VALMIN, motor rad
    bool adapt_km = false;     // the listing's KM adaptation (off: see issue 3)
    double ro = 0.5;           // RO, in/rad: tip inches = motor rad * RO (cartesian robot)
    // The firmware's gains per joint (servo_params_t) and position limit; defaults: ROBSIM2T's
    // (ctl_config_default). A robot file sets them (robot::Robot::servo).
    std::array<double, 3> k{1.0, 1.0, 1.0};
    std::array<double, 3> k1{0.6, 0.6, 0.6};
    std::array<double, 3> k2{10000.0, 10000.0, 10000.0};
    std::array<double, 3> km{59.29, 90.25, 77.44};
    std::array<double, 3> vsat{150.0, 150.0, 150.0};
    // The servo profile; PTOS's decel fraction and linear-zone natural frequency (rad/s) per joint.
    ServoProfile profile = ServoProfile::kThesis;
    std::array<double, 3> alpha{0.9, 0.9, 0.9};
    std::array<double, 3> omega{2000.0, 2000.0, 2000.0};
    double pos_limit_rad = 100.531; // 2*pi*16
    int robot_kind = 0;             // mcu_config_t.robot: 0 cartesian, 1 articulated
    bool resync_always = false;     // resync every T whatever V (default: the listing's rule)
    bool km_schedule_pose = false;  // each waypoint carries the KM of the arm's inertia there
    Vec3 start_in{0.0, 0.0, 0.0};   // tip position at the start (the robot's home), inches
    double settle_s = 0.0;          // keep simulating this long after the sequencer is done, s
    double max_time_s = 0.0;        // give up after this much simulated time; 0 = automatic
    // Velocity method: each waypoint's own time, the shortest for which no tip axis' reference
    // velocity steps by more than this between waypoints, in/s (pfr::path::corner_times); 0 =
    // off, every waypoint takes interval_s (the thesis).
    double max_dv_in_s = 0.0;
    // The most ticks a run may take (its time limit in ticks, checked before it starts): each
    // tick costs ~139 bytes of log (--log full: ~443), with --trace full ~290 of trace.csv, and
    // ~250 of memory when the log is read back, so the default 4e6 (200 s at 50 us) is ~0.56 GB
    // of log (issue 16, finding 2).
    uint64_t max_ticks = kDefaultMaxTicks;
    uint64_t trace_cap = 200000; // most trace samples kept (decimated evenly beyond), >= 1000
    // Whether the Session keeps its own trace samples (its advances it always keeps): false
    // where the run's log is read back for the outputs instead (pfr run, pfr-plant).
    bool keep_trace = true;
};

// Throws std::invalid_argument naming the option ("--tv: ...") when a value is out of range.
void validate(const RunOptions &opt);
// The same for the sensor options (named as pfr run's --encoder-counts, --tach-noise, ...).
void validate(const plant::SensorOptions &sensors);

// The MCU configuration for a run: the listing's gains (ctl_config_default) with the run's
// timing and sequencer settings, in the firmware's fixed-point integers.
pfr::mcu_config_t make_mcu_config(const RunOptions &opt, int32_t run_id,
                                  const std::array<int32_t, 3> &initial_joint_q16,
                                  int32_t num_waypoints);

// Simulated time after which a run of `points` waypoints is declared stuck.
double auto_max_time_s(const RunOptions &opt, size_t points);

} // namespace pfr::run
