// Piecewise-constant disturbance torque tables.
// SPDX-License-Identifier: MIT
#include "pfr/plant/disturbance.hpp"

#include <algorithm>
#include <iterator>

namespace pfr::plant {

PiecewiseConstant::PiecewiseConstant(std::vector<std::pair<double, double>> breakpoints)
    : bp_(std::move(breakpoints)) {
    std::stable_sort(bp_.begin(), bp_.end(),
                     [](const auto &a, const auto &b) { return a.first < b.first; });
}

double PiecewiseConstant::operator()(double t) const {
    // Last breakpoint with t_k <= t; upper_bound keeps the later of equal times.
    const auto it = std::upper_bound(bp_.begin(), bp_.end(), t,
                                     [](double x, const auto &p) { return x < p.first; });
    return it == bp_.begin() ? 0.0 : std::prev(it)->second;
}

PiecewiseConstant torque_pulse(double t_on, double t_off, double torque_oz_in) {
    return PiecewiseConstant({{t_on, torque_oz_in}, {t_off, 0.0}});
}

} // namespace pfr::plant
