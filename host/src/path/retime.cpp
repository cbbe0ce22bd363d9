// Corner slow-down for the velocity method (see retime.hpp).
// SPDX-License-Identifier: MIT
#include "pfr/path/retime.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace pfr::path {
namespace {

struct Move {
    size_t index; // into points
    Point3 v;     // velocity at the nominal interval (speed factor 1), units/s
};

// The moving waypoints in order, with their nominal velocities. Repeats are left out: the
// firmware completes them at once, so the moves on either side follow each other directly.
std::vector<Move> moves(const Point3 &start, const std::vector<Point3> &points, double h) {
    std::vector<Move> m;
    Point3 prev = start;
    for (size_t i = 0; i < points.size(); i++) {
        const Point3 &p = points[i];
        if (p != prev) {
            m.push_back({i, {(p[0] - prev[0]) / h, (p[1] - prev[1]) / h, (p[2] - prev[2]) / h}});
        }
        prev = p;
    }
    return m;
}

// Largest speed factor b in [0, cap] with |b * w - a * u| <= dv on every axis, given a; -1 when
// none (the step a * u alone is too big to undo at any b >= 0). Each axis bounds b to an
// interval; the intersection is taken.
double largest_next(double a, const Point3 &u, const Point3 &w, double dv, double cap) {
    double lo = 0.0;
    double hi = cap;
    for (size_t k = 0; k < 3; k++) {
        const double x = a * u[k];
        if (w[k] == 0.0) {
            if (std::abs(x) > dv) {
                return -1.0;
            }
            continue;
        }
        double l = (x - dv) / w[k];
        double r = (x + dv) / w[k];
        if (l > r) {
            std::swap(l, r);
        }
        lo = std::max(lo, l);
        hi = std::min(hi, r);
    }
    return lo <= hi ? hi : -1.0;
}

// When neither factor alone can be lowered to meet the step between two moves (a reversal on
// some axis with both too fast), both are scaled by the same t < 1: the step scales with t, and
// at t = 0 it is 0, so t = max_dv / step meets it. Returns true when they changed.
bool scale_pair(double &a, const Point3 &u, double &b, const Point3 &w, double dv) {
    double step = 0.0;
    for (size_t k = 0; k < 3; k++) {
        step = std::max(step, std::abs(b * w[k] - a * u[k]));
    }
    if (step <= dv) {
        return false;
    }
    const double t = dv / step;
    a *= t;
    b *= t;
    return true;
}

} // namespace

std::vector<double> corner_times(const Point3 &start, const std::vector<Point3> &points,
                                 double interval_s, double max_dv) {
    if (!std::isfinite(interval_s) || interval_s <= 0.0) {
        throw std::invalid_argument("corner_times: the interval must be finite and > 0");
    }
    if (!std::isfinite(max_dv) || max_dv <= 0.0) {
        throw std::invalid_argument("corner_times: max_dv must be finite and > 0");
    }
    for (size_t i = 0; i < points.size(); i++) {
        for (double c : points[i]) {
            if (!std::isfinite(c)) {
                throw std::invalid_argument("corner_times: waypoint " + std::to_string(i + 1) +
                                            " is not finite");
            }
        }
    }
    const std::vector<Move> m = moves(start, points, interval_s);
    std::vector<double> times(points.size(), interval_s);
    if (m.empty()) {
        return times;
    }
    // Speed factor s[i] of each move (its time is interval / s[i]); 0 < s <= 1. Rest before
    // the first and after the last: a zero velocity there (index -1 and n).
    const size_t n = m.size();
    std::vector<double> s(n, 1.0);
    const Point3 zero{0.0, 0.0, 0.0};
    // Alternate forward (acceleration: s[i] lowered to meet s[i-1]) and backward (deceleration:
    // s[i] lowered to meet s[i+1]) passes until nothing changes. A step can need the other
    // factor lowered (s[i] cannot be brought close enough to a too fast neighbour): then both
    // are scaled down together (scale_pair). Every change only lowers, and all factors at 0
    // meet every step, so the passes converge to a schedule that meets them all (a greedy one:
    // as fast as these passes find, not proven the fastest); a bound on the passes keeps a
    // pathological input from looping, and the result is checked below.
    for (int pass = 0; pass < 1000; pass++) {
        bool changed = false;
        for (size_t i = 0; i < n; i++) { // forward: from rest, or from the move before
            const double a = i == 0 ? 0.0 : s[i - 1];
            const Point3 &u = i == 0 ? zero : m[i - 1].v;
            const double b = largest_next(a, u, m[i].v, max_dv, s[i]);
            if (b >= 0.0) {
                if (b < s[i]) {
                    s[i] = b;
                    changed = true;
                }
            } else if (i > 0) {
                changed |= scale_pair(s[i - 1], m[i - 1].v, s[i], m[i].v, max_dv);
            }
        }
        for (size_t r = n; r-- > 0;) { // backward: to rest, or to the move after
            const double a = r + 1 == n ? 0.0 : s[r + 1];
            const Point3 &u = r + 1 == n ? zero : m[r + 1].v;
            const double b = largest_next(a, u, m[r].v, max_dv, s[r]);
            if (b >= 0.0) {
                if (b < s[r]) {
                    s[r] = b;
                    changed = true;
                }
            } else if (r + 1 < n) {
                changed |= scale_pair(s[r], m[r].v, s[r + 1], m[r + 1].v, max_dv);
            }
        }
        if (!changed) {
            break;
        }
    }
    for (size_t i = 0; i < n; i++) {
        times[m[i].index] = interval_s / s[i];
    }
    const double worst = max_velocity_step(start, points, times);
    if (!(worst <= max_dv * (1.0 + 1e-9))) {
        throw std::logic_error("corner_times: no schedule met the velocity step (" +
                               std::to_string(worst) + " > " + std::to_string(max_dv) + ")");
    }
    return times;
}

double max_velocity_step(const Point3 &start, const std::vector<Point3> &points,
                         const std::vector<double> &times_s) {
    if (times_s.size() != points.size()) {
        throw std::invalid_argument("max_velocity_step: one time per waypoint");
    }
    double worst = 0.0;
    Point3 prev = start;
    Point3 vel{0.0, 0.0, 0.0};
    for (size_t i = 0; i < points.size(); i++) {
        const Point3 &p = points[i];
        if (p == prev) {
            continue;
        }
        Point3 v{};
        for (size_t k = 0; k < 3; k++) {
            v[k] = (p[k] - prev[k]) / times_s[i];
            worst = std::max(worst, std::abs(v[k] - vel[k]));
        }
        vel = v;
        prev = p;
    }
    for (double c : vel) {
        worst = std::max(worst, std::abs(c));
    }
    return worst;
}

} // namespace pfr::path
