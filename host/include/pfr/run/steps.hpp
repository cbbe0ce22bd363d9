// Single-axis step responses and the Table 4.2 grid (Goodway 1987, Ch. IV.E) through SIL.
// SPDX-License-Identifier: MIT
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pfr/robot/robot.hpp"
#include "pfr/run/trace.hpp"

#include "pfr/run/options.hpp"

namespace pfr::run {

struct StepResult {
    int axis = 0;                // 0 x, 1 y, 2 z
    double size_in = 0.0;        // step, inches (tip)
    double time_s = -1.0;        // first tick with |E| < VALMIN on that joint (firmware's test)
    double overshoot_in = 0.0;   // largest travel beyond the target, inches (>= 0)
    double final_error_in = 0.0; // target - tip at the end (settle included), inches
    double max_error_in = 0.0;   // largest |target - tip| after the step began... its length at t=0
    bool completed = false;      // the sequencer reached DONE
    std::string message;         // why not, if not
    // The plant's |target - position| < VALMIN from this time to the end of the run (settle
    // included), s; -1 when it never stays there (the truth, not the firmware's model).
    double settle_s = -1.0;
    // The time-optimal rest-to-rest move of this size for the real motor (|V| <= VSAT; armature
    // lag, back-EMF, friction: plant::time_optimal_move), s; NaN when not computed (joint steps of
    // a coupled arm).
    double bound_s = NAN;
    double time_over_bound() const { return time_s >= 0 ? time_s / bound_s : NAN; }
    double settle_over_bound() const { return settle_s >= 0 ? settle_s / bound_s : NAN; }
};

// One step from rest at the origin on `axis` (0..2) of `size_in` inches; the run goes on for
// `settle_s` after completion to measure overshoot and final error.
StepResult run_step(int axis, double size_in, const RunOptions &opt, double settle_s = 0.02);

// One joint step of `size_rad` on `joint` (0..2) from rest at `pose` (joint rad) through SIL with
// the robot `rb` (its plant, servo data and KM schedule); StepResult's *_in fields are then in
// rad. `opt` as from the robot (timing, excitation). Throws std::invalid_argument naming --pose,
// --joint or --size when the pose or the target is outside the robot's joint limits.
StepResult run_joint_step(const std::shared_ptr<const robot::Robot> &rb, int joint, double size_rad,
                          const Vec3 &pose, const RunOptions &opt, double settle_s = 0.02);

// The phase plane of one cartesian step on `axis` of `size_in` (velocity against position, motor
// rad) run with both servo profiles (`thesis`, `ptos`: their options), each with its switching
// curve, and the trajectory of the time-optimal move (plant::time_optimal_move, simulated on the
// plant): written to png_path, and the points drawn to png_path with .csv for .png. Throws
// std::runtime_error naming the file when it cannot be written.
void write_step_profiles_figure(int axis, double size_in, const RunOptions &thesis,
                                const RunOptions &ptos, const std::string &png_path);

// A row of Table 4.2: DSL program, its step size and the thesis' completion time per axis.
struct Table42Row {
    std::string program; // ROBSIM1, ROBSIM2, ROBSIM3, ROBSIM2N
    double size_in;
    double thesis_s[3]; // X, Y, Z, seconds
};
// Table 4.2 as printed in the thesis (Goodway 1987, p. IV-E, "DSL SINGLE RUN MODIFICATIONS").
const std::vector<Table42Row> &table_4_2();
// The DSL CONTRL settings of each program (Fig. 4.6): tick = DELT, resync every DELS.
RunOptions program_options(const std::string &program);

struct SweepEntry {
    std::string program;
    int axis;
    double size_in;
    double time_s;
    double thesis_s;
    double deviation_pct() const { return 100.0 * (time_s - thesis_s) / thesis_s; }
};
// The whole grid, on `threads` threads (0 = hardware concurrency); progress on stderr if asked.
std::vector<SweepEntry> sweep_table_4_2(unsigned threads = 0, bool progress = false);

} // namespace pfr::run
