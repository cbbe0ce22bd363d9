// The record of one run (SIL or HIL), as the report and the summary read it. Cartesian, inches.
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace pfr::run {

using Vec3 = std::array<double, 3>; // x, y, z (or joints 1..3)

// One servo tick (or every n-th tick when a trace is decimated; `tick` says which).
struct TraceSample {
    uint64_t tick = 0;
    double t = 0.0;        // s, tick * tick length
    Vec3 ref_in{};         // reference R the firmware applied, tip inches (motor rad * RO)
    Vec3 model_in{};       // firmware model position C, tip inches
    Vec3 tip_in{};         // actual tip position from the plant, inches
    Vec3 tip_vel_in_s{};   // actual tip velocity, inches/s
    Vec3 volt{};           // drive voltage per joint, V
    Vec3 current_a{};      // armature current per joint, A
    uint32_t wp_index = 0; // active waypoint index (UINT32_MAX before the first)
};

// A waypoint completing: the thesis' path-error sample (CERR: waypoint minus actual tip).
struct Advance {
    uint32_t index = 0; // waypoint index, 0-based, in path order
    uint64_t tick = 0;
    double t = 0.0;     // s
    Vec3 waypoint_in{}; // desired tip position, inches
    Vec3 tip_in{};      // actual tip position at that tick, inches
};

struct Trace {
    std::string name;               // run name (path name)
    double tick_s = 50e-6;          // tick length, s
    std::vector<Vec3> waypoints_in; // the whole desired path, inches, in order
    std::vector<TraceSample> samples;
    std::vector<Advance> advances;
};

} // namespace pfr::run
