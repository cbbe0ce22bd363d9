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

// Nearest q16 (Q15.16) to x, saturated to the q16 range; NaN gives 0.
inline q16_t from_double(double x) {
    if (std::isnan(x)) {
        return 0;
    }
    const double r = std::round(x * 65536.0);
    if (r >= static_cast<double>(std::numeric_limits<int32_t>::max())) {
        return std::numeric_limits<int32_t>::max();
    }
    if (r <= static_cast<double>(std::numeric_limits<int32_t>::min())) {
        return std::numeric_limits<int32_t>::min();
    }
    return static_cast<q16_t>(r);
}

inline double to_double(q16_t q) { return static_cast<double>(q) / 65536.0; }

// True when x is representable in q16 without saturation.
inline bool fits(double x) { return std::isfinite(x) && std::fabs(x) < 32767.0; }

} // namespace pfr::fixq
