// Nice-number ticks and tick labels for the plotting layer.
// SPDX-License-Identifier: MIT
#include "pfr/report/ticks.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace pfr::report {

double nice_number(double x, bool round) {
    if (!(x > 0.0) || !std::isfinite(x)) {
        return 1.0;
    }
    const double expv = std::floor(std::log10(x));
    const double p = std::pow(10.0, expv);
    const double f = x / p; // 1 <= f < 10 (up to rounding)
    double nf = 10.0;
    if (round) {
        nf = f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0;
    } else {
        nf = f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0;
    }
    return nf * p;
}

double next_nice_step(double step) {
    if (!(step > 0.0) || !std::isfinite(step)) {
        return 1.0;
    }
    const double expv = std::floor(std::log10(step) + 1e-9);
    const double p = std::pow(10.0, expv);
    const double f = step / p;
    if (f < 1.5) {
        return 2.0 * p;
    }
    if (f < 3.5) {
        return 5.0 * p;
    }
    return 10.0 * p;
}

double prev_nice_step(double step) {
    if (!(step > 0.0) || !std::isfinite(step)) {
        return 1.0;
    }
    const double expv = std::floor(std::log10(step) + 1e-9);
    const double p = std::pow(10.0, expv);
    const double f = step / p;
    if (f < 1.5) {
        return 0.5 * p;
    }
    if (f < 3.5) {
        return p;
    }
    return 2.0 * p;
}

Range padded_range(double lo, double hi, double pad, double min_span) {
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
        return {0.0, 1.0};
    }
    if (lo > hi) {
        std::swap(lo, hi);
    }
    // Near +-DBL_MAX, hi - lo overflows to inf (blank panels); nothing plotted needs more.
    lo = std::clamp(lo, -1e300, 1e300);
    hi = std::clamp(hi, -1e300, 1e300);
    const double mag = std::max(std::fabs(lo), std::fabs(hi));
    double span = hi - lo;
    if (span <= 1e-9 * mag || span <= 1e-300) {
        // Zero width (a constant series): show the value in the middle of a modest range.
        const double half = mag > 0.0 ? 0.05 * mag : 1.0;
        lo = 0.5 * (lo + hi) - half;
        hi = lo + 2.0 * half;
        span = hi - lo;
    } else {
        lo -= pad * span;
        hi += pad * span;
        span = hi - lo;
    }
    if (std::isfinite(min_span) && span < min_span) {
        const double c = 0.5 * (lo + hi);
        lo = c - 0.5 * min_span;
        hi = c + 0.5 * min_span;
    }
    return {lo, hi};
}

namespace {

int decimals_for(double step) {
    return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
}

} // namespace

Ticks ticks_with_step(Range r, double step) {
    Ticks t;
    if (!(step > 0.0) || !std::isfinite(step) || !std::isfinite(r.lo) || !std::isfinite(r.hi) ||
        !(r.hi >= r.lo)) {
        return t;
    }
    t.step = step;
    t.decimals = decimals_for(step);
    const double eps = 1e-9;
    const double k0 = std::ceil(r.lo / step - eps);
    const double k1 = std::floor(r.hi / step + eps);
    if (k1 - k0 > 1000.0) { // nonsense request; keep it bounded
        return t;
    }
    for (double k = k0; k <= k1; k += 1.0) {
        double v = k * step;
        if (std::fabs(v) < 1e-9 * step) {
            v = 0.0;
        }
        t.values.push_back(v);
    }
    const double mag = std::max(std::fabs(r.lo), std::fabs(r.hi));
    t.scientific = t.decimals > 6 || mag >= 1e6;
    if (t.scientific) {
        // Mantissa digits: enough to tell ticks apart at the largest magnitude.
        const int lead = static_cast<int>(std::floor(std::log10(std::max(mag, step))));
        t.decimals =
            std::clamp(lead - static_cast<int>(std::floor(std::log10(step) + 1e-9)), 0, 12);
    }
    return t;
}

Ticks nice_ticks(Range r, int target) {
    if (!std::isfinite(r.lo) || !std::isfinite(r.hi) || !(r.hi > r.lo)) {
        r = padded_range(r.lo, r.hi, 0.0);
    }
    target = std::max(target, 2);
    // Heckbert rounds the span up to a nice number first; that coarsens the step by up to 2x.
    // Rounding span / (target - 1) directly keeps the count near the target.
    double step = nice_number((r.hi - r.lo) / (target - 1), true);
    Ticks t = ticks_with_step(r, step);
    // A range just over a nice span can hold a single tick at the rounded step: refine.
    for (int i = 0; i < 4 && t.values.size() < 2; ++i) {
        step = prev_nice_step(step);
        t = ticks_with_step(r, step);
    }
    return t;
}

std::string format_tick(double v, const Ticks &t) {
    if (t.step > 0.0 && std::fabs(v) < 1e-6 * t.step) {
        v = 0.0;
    }
    // to_chars: independent of the C locale (a decimal comma would change the image).
    char buf[64];
    const auto res = std::to_chars(
        buf, buf + sizeof buf, v,
        t.scientific ? std::chars_format::scientific : std::chars_format::fixed, t.decimals);
    std::string s(buf, res.ptr);
    if (!s.empty() && s[0] == '-' && s.find_first_of("123456789") == std::string::npos) {
        s.erase(0, 1); // no "-0.00"
    }
    return s;
}

} // namespace pfr::report
