// External disturbance (load) torque profiles for a plant joint: functions of time, oz-in.
// SPDX-License-Identifier: MIT
#pragma once

#include <functional>
#include <utility>
#include <vector>

namespace pfr::plant {

// A load torque as a function of simulated time: t (s) -> TL (oz-in). Positive opposes positive
// motor motion, the sign of TL in MTE = MT - Bm CR' - TL (eqn 3.22). An empty function means none.
// The integrator calls it at the RK4 stage times (t, t + h/2, t + h of every sub-step), so it must
// be cheap, deterministic and must not allocate.
using TorqueProfile = std::function<double(double)>;

// Piecewise-constant torque table: value_k holds from t_k (inclusive) until the next breakpoint;
// before the first breakpoint the torque is 0. Breakpoints must be sorted by time (the constructor
// sorts them, stable for equal times, the later one winning). RK4 samples a profile at each
// sub-step's t, t + h/2 and t + h, so the sub-step that contains a jump, or ends exactly on it,
// mixes old and new torque (first order there: |dw| <= h |jump| / J on that sub-step); use
// sub-steps to shrink it.
class PiecewiseConstant {
  public:
    PiecewiseConstant() = default;
    // (t_s, torque_oz_in) pairs.
    explicit PiecewiseConstant(std::vector<std::pair<double, double>> breakpoints);

    double operator()(double t) const;

    const std::vector<std::pair<double, double>> &breakpoints() const { return bp_; }

  private:
    std::vector<std::pair<double, double>> bp_;
};

// A constant torque starting at t_on (s) and ending at t_off (s, exclusive): a single pulse.
PiecewiseConstant torque_pulse(double t_on, double t_off, double torque_oz_in);

} // namespace pfr::plant
