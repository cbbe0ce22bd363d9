// Closed-form step response of the linear third-order DC motor (eqn 3.1 with Bm), for the tests.
// SPDX-License-Identifier: MIT
#pragma once

#include <cmath>

#include "pfr/plant/dc_motor.hpp"

namespace pfr::plant::test {

// Motor at rest, terminal voltage V applied at t = 0, no load torque:
//   Theta(s)/V(s) = Kt / (s [(L s + R)(J s + Bm) + Kt Kv])
// (eqn 3.1 writes the same plant with Bm = 0 and the two poles factored apart). The quadratic
// L J s^2 + (R J + L Bm) s + (R Bm + Kt Kv) has two real negative roots p1 (electrical, ~ -R/L)
// and p2 (mechanical); partial fractions give theta, omega and i in closed form.
struct LinearStepResponse {
    DcMotorParams p;
    double j_tot; // oz-in-s^2/rad
    double v;     // V
    double p1, p2;

    LinearStepResponse(const DcMotorParams &params, double jtot, double volts)
        : p(params), j_tot(jtot), v(volts) {
        const double a = p.l * j_tot;
        const double b = p.r * j_tot + p.l * p.bm;
        const double c = p.r * p.bm + p.kt * p.kv;
        const double disc = std::sqrt(b * b - 4.0 * a * c);
        p1 = (-b - disc) / (2.0 * a);
        p2 = (2.0 * c) / (-b - disc); // = (-b + disc) / 2a without the cancellation
    }

    double lj() const { return p.l * j_tot; }

    double omega(double t) const {
        return p.kt * v / lj() *
               (1.0 / (p1 * p2) + std::exp(p1 * t) / (p1 * (p1 - p2)) +
                std::exp(p2 * t) / (p2 * (p2 - p1)));
    }
    double theta(double t) const {
        return p.kt * v / lj() *
               (t / (p1 * p2) + std::expm1(p1 * t) / (p1 * p1 * (p1 - p2)) +
                std::expm1(p2 * t) / (p2 * p2 * (p2 - p1)));
    }
    double current(double t) const {
        return v / lj() *
               (p.bm / (p1 * p2) + (j_tot * p1 + p.bm) * std::exp(p1 * t) / (p1 * (p1 - p2)) +
                (j_tot * p2 + p.bm) * std::exp(p2 * t) / (p2 * (p2 - p1)));
    }
};

} // namespace pfr::plant::test
