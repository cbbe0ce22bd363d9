// Corner slow-down for the velocity method: each waypoint's own time, so that no axis' reference
// velocity steps by more than a limit from one waypoint to the next.
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <vector>

namespace pfr::path {

using Point3 = std::array<double, 3>;

// The velocity method with RAMP over the whole interval moves the reference from waypoint to
// waypoint at a constant velocity, so its velocity steps at every waypoint; a servo tracks a
// step of dv in one axis with an error of about dv / omega (the PTOS loop's natural frequency):
// at a right-angle corner of the circle's home line, 1.25 in/s, that is 0.6 mil at omega = 2000.
//
// Returns each waypoint's time (points[i] is reached from points[i-1], points[0] from start),
// seconds, at least `interval_s` (the thesis' fixed TSTEP), the shortest ones for which every
// axis' velocity step between consecutive moving waypoints, and from and to rest at the ends, is
// at most `max_dv` (units of the points per second). The points stay as they are: the path is
// not changed, only slowed down where it turns (or starts and stops). A repeated point (no move)
// takes no time in the firmware; its entry is `interval_s` and it does not separate its
// neighbours. Throws std::invalid_argument for a non-finite or non-positive interval or max_dv,
// or a non-finite point.
std::vector<double> corner_times(const Point3 &start, const std::vector<Point3> &points,
                                 double interval_s, double max_dv);

// The largest velocity step (any axis, including from and to rest) of `points` moved through
// with the given per-waypoint times, units per second; the check of corner_times' contract.
double max_velocity_step(const Point3 &start, const std::vector<Point3> &points,
                         const std::vector<double> &times_s);

} // namespace pfr::path
