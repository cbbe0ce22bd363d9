// The record of one run (SIL or HIL), as the report and the summary read it: tip space (inches,
// the robot's forward kinematics of the joints) and joint space (motor radians).
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace pfr::run {

using Vec3 = std::array<double, 3>; // x, y, z (or joints 1..3)

// One servo tick (or every n-th tick when a trace is decimated; `tick` says which).
struct TraceSample {
    uint64_t tick = 0;
    double t = 0.0;      // s, tick * tick length
    Vec3 ref_in{};       // reference R the firmware applied, as a tip position, inches (FK(ref_q))
    Vec3 model_in{};     // firmware model position C as a tip position, inches (FK(model_q))
    Vec3 tip_in{};       // actual tip position from the plant, inches (FK(joint_q))
    Vec3 tip_vel_in_s{}; // actual tip velocity, inches/s
    Vec3 volt{};         // drive voltage per joint, V
    Vec3 current_a{};    // armature current per joint, A
    uint32_t wp_index = 0; // active waypoint index (UINT32_MAX before the first)
    // Joint space (what the MCU servos): motor rad and rad/s per joint.
    Vec3 ref_q{};     // reference R
    Vec3 model_q{};   // firmware model position C
    Vec3 joint_q{};   // actual motor angle
    Vec3 joint_vel{}; // actual motor velocity
};

// A waypoint completing: the thesis' path-error sample (CERR: waypoint minus actual tip).
struct Advance {
    uint32_t index = 0; // waypoint index, 0-based, in path order
    uint64_t tick = 0;
    double t = 0.0;     // s
    Vec3 waypoint_in{}; // desired tip position, inches (the direct conversion FK(waypoint_q))
    Vec3 tip_in{};      // actual tip position at that tick, inches
    Vec3 waypoint_q{};  // the joint waypoint the MCU was given, rad
    Vec3 joint_q{};     // actual motor angles at that tick, rad
    Vec3 model_q{};     // the firmware's computer model C at that tick, rad (the thesis' Path
                        // Error, CERR, is waypoint minus this)
};

struct Trace {
    std::string name;                // run name (path name)
    double tick_s = 50e-6;           // tick length, s
    std::string robot = "cartesian"; // robot name (its kinematics: cartesian or articulated)
    // True when joint space is not a scaled copy of tip space (the articulated arm): the report
    // then adds the joint-space figures (Table 7.1's (a)-(e)).
    bool joint_space_figures = false;
    // The whole desired path, inches, in order: the direct conversion (tip -> joints -> tip, no
    // simulation) of the path, i.e. after any limiting and scaling: what the arm is asked to
    // follow.
    std::vector<Vec3> waypoints_in;
    // Where the desired path begins, inches: the start's direct conversion, where the arm is at
    // tick 0 (waypoints_in, like the MCU's FIFO, holds only the points after it). NaN: unknown.
    Vec3 start_in{NAN, NAN, NAN};
    std::vector<Vec3> waypoints_q; // the same path as joint waypoints, rad (what the MCU got)
    // The path as generated, before the conversion's limiting and scaling, inches; start first
    // is not included (as waypoints_in). Equal to waypoints_in when nothing was limited or scaled.
    std::vector<Vec3> path_in;
    std::vector<TraceSample> samples;
    std::vector<Advance> advances;
    // The tip's distance to the desired path at each sample, inches, once computed (pfr run's
    // finish and pfr report do, so summary and figures share one pass):
    // pfr::report::tip_path_distances returns it when it has one value per sample, else computes
    // it.
    std::vector<double> path_distance_in;
};

} // namespace pfr::run
