// Plant motor physics vs closed forms: steady speed, L/R, linear step response, energy balance.
// SPDX-License-Identifier: MIT
#include "linear_motor.hpp"
#include "pfr/plant/cartesian.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pfr::plant {
namespace {

// Runs n steps of dt from `s` with constant volts, starting at time 0.
void run(const CartesianModel &m, CartesianState &s, const Eigen::Vector3d &v, double dt, long n,
         int substeps = 1) {
    for (long k = 0; k < n; ++k) {
        ASSERT_EQ(step(m, s, v, dt, static_cast<double>(k) * dt, substeps), StepStatus::kOk);
    }
}

TEST(PlantMotor, SteadyStateSpeedIsAnalytic) {
    // GIVEN the default arm at rest and a constant 10 V on every joint (tick 50 us)
    const CartesianModel m;
    CartesianState s;
    const Eigen::Vector3d v(10.0, 10.0, 10.0);
    // WHEN 5 s pass (> 27 mechanical time constants on the slowest joint, X: 0.183 s), in 250 us
    // steps: the RK4 map of a stable linear system has exactly the ODE's fixed point, so the
    // steady state does not depend on h (250 us keeps h R/L = 2.3 inside RK4's stability range)
    run(m, s, v, 250e-6, 20000);
    // THEN w = Kt V / (R Bm + Kt Kv) and i = (V - Kv w) / R, to 1e-6 relative
    for (int j = 0; j < kNumJoints; ++j) {
        const DcMotorParams &p = m.motor(j);
        const double w = p.kt * 10.0 / (p.r * p.bm + p.kt * p.kv);
        EXPECT_NEAR(s.omega(j), w, 1e-6 * w) << "joint " << j;
        EXPECT_NEAR(s.omega(j), steady_state_speed(p, 10.0), 1e-6 * w);
        const double i = (10.0 - p.kv * w) / p.r;
        EXPECT_NEAR(s.current(j), i, 1e-6 * i) << "joint " << j;
    }
    EXPECT_TRUE(s.volts.isApprox(v));
}

TEST(PlantMotor, LockedRotorCurrentTimeConstantIsLOverR) {
    // GIVEN a locked rotor (motor inertia 1e12, so w stays ~0) and a 10 V step
    CartesianOptions o;
    for (auto &p : o.motors) {
        p.j = 1e12;
    }
    const CartesianModel m(o);
    const DcMotorParams &p = m.motor(0);
    const double tau = electrical_time_constant(p);
    const double i_inf = 10.0 / p.r;
    CartesianState s;
    // WHEN it is integrated for 5 tau at dt = tau/100, fitting -ln(1 - i/i_inf) = t/tau
    const double dt = tau / 100.0;
    double sxy = 0.0, sxx = 0.0;
    for (int k = 1; k <= 500; ++k) {
        ASSERT_EQ(step(m, s, Eigen::Vector3d::Constant(10.0), dt, (k - 1) * dt), StepStatus::kOk);
        const double t = k * dt;
        const double y = -std::log1p(-s.current(0) / i_inf);
        sxy += t * y;
        sxx += t * t;
        if (k == 100) {
            // THEN i(tau) = (1 - 1/e) V/R to 1e-6 relative
            EXPECT_NEAR(s.current(0), (1.0 - std::exp(-1.0)) * i_inf, 1e-6 * i_inf);
        }
    }
    // AND the least-squares time constant (line through 0) is L/R = 109.9 us to 1e-6 relative
    const double tau_fit = sxx / sxy;
    std::printf("locked rotor: L/R = %.6e s, fitted %.6e s\n", tau, tau_fit);
    EXPECT_NEAR(tau_fit, tau, 1e-6 * tau);
}

TEST(PlantMotor, EarlyCurrentResponseHasTimeConstantLOverR) {
    // GIVEN the real arm (free rotor) and a 10 V step
    const CartesianModel m;
    CartesianState s;
    const double tau = electrical_time_constant(m.motor(0));
    // WHEN it runs at the 50 us tick with 10 sub-steps, finding when each i reaches 63.2 % of V/R
    const double dt = kDefaultTickS;
    Eigen::Vector3d t63 = Eigen::Vector3d::Constant(-1.0);
    Eigen::Vector3d prev = Eigen::Vector3d::Zero();
    for (int k = 1; k <= 40; ++k) {
        ASSERT_EQ(step(m, s, Eigen::Vector3d::Constant(10.0), dt, (k - 1) * dt, 10),
                  StepStatus::kOk);
        for (int j = 0; j < kNumJoints; ++j) {
            const double target = (1.0 - std::exp(-1.0)) * 10.0 / m.motor(j).r;
            if (t63(j) < 0.0 && s.current(j) >= target) {
                // linear interpolation inside the tick
                t63(j) = (k - 1) * dt + dt * (target - prev(j)) / (s.current(j) - prev(j));
            }
        }
        prev = s.current;
    }
    // THEN it is L/R within 3 %: back-EMF (Kv w ~ 0.3 % of V after 0.1 ms on X, 2 % on Y, the
    // lightest joint) slows the rise a little, and the interpolation adds < 1 %
    for (int j = 0; j < kNumJoints; ++j) {
        std::printf("joint %d: 63.2%% rise at %.4e s, L/R = %.4e s\n", j, t63(j), tau);
        EXPECT_NEAR(t63(j), tau, 0.03 * tau) << "joint " << j;
        EXPECT_GE(t63(j), tau * 0.995) << "back-EMF can only slow the rise";
    }
}

TEST(PlantMotor, StepResponseMatchesLinearThirdOrderModel) {
    // GIVEN the default arm at rest and a 20 V step on every joint, at the 50 us tick, 1 sub-step
    // (the listing's DELT = 0.00005 with fixed-step RK, METHOD RKSFX)
    const CartesianModel m;
    CartesianState s;
    const double v = 20.0;
    const long n = 1000; // 50 ms
    // Per joint: max |error| / peak |reference| over the window, and the pointwise relative error
    // of theta and omega once the armature transient is over (t >= 1 ms = 9 L/R).
    Eigen::Array3d e_th = Eigen::Array3d::Zero(), e_w = e_th, e_i = e_th;
    Eigen::Array3d pk_th = e_th, pk_w = e_th, pk_i = e_th, rel_late = e_th;
    // WHEN it is compared every tick with the closed form of eqn 3.1 (with Bm)
    for (long k = 1; k <= n; ++k) {
        ASSERT_EQ(step(m, s, Eigen::Vector3d::Constant(v), kDefaultTickS,
                       static_cast<double>(k - 1) * kDefaultTickS),
                  StepStatus::kOk);
        const double t = static_cast<double>(k) * kDefaultTickS;
        for (int j = 0; j < kNumJoints; ++j) {
            const test::LinearStepResponse ref(m.motor(j), m.j_tot()(j), v);
            e_th(j) = std::max(e_th(j), std::abs(s.theta(j) - ref.theta(t)));
            e_w(j) = std::max(e_w(j), std::abs(s.omega(j) - ref.omega(t)));
            e_i(j) = std::max(e_i(j), std::abs(s.current(j) - ref.current(t)));
            pk_th(j) = std::max(pk_th(j), std::abs(ref.theta(t)));
            pk_w(j) = std::max(pk_w(j), std::abs(ref.omega(t)));
            pk_i(j) = std::max(pk_i(j), std::abs(ref.current(t)));
            if (t >= 1e-3) {
                rel_late(j) = std::max({rel_late(j), std::abs(s.theta(j) / ref.theta(t) - 1.0),
                                        std::abs(s.omega(j) / ref.omega(t) - 1.0)});
            }
        }
    }
    e_th /= pk_th;
    e_w /= pk_w;
    e_i /= pk_i;
    for (int j = 0; j < kNumJoints; ++j) {
        std::printf("joint %d over 50 ms, error/peak: theta %.2e, omega %.2e, current %.2e; "
                    "pointwise after 1 ms %.2e\n",
                    j, e_th(j), e_w(j), e_i(j), rel_late(j));
        // THEN the current agrees to 2.5e-4 of its peak: RK4 at h/(L/R) = 0.455 leaves ~1.9e-4
        // of V/R in the first ticks ((h R/L)^5/120 per step); theta and omega, which integrate
        // that transient, agree to 1e-7 and 1e-5 of their peaks, and to 1e-6 pointwise once the
        // armature transient has passed (t >= 1 ms)
        EXPECT_LT(e_i(j), 2.5e-4) << "joint " << j;
        EXPECT_LT(e_th(j), 1e-7) << "joint " << j;
        EXPECT_LT(e_w(j), 1e-5) << "joint " << j;
        EXPECT_LT(rel_late(j), 1e-6) << "joint " << j;
    }
}

// Energies in joules over [0, T] for one joint, by composite Simpson on the sub-step samples.
struct Energies {
    double in = 0, resistive = 0, emf = 0, converted = 0, friction = 0, inductor = 0, kinetic = 0;
};

Energies energy_run(const CartesianModel &m, int joint, double v, double h, long n) {
    // Power in W: electrical V i, R i^2, Kv w i; mechanical Kt i w, Bm w^2 (oz-in/s -> W).
    const DcMotorParams &p = m.motor(joint);
    auto powers = [&](const CartesianState &s, double out[5]) {
        const double i = s.current(joint), w = s.omega(joint);
        out[0] = v * i;
        out[1] = p.r * i * i;
        out[2] = p.kv * w * i;
        out[3] = p.kt * i * w * kNmPerOzIn;
        out[4] = p.bm * w * w * kNmPerOzIn;
    };
    CartesianState s;
    double sum[5] = {0, 0, 0, 0, 0};
    double pw[5];
    powers(s, pw);
    for (int q = 0; q < 5; ++q) {
        sum[q] += pw[q];
    }
    for (long k = 1; k <= n; ++k) {
        EXPECT_EQ(step(m, s, Eigen::Vector3d::Constant(v), h, static_cast<double>(k - 1) * h),
                  StepStatus::kOk);
        powers(s, pw);
        const double wgt = (k == n) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
        for (int q = 0; q < 5; ++q) {
            sum[q] += wgt * pw[q];
        }
    }
    Energies e;
    e.in = sum[0] * h / 3.0;
    e.resistive = sum[1] * h / 3.0;
    e.emf = sum[2] * h / 3.0;
    e.converted = sum[3] * h / 3.0;
    e.friction = sum[4] * h / 3.0;
    e.inductor = 0.5 * p.l * s.current(joint) * s.current(joint);
    e.kinetic = 0.5 * m.j_tot()(joint) * s.omega(joint) * s.omega(joint) * kNmPerOzIn;
    return e;
}

TEST(PlantMotor, EnergyBookkeeping) {
    // GIVEN each joint from rest under a 20 V step for 50 ms, h = 10 us (5000 steps, Simpson)
    // Units: electrical side in V*A*s = J; mechanical side in oz-in, converted with
    // 1 oz-in = 0.00706155 N m (J/rad), inertia oz-in-s^2 -> kg m^2 by the same factor.
    const CartesianModel m;
    for (int j = 0; j < kNumJoints; ++j) {
        const Energies e = energy_run(m, j, 20.0, 10e-6, 5000);
        std::printf("joint %d: in %.6f J = R %.6f + L %.3e + emf %.6f;  converted %.6f = "
                    "friction %.6f + kinetic %.6f; residuals %.1e %.1e\n",
                    j, e.in, e.resistive, e.inductor, e.emf, e.converted, e.friction, e.kinetic,
                    (e.in - e.resistive - e.inductor - e.emf) / e.in,
                    (e.converted - e.friction - e.kinetic) / e.converted);
        // THEN the electrical side closes to 1e-6 of the input: in = R loss + L energy + emf work
        EXPECT_NEAR(e.in, e.resistive + e.inductor + e.emf, 1e-6 * e.in) << "joint " << j;
        // AND the mechanical side closes to 1e-6: Kt i w = friction + kinetic energy change
        EXPECT_NEAR(e.converted, e.friction + e.kinetic, 1e-6 * e.converted) << "joint " << j;
        // AND the whole balance in = R + L + friction + kinetic closes to within the Table 3.1
        // motor's own conversion surplus (Kt = 0.101686 N m/A vs Kv = 0.1012 V s/rad: the shaft
        // gets 0.48 % more than the back-EMF absorbs), i.e. to (Kt' / Kv - 1) * emf work + 1e-6
        const double surplus = (m.motor(j).kt * kNmPerOzIn / m.motor(j).kv - 1.0) * e.emf;
        const double out = e.resistive + e.inductor + e.friction + e.kinetic;
        EXPECT_NEAR(e.in + surplus, out, 1e-6 * e.in) << "joint " << j;
        EXPECT_GT(surplus, 0.0);
        EXPECT_LT(std::abs(e.in - out), 0.005 * e.in) << "joint " << j;
    }
}

TEST(PlantMotor, EnergyBalanceClosesForAnIdealMotor) {
    // GIVEN a motor with Kv = Kt in SI (14.4 oz-in/A = 0.101686 V s/rad): an ideal converter
    CartesianOptions o;
    for (auto &p : o.motors) {
        p.kv = p.kt * kNmPerOzIn;
    }
    const CartesianModel m(o);
    // WHEN X runs under 20 V for 50 ms
    const Energies e = energy_run(m, kJointX, 20.0, 10e-6, 5000);
    // THEN energy in = resistive + inductive + friction + kinetic, to 1e-6 relative
    EXPECT_NEAR(e.in, e.resistive + e.inductor + e.friction + e.kinetic, 1e-6 * e.in);
}

} // namespace
} // namespace pfr::plant
