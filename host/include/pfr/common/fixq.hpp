// Host-side conversions between double and the firmware's fixed-point formats (fix.h).
// SPDX-License-Identifier: MIT
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

extern "C" {
#include "fix.h"
}

namespace pfr::fixq {

// Nearest q16 (Q15.16) to x, ties away from zero (std::round), saturated to the q16 range; NaN
// gives 0. Without libm: the plant converts six readings per SIL tick, and std::round was an
// eighth of the tick (callgrind). y - trunc(y) is y's fractional part, exactly representable, so
// the subtraction is exact and the tie test is exact; tests/perf/fixq_identity_test.cpp checks
// it against std::round. The range test first: the common case takes one branch.
inline q16_t from_double(double x) {
    const double y = x * 65536.0;
    // Every y in this open range rounds (ties away) into int32 without saturation; both bounds
    // are exact doubles. Out of it (or NaN: both compares are false) the rare path below.
    if (y < 2147483647.5 && y > -2147483648.5) {
        const auto t = static_cast<int64_t>(y); // truncates
        const double f = y - static_cast<double>(t);
        return static_cast<q16_t>(t + (f >= 0.5 ? 1 : 0) - (f <= -0.5 ? 1 : 0));
    }
    if (std::isnan(x)) {
        return 0;
    }
    return y > 0.0 ? std::numeric_limits<int32_t>::max() : std::numeric_limits<int32_t>::min();
}

inline double to_double(q16_t q) {
    return static_cast<double>(q) / 65536.0;
}

// True when x is representable in q16 without saturation.
inline bool fits(double x) {
    return std::isfinite(x) && std::fabs(x) < 32767.0;
}

} // namespace pfr::fixq
