// A made-up run shaped like the thesis' 505-point circle (Fig. 6.4), for tests, benchmarks,
// examples. SPDX-License-Identifier: MIT
#pragma once

#include "pfr/run/trace.hpp"

#include <cstddef>

namespace pfr::report {

// Home (0,0,0) -> (1, 0.5, 0.5) in equal steps of at most 0.1 in, a circle of radius 0.5 about
// (0.5, 0.5) at z = 0.5, and back home; `waypoints` in all (at least 8). The reference steps to
// the next waypoint every samples / waypoints ticks (one Advance each) and the tip follows it
// through a second-order lag (700 rad/s, damping 0.9); voltage and current are plausible shapes
// derived from that motion. Deterministic. Not a simulation of the servo.
run::Trace synthetic_circle_trace(size_t samples = 80000, size_t waypoints = 505,
                                  double tick_s = 50e-6);

} // namespace pfr::report
