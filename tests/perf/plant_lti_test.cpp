// The plant step as precomputed RK4 matrices agrees with the stage-by-stage RK4 it replaced to
// floating-point rounding, with and without loads, disturbance profiles and sub-steps; the run's
// prepared step (CartesianStepper) is plant::step bit for bit.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "pfr/plant/cartesian.hpp"

namespace pfr::plant {
namespace {

// Reference: detail::step_impl of host/src/plant/cartesian.cpp as of commit da7854f (classic RK4,
// stage by stage), copied verbatim but for the name.
StepStatus ref_step(const CartesianModel &model, CartesianState &state,
                    const Eigen::Vector3d &volts, const Eigen::Vector3d &tl_input, double dt,
                    double t, int substeps) {
    if (!(std::isfinite(dt) && dt > 0.0)) {
        return StepStatus::kBadDt;
    }
    if (substeps < 1) {
        return StepStatus::kBadSubsteps;
    }
    if (!(volts.allFinite() && tl_input.allFinite() && std::isfinite(t))) {
        return StepStatus::kNonFinite;
    }
    const CartesianModel::Coeffs &k = model.coeffs();
    const double h = dt / static_cast<double>(substeps);
    const double h2 = 0.5 * h;
    const double h6 = h / 6.0;
    const bool dist = model.has_disturbance();

    const Eigen::Array3d v_l = volts.array() * k.inv_l;
    const Eigen::Array3d tl_fixed = model.gravity_torque().array() + tl_input.array();
    Eigen::Array3d a_load0 = -k.inv_j * tl_fixed;
    Eigen::Array3d a_load_mid = a_load0;
    Eigen::Array3d a_load1 = a_load0;

    Eigen::Array3d th = state.theta.array();
    Eigen::Array3d w = state.omega.array();
    Eigen::Array3d i = state.current.array();
    for (int s = 0; s < substeps; ++s) {
        if (dist) {
            const double t0 = t + static_cast<double>(s) * h;
            a_load0 = -k.inv_j * (tl_fixed + model.disturbance(t0));
            a_load_mid = -k.inv_j * (tl_fixed + model.disturbance(t0 + h2));
            a_load1 = -k.inv_j * (tl_fixed + model.disturbance(t0 + h));
        }
        const Eigen::Array3d dw1 = k.kt_j * i - k.bm_j * w + a_load0;
        const Eigen::Array3d di1 = v_l - k.kv_l * w - k.r_l * i;

        const Eigen::Array3d w2 = w + h2 * dw1;
        const Eigen::Array3d i2 = i + h2 * di1;
        const Eigen::Array3d dw2 = k.kt_j * i2 - k.bm_j * w2 + a_load_mid;
        const Eigen::Array3d di2 = v_l - k.kv_l * w2 - k.r_l * i2;

        const Eigen::Array3d w3 = w + h2 * dw2;
        const Eigen::Array3d i3 = i + h2 * di2;
        const Eigen::Array3d dw3 = k.kt_j * i3 - k.bm_j * w3 + a_load_mid;
        const Eigen::Array3d di3 = v_l - k.kv_l * w3 - k.r_l * i3;

        const Eigen::Array3d w4 = w + h * dw3;
        const Eigen::Array3d i4 = i + h * di3;
        const Eigen::Array3d dw4 = k.kt_j * i4 - k.bm_j * w4 + a_load1;
        const Eigen::Array3d di4 = v_l - k.kv_l * w4 - k.r_l * i4;

        th += h6 * (w + 2.0 * w2 + 2.0 * w3 + w4);
        w += h6 * (dw1 + 2.0 * dw2 + 2.0 * dw3 + dw4);
        i += h6 * (di1 + 2.0 * di2 + 2.0 * di3 + di4);
    }
    state.theta = th.matrix();
    state.omega = w.matrix();
    state.current = i.matrix();
    state.volts = volts;
    state.load_torque = tl_fixed.matrix();
    if (dist) {
        state.load_torque += model.disturbance(t + dt).matrix();
    }
    if (!(th.allFinite() && w.allFinite() && i.allFinite())) {
        return StepStatus::kNonFinite;
    }
    return StepStatus::kOk;
}

struct Drift {
    double theta = 0, omega = 0, current = 0; // max |new - old| over the run, rad, rad/s, A
    double first_step_rel = 0;                // max relative difference after one step
};

// Runs both integrators side by side for `ticks` 50 us ticks of bang-bang voltages (the servo's
// +-150 V, flipping at random every 1-400 ticks, some ticks at 0 V) and returns the drift.
Drift side_by_side(const CartesianModel &m, int substeps, bool tl, int ticks, uint64_t seed) {
    std::mt19937_64 rng(seed);
    CartesianState a, b;
    Eigen::Vector3d v(150.0, -150.0, 150.0);
    Drift d;
    for (int k = 0; k < ticks; ++k) {
        for (int j = 0; j < 3; ++j) {
            if (rng() % 200u == 0u) {
                v(j) = (rng() % 8u == 0u) ? 0.0 : -v(j) + (v(j) == 0.0 ? 150.0 : 0.0);
            }
        }
        const Eigen::Vector3d tl_in =
            tl ? Eigen::Vector3d(3.0, -1.5, 0.25) : Eigen::Vector3d::Zero();
        const double t = k * kDefaultTickS;
        EXPECT_EQ(detail::step_impl(m, a, v, tl_in, kDefaultTickS, t, substeps), StepStatus::kOk);
        EXPECT_EQ(ref_step(m, b, v, tl_in, kDefaultTickS, t, substeps), StepStatus::kOk);
        for (int j = 0; j < 3; ++j) {
            d.theta = std::max(d.theta, std::fabs(a.theta(j) - b.theta(j)));
            d.omega = std::max(d.omega, std::fabs(a.omega(j) - b.omega(j)));
            d.current = std::max(d.current, std::fabs(a.current(j) - b.current(j)));
            if (k == 0) {
                for (const auto &[x, y] :
                     {std::pair{a.theta(j), b.theta(j)}, std::pair{a.omega(j), b.omega(j)},
                      std::pair{a.current(j), b.current(j)}}) {
                    d.first_step_rel = std::max(d.first_step_rel,
                                                std::fabs(x - y) / std::max(std::fabs(y), 1e-300));
                }
            }
            EXPECT_EQ(a.load_torque(j), b.load_torque(j));
            EXPECT_EQ(a.volts(j), b.volts(j));
        }
    }
    return d;
}

void check(const char *what, const Drift &d) {
    std::printf("[ drift    ] %s: max |d theta| %.2e rad, |d omega| %.2e rad/s, |d i| %.2e A; "
                "after one step %.2e relative\n",
                what, d.theta, d.omega, d.current, d.first_step_rel);
    // Rounding only: one step agrees to a few ulp; over 20000 ticks (1 s) the difference stays
    // around 1e-12 of the state's scale (|theta| ~ 100 rad, |omega| ~ 500 rad/s, |i| ~ 150 A),
    // far below one q16 LSB (1.5e-5) of what the sensors report.
    EXPECT_LT(d.first_step_rel, 1e-14) << what;
    EXPECT_LT(d.theta, 1e-9) << what;
    EXPECT_LT(d.omega, 1e-9) << what;
    EXPECT_LT(d.current, 1e-9) << what;
}

TEST(PerfPlantLti, MatchesStageRk4ToRounding) {
    // GIVEN the default model, a loaded one with gravity on Z, and one with time-varying
    // disturbance profiles (sampled at the RK4 stage times)
    const CartesianModel plain;
    CartesianOptions og;
    og.gravity_on_z = true;
    og.load = 0.05;
    const CartesianModel grav(og);
    CartesianOptions od;
    od.disturbance[kJointX] = [](double t) { return 20.0 * std::sin(300.0 * t); };
    od.disturbance[kJointZ] = [](double t) { return t < 0.3 ? 0.0 : 5.0; };
    const CartesianModel dist(od);
    // WHEN each runs 1 s of bang-bang drive through both integrators
    // THEN they agree to rounding
    check("default, 1 substep", side_by_side(plain, 1, false, 20000, 1));
    check("default, 4 substeps", side_by_side(plain, 4, false, 20000, 2));
    check("gravity + load + TL input", side_by_side(grav, 1, true, 20000, 3));
    check("disturbance profiles, 3 substeps", side_by_side(dist, 3, false, 20000, 4));
}

TEST(PerfPlantLti, StepSizeAndModelChangesUseTheirOwnMatrices) {
    // GIVEN two models and two step sizes used alternately on one thread (more pairs than the
    // per-thread cache holds, so entries are evicted and recomputed)
    CartesianOptions o2;
    o2.load = 0.3;
    const CartesianModel m1, m2(o2);
    CartesianState a[6], b[6];
    const Eigen::Vector3d v(100.0, -50.0, 25.0);
    const double dts[3] = {50e-6, 20e-6, 1e-4};
    for (int k = 0; k < 200; ++k) {
        for (int c = 0; c < 6; ++c) {
            const CartesianModel &m = (c % 2 == 0) ? m1 : m2;
            const double dt = dts[c / 2];
            // WHEN each combination steps in turn
            ASSERT_EQ(detail::step_impl(m, a[c], v, Eigen::Vector3d::Zero(), dt, k * dt, 1),
                      StepStatus::kOk);
            ASSERT_EQ(ref_step(m, b[c], v, Eigen::Vector3d::Zero(), dt, k * dt, 1),
                      StepStatus::kOk);
        }
    }
    // THEN each followed its own (model, dt): the same as the reference to rounding
    for (int c = 0; c < 6; ++c) {
        for (int j = 0; j < 3; ++j) {
            EXPECT_NEAR(a[c].omega(j), b[c].omega(j), 1e-10 * std::fabs(b[c].omega(j)) + 1e-12)
                << "combination " << c;
            EXPECT_NEAR(a[c].theta(j), b[c].theta(j), 1e-10 * std::fabs(b[c].theta(j)) + 1e-12)
                << "combination " << c;
        }
    }
    // AND a copy of a model shares its id (same parameters), a new model does not
    const CartesianModel copy = m2;
    EXPECT_EQ(copy.id(), m2.id());
    EXPECT_NE(m1.id(), m2.id());
}

// Every field of two states, bit for bit.
bool same_bits(const CartesianState &a, const CartesianState &b) {
    const Eigen::Vector3d *fa[] = {&a.theta, &a.omega, &a.current, &a.volts, &a.load_torque};
    const Eigen::Vector3d *fb[] = {&b.theta, &b.omega, &b.current, &b.volts, &b.load_torque};
    for (int f = 0; f < 5; ++f) {
        if (std::memcmp(fa[f]->data(), fb[f]->data(), 3 * sizeof(double)) != 0) {
            return false;
        }
    }
    return true;
}

TEST(PerfPlantLti, StepperIsTheStepBitForBit) {
    // GIVEN the default model, gravity with a load, a disturbance profile, and 1 or 4 substeps
    CartesianOptions og;
    og.gravity_on_z = true;
    og.load = 0.05;
    CartesianOptions od;
    od.disturbance[kJointY] = [](double t) { return 20.0 * std::sin(300.0 * t); };
    const CartesianModel models[] = {CartesianModel(), CartesianModel(og), CartesianModel(od)};
    for (const CartesianModel &m : models) {
        for (int substeps : {1, 4}) {
            const CartesianStepper stepper(m, kDefaultTickS, substeps);
            std::mt19937_64 rng(static_cast<uint64_t>(substeps) * 7u + m.id());
            CartesianState a, b;
            Eigen::Vector3d v(150.0, -150.0, 150.0);
            for (int k = 0; k < 20000; ++k) {
                // bang-bang drive with random sign flips, some 0 V and some odd voltages
                for (int j = 0; j < 3; ++j) {
                    const uint64_t r = rng() % 400u;
                    if (r == 0u) {
                        v(j) = -v(j);
                    } else if (r == 1u) {
                        v(j) = 0.0;
                    } else if (r == 2u) {
                        v(j) =
                            static_cast<double>(static_cast<int32_t>(rng() % 19660800u) - 9830400) /
                            65536.0;
                    }
                }
                const double t = k * kDefaultTickS;
                // WHEN the stepper and plant::step advance the same state
                ASSERT_EQ(stepper.step(a, v, t), StepStatus::kOk);
                ASSERT_EQ(step(m, b, v, kDefaultTickS, t, substeps), StepStatus::kOk);
                // THEN every field is the same to the bit
                ASSERT_TRUE(same_bits(a, b)) << "tick " << k << ", " << substeps << " substeps";
            }
        }
    }
}

TEST(PerfPlantLti, StepperChecksOnceAndRefusesNonFiniteInput) {
    const CartesianModel m;
    // GIVEN a bad step size or substep count THEN the stepper is not made
    EXPECT_THROW(CartesianStepper(m, 0.0, 1), std::invalid_argument);
    EXPECT_THROW(CartesianStepper(m, std::nan(""), 1), std::invalid_argument);
    EXPECT_THROW(CartesianStepper(m, HUGE_VAL, 1), std::invalid_argument);
    EXPECT_THROW(CartesianStepper(m, kDefaultTickS, 0), std::invalid_argument);
    const CartesianStepper stepper(m, kDefaultTickS, 1);
    EXPECT_EQ(stepper.dt(), kDefaultTickS);
    EXPECT_EQ(stepper.substeps(), 1);
    // GIVEN a state in motion
    CartesianState s;
    ASSERT_EQ(stepper.step(s, Eigen::Vector3d(150.0, -150.0, 10.0), 0.0), StepStatus::kOk);
    const CartesianState before = s;
    // WHEN a voltage is NaN or infinite THEN kNonFinite and the state is unchanged
    for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
        for (int j = 0; j < 3; ++j) {
            Eigen::Vector3d v(1.0, 2.0, 3.0);
            v(j) = bad;
            EXPECT_EQ(stepper.step(s, v, 0.0), StepStatus::kNonFinite) << "joint " << j;
            EXPECT_TRUE(same_bits(s, before)) << "joint " << j;
        }
    }
    // WHEN the result overflows (a state near DBL_MAX) THEN kNonFinite, as plant::step says
    CartesianState big;
    big.theta(2) = DBL_MAX; // theta + h * omega overflows
    big.omega(2) = DBL_MAX;
    CartesianState big2 = big;
    EXPECT_EQ(stepper.step(big, Eigen::Vector3d::Zero(), 0.0), StepStatus::kNonFinite);
    EXPECT_EQ(step(m, big2, Eigen::Vector3d::Zero(), kDefaultTickS, 0.0), StepStatus::kNonFinite);
    EXPECT_TRUE(same_bits(big, big2));
}

} // namespace
} // namespace pfr::plant
