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
// it against std::round.
inline q16_t from_double(double x) {
    if (std::isnan(x)) {
        return 0;
    }
    const double y = x * 65536.0;
    if (y >= 2147483648.0) {
        return std::numeric_limits<int32_t>::max();
    }
    if (y <= -2147483649.0) {
        return std::numeric_limits<int32_t>::min();
    }
    const auto t = static_cast<int64_t>(y); // truncates; |y| < 2^31 + 1
    const double f = y - static_cast<double>(t);
    const int64_t r = t + (f >= 0.5 ? 1 : 0) - (f <= -0.5 ? 1 : 0);
    if (r > std::numeric_limits<int32_t>::max()) {
        return std::numeric_limits<int32_t>::max();
    }
    if (r < std::numeric_limits<int32_t>::min()) {
        return std::numeric_limits<int32_t>::min();
    }
    return static_cast<q16_t>(r);
}

inline double to_double(q16_t q) {
    return static_cast<double>(q) / 65536.0;
}

// True when x is representable in q16 without saturation.
inline bool fits(double x) {
    return std::isfinite(x) && std::fabs(x) < 32767.0;
}

} // namespace pfr::fixq
