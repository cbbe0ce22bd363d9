// Axis ranges and nice-number ticks (1, 2, 5 x 10^k; Heckbert, Graphics Gems, 1990) with labels.
// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

namespace pfr::report {

// A closed data interval [lo, hi] along one axis.
struct Range {
    double lo = 0.0;
    double hi = 1.0;
    double span() const { return hi - lo; }
};

// Ticks along one axis: every multiple of `step` inside the range.
struct Ticks {
    std::vector<double> values; // ascending, each an exact multiple of step (k * step)
    double step = 0.0;          // 1, 2 or 5 x 10^k
    int decimals = 0;           // digits after the point that tell the ticks apart
    bool scientific = false;    // labels as d.ddde+NN (very large or very small values)
};

// Heckbert's nicenum: a 1, 2, 5 x 10^k number close to x > 0; `round` picks the nearest, otherwise
// the smallest nice number >= x. Non-positive or non-finite x gives 1.
double nice_number(double x, bool round);

// The nice step following `step` in 1, 2, 5, 10, 20, ... (for thinning out overlapping labels).
double next_nice_step(double step);
// The nice step before `step` (0.5 before 1, 1 before 2, 2 before 5).
double prev_nice_step(double step);

// A usable axis range for data in [lo, hi]: widened by `pad` (fraction of the span) on each side,
// at least `min_span` wide (centred on the data), and never empty: a zero-width range around v
// becomes v +- 5 % of |v| (or -1..1 around 0). Non-finite bounds fall back to 0..1.
Range padded_range(double lo, double hi, double pad, double min_span = 0.0);

// About `target` ticks (>= 2) at nice numbers inside `r`: step = nice_number(span / (target - 1),
// round), Heckbert's nice-number step; the ticks stay inside the range (the range is not snapped
// out to ticks); never fewer than two.
Ticks nice_ticks(Range r, int target);

// Ticks at multiples of an explicit step (a 1, 2, 5 x 10^k value) inside `r`.
Ticks ticks_with_step(Range r, double step);

// The label of tick value v: as many decimals as the step needs, "-0" shown as "0".
std::string format_tick(double v, const Ticks &t);

} // namespace pfr::report
