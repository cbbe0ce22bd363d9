// Load torques on the plant: gravity on Z and disturbance profiles, sign and magnitude.
// SPDX-License-Identifier: MIT
#include "pfr/plant/cartesian.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pfr::plant {
namespace {

// Runs from t0 to t1 (s) in steps of dt with constant volts.
void run(const CartesianModel &m, CartesianState &s, const Eigen::Vector3d &v, double t0, double t1,
         double dt = kDefaultTickS) {
    const long n = std::lround((t1 - t0) / dt);
    for (long k = 0; k < n; ++k) {
        ASSERT_EQ(step(m, s, v, dt, t0 + static_cast<double>(k) * dt), StepStatus::kOk);
    }
}

// Long settling runs use 250 us steps: the steady state of RK4 on a stable linear system is the
// ODE's own, whatever h, and h R/L = 2.3 is inside RK4's stability interval (2.78).
constexpr double kCoarse = 250e-6;

CartesianModel gravity_model() {
    CartesianOptions o;
    o.gravity_on_z = true;
    return CartesianModel(o);
}

TEST(PlantGravity, TorqueIsZMassTimesGTimesRo) {
    // GIVEN gravity on with the default reading of the thesis' mass unit (ozf-s^2/in)
    const CartesianModel m = gravity_model();
    // THEN TL_Z = TM3 * 386.4 in/s^2 * RO = 0.268 * 386.4 * 0.5 = 51.78 oz-in; X and Y get none
    EXPECT_NEAR(m.gravity_torque()(kJointZ), 0.268 * 386.4 * 0.5, 1e-12);
    EXPECT_EQ(m.gravity_torque()(kJointX), 0.0);
    EXPECT_EQ(m.gravity_torque()(kJointY), 0.0);

    // AND the literal "ounce weight" reading gives 0.268 ozf * 0.5 in = 0.134 oz-in
    CartesianOptions o;
    o.gravity_on_z = true;
    o.mass_unit = MassUnit::kOunceWeight;
    EXPECT_NEAR(CartesianModel(o).gravity_torque()(kJointZ), 0.134, 1e-15);
    // AND an explicit moving mass (e.g. Chapter II's m3 = 0.041) and payload are honoured
    CartesianOptions o2;
    o2.gravity_on_z = true;
    o2.z_moving_mass = 0.041;
    EXPECT_NEAR(CartesianModel(o2).gravity_torque()(kJointZ), 0.041 * 386.4 * 0.5, 1e-12);
    CartesianOptions o3;
    o3.gravity_on_z = true;
    o3.load = 0.1;
    EXPECT_NEAR(CartesianModel(o3).gravity_torque()(kJointZ), 0.368 * 386.4 * 0.5, 1e-12);
}

TEST(PlantGravity, UnpoweredZFallsAtTheAnalyticRate) {
    // GIVEN gravity on, all joints at rest, 0 V
    const CartesianModel m = gravity_model();
    const double tl = m.gravity_torque()(kJointZ);
    const double jz = m.j_tot()(kJointZ);
    CartesianState s;
    // WHEN one tick passes
    ASSERT_EQ(step(m, s, Eigen::Vector3d::Zero(), kDefaultTickS, 0.0), StepStatus::kOk);
    // THEN Z accelerates downward (negative) at TL/JTOT: w = -TL/J * dt to 1e-3 (the induced
    // current barely starts in one tick), and X, Y do not move at all
    EXPECT_NEAR(s.omega(kJointZ), -tl / jz * kDefaultTickS, 1e-3 * tl / jz * kDefaultTickS);
    EXPECT_LT(s.theta(kJointZ), 0.0);
    EXPECT_EQ(s.omega(kJointX), 0.0);
    EXPECT_EQ(s.omega(kJointY), 0.0);
    EXPECT_EQ(s.load_torque(kJointZ), tl);
    // WHEN 3 s pass (30 mechanical time constants of Z)
    run(m, s, Eigen::Vector3d::Zero(), kDefaultTickS, 0.05);
    run(m, s, Eigen::Vector3d::Zero(), 0.05, 3.0, kCoarse);
    // THEN it falls at the terminal speed -R TL / (R Bm + Kt Kv) (back-EMF braking), 1e-6 rel.
    const double w_inf = steady_state_speed(m.motor(kJointZ), 0.0, tl);
    std::printf("Z terminal fall speed %.6f rad/s = %.6f in/s (analytic %.6f rad/s)\n",
                s.omega(kJointZ), s.omega(kJointZ) * m.ro(), w_inf);
    EXPECT_LT(w_inf, 0.0);
    EXPECT_NEAR(s.omega(kJointZ), w_inf, 1e-6 * std::abs(w_inf));
    EXPECT_EQ(s.theta(kJointX), 0.0);
}

TEST(PlantGravity, HoldingVoltageStopsTheSag) {
    // GIVEN gravity on and Z driven with the holding voltage V = R TL / Kt
    const CartesianModel m = gravity_model();
    const DcMotorParams &p = m.motor(kJointZ);
    const double tl = m.gravity_torque()(kJointZ);
    const double v_hold = p.r * tl / p.kt;
    CartesianState s;
    // WHEN 3 s pass from rest (the armature transient at the 50 us tick, then coarse steps)
    run(m, s, Eigen::Vector3d(0.0, 0.0, v_hold), 0.0, 0.05);
    run(m, s, Eigen::Vector3d(0.0, 0.0, v_hold), 0.05, 3.0, kCoarse);
    // THEN Z comes to rest (|w| < 1e-9 rad/s) with current TL/Kt, after a downward sag of
    // -L TL / (R Bm + Kt Kv) (final value of Theta(s) = -L TL / (s D(s)): the current needs L/R
    // to build up, and nothing restores position in open loop), to 1e-6 relative
    const double sag = -p.l * tl / (p.r * p.bm + p.kt * p.kv);
    std::printf("holding %.4f V, %.4f A; sag %.6e rad (analytic %.6e)\n", v_hold,
                s.current(kJointZ), s.theta(kJointZ), sag);
    EXPECT_NEAR(s.omega(kJointZ), 0.0, 1e-9);
    EXPECT_NEAR(s.current(kJointZ), tl / p.kt, 1e-9);
    EXPECT_NEAR(s.theta(kJointZ), sag, 1e-6 * std::abs(sag));
}

TEST(PlantGravity, OffByDefault) {
    // GIVEN the default model WHEN 0.1 s passes at 0 V THEN nothing moves
    const CartesianModel m;
    CartesianState s;
    run(m, s, Eigen::Vector3d::Zero(), 0.0, 0.1);
    EXPECT_TRUE(s.theta.isZero(0.0));
    EXPECT_TRUE(s.omega.isZero(0.0));
}

TEST(PlantDisturbance, PiecewiseTableShiftsSteadySpeed) {
    // GIVEN +20 oz-in on Y from t = 0.5 s (table), 10 V on every joint
    CartesianOptions o;
    o.disturbance[kJointY] = PiecewiseConstant({{0.5, 20.0}});
    const CartesianModel m(o);
    const CartesianModel m0;
    CartesianState s, s0;
    const Eigen::Vector3d v = Eigen::Vector3d::Constant(10.0);
    const DcMotorParams &p = m.motor(kJointY);
    // WHEN 0.45 s pass (14 mechanical time constants of Y, 0.0325 s)
    run(m, s, v, 0.0, 0.45, kCoarse);
    run(m0, s0, v, 0.0, 0.45, kCoarse);
    // THEN Y runs at the unloaded speed, identical to a model without the profile
    EXPECT_NEAR(s.omega(kJointY), steady_state_speed(p, 10.0), 1e-5 * s.omega(kJointY));
    EXPECT_EQ(s.omega(kJointY), s0.omega(kJointY));
    // WHEN another 0.55 s pass (the load switches on at 0.5 s)
    run(m, s, v, 0.45, 1.0, kCoarse);
    run(m0, s0, v, 0.45, 1.0, kCoarse);
    // THEN Y slows (positive TL opposes positive motion) by R*20/(R Bm + Kt Kv) = 12.2 rad/s
    const double w_loaded = steady_state_speed(p, 10.0, 20.0);
    std::printf("Y: unloaded %.4f rad/s, loaded %.4f rad/s (analytic %.4f)\n", s0.omega(kJointY),
                s.omega(kJointY), w_loaded);
    EXPECT_LT(s.omega(kJointY), s0.omega(kJointY));
    EXPECT_NEAR(s.omega(kJointY), w_loaded, 1e-5 * w_loaded);
    EXPECT_EQ(s.load_torque(kJointY), 20.0);
    // AND X, Z are untouched, bit for bit
    EXPECT_EQ(s.theta(kJointX), s0.theta(kJointX));
    EXPECT_EQ(s.theta(kJointZ), s0.theta(kJointZ));
}

TEST(PlantDisturbance, PulseTableIsZeroOutside) {
    const PiecewiseConstant pulse = torque_pulse(0.01, 0.02, -3.0);
    EXPECT_EQ(pulse(0.0), 0.0);
    EXPECT_EQ(pulse(0.00999), 0.0);
    EXPECT_EQ(pulse(0.01), -3.0);
    EXPECT_EQ(pulse(0.0199), -3.0);
    EXPECT_EQ(pulse(0.02), 0.0);
    EXPECT_EQ(pulse(1.0), 0.0);
}

TEST(PlantDisturbance, TlInputEqualsConstantProfile) {
    // GIVEN the same constant 7 oz-in once as a profile and once as the step's TL input
    CartesianOptions o;
    o.disturbance[kJointX] = [](double) { return 7.0; };
    const CartesianModel md(o);
    const CartesianModel m;
    CartesianState a, b;
    const Eigen::Vector3d v(30.0, 0.0, 0.0);
    // WHEN both run for 0.1 s
    for (int k = 0; k < 2000; ++k) {
        ASSERT_EQ(step(md, a, v, kDefaultTickS, k * kDefaultTickS), StepStatus::kOk);
        ASSERT_EQ(step(m, b, v, Eigen::Vector3d(7.0, 0.0, 0.0), kDefaultTickS, k * kDefaultTickS),
                  StepStatus::kOk);
    }
    // THEN they agree (to 4 ulp) and the torque reported for traces is the same
    EXPECT_DOUBLE_EQ(a.theta(kJointX), b.theta(kJointX));
    EXPECT_DOUBLE_EQ(a.omega(kJointX), b.omega(kJointX));
    EXPECT_EQ(a.load_torque(kJointX), b.load_torque(kJointX));
    EXPECT_LT(a.omega(kJointX), steady_state_speed(m.motor(kJointX), 30.0));
}

// Max |omega - reference| over 5 ms on Y with a sinusoidal disturbance, for sub-step count n at
// the 50 us tick; the reference is the same integration with 32 sub-steps.
double sine_disturbance_error(int substeps, CartesianState *ref_out = nullptr) {
    CartesianOptions o;
    o.disturbance[kJointY] = [](double t) { return 30.0 * std::sin(2000.0 * t); };
    const CartesianModel m(o);
    CartesianState s, ref;
    double err = 0.0;
    for (int k = 0; k < 100; ++k) {
        const double t = k * kDefaultTickS;
        EXPECT_EQ(step(m, s, Eigen::Vector3d(0.0, 5.0, 0.0), kDefaultTickS, t, substeps),
                  StepStatus::kOk);
        EXPECT_EQ(step(m, ref, Eigen::Vector3d(0.0, 5.0, 0.0), kDefaultTickS, t, 32),
                  StepStatus::kOk);
        err = std::max(err, std::abs(s.omega(kJointY) - ref.omega(kJointY)));
    }
    if (ref_out != nullptr) {
        *ref_out = ref;
    }
    return err;
}

TEST(PlantDisturbance, TimeVaryingProfileKeepsFourthOrder) {
    // GIVEN a 30 oz-in, 2000 rad/s sinusoidal disturbance on Y (sampled at the RK4 stage times)
    // WHEN the sub-step count doubles 1 -> 2 -> 4
    const double e1 = sine_disturbance_error(1);
    const double e2 = sine_disturbance_error(2);
    const double e4 = sine_disturbance_error(4);
    std::printf("sine disturbance: omega error %.3e %.3e %.3e, ratios %.2f %.2f\n", e1, e2, e4,
                e1 / e2, e2 / e4);
    // THEN the error still falls ~16x per halving (> 12; sampling only at t would give ~2x)
    EXPECT_GT(e1 / e2, 12.0);
    EXPECT_GT(e2 / e4, 12.0);
}

} // namespace
} // namespace pfr::plant
