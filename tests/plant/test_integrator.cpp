// RK4 integrator of the plant: convergence order, sub-stepping, argument checks, no allocation.
// SPDX-License-Identifier: MIT
#include "linear_motor.hpp"
#include "pfr/plant/cartesian.hpp"
#include "pfr/plant/sensors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>

// Global allocation counter for the allocation-free test (counts every operator new in the
// binary). AddressSanitizer owns operator new/delete itself, so the count is off under it.
#if defined(__SANITIZE_ADDRESS__)
#define PFR_COUNT_ALLOCS 0
#else
#define PFR_COUNT_ALLOCS 1
#endif
namespace {
std::atomic<long> g_allocs{0};
}
#if PFR_COUNT_ALLOCS
void *operator new(std::size_t n) {
    g_allocs.fetch_add(1, std::memory_order_relaxed);
    if (void *p = std::malloc(n == 0 ? 1 : n)) {
        return p;
    }
    throw std::bad_alloc();
}
void *operator new[](std::size_t n) {
    g_allocs.fetch_add(1, std::memory_order_relaxed);
    if (void *p = std::malloc(n == 0 ? 1 : n)) {
        return p;
    }
    throw std::bad_alloc();
}
void operator delete(void *p) noexcept {
    std::free(p);
}
void operator delete[](void *p) noexcept {
    std::free(p);
}
void operator delete(void *p, std::size_t) noexcept {
    std::free(p);
}
void operator delete[](void *p, std::size_t) noexcept {
    std::free(p);
}
#endif

namespace pfr::plant {
namespace {

// Max error of the current (relative to V/R) and of theta (relative to its final value) over
// [0, 400 us], sampled every 40 us, for integration step dt.
std::pair<double, double> errors_at(double dt) {
    const CartesianModel m;
    const double v = 10.0;
    const test::LinearStepResponse ref(m.motor(kJointX), m.j_tot()(kJointX), v);
    CartesianState s;
    const int n = static_cast<int>(std::lround(400e-6 / dt));
    const int every = static_cast<int>(std::lround(40e-6 / dt));
    double ei = 0.0, eth = 0.0;
    for (int k = 1; k <= n; ++k) {
        EXPECT_EQ(step(m, s, Eigen::Vector3d::Constant(v), dt, (k - 1) * dt), StepStatus::kOk);
        if (k % every == 0) {
            const double t = k * dt;
            ei = std::max(ei, std::abs(s.current(kJointX) - ref.current(t)));
            eth = std::max(eth, std::abs(s.theta(kJointX) - ref.theta(t)));
        }
    }
    return {ei / (v / m.motor(kJointX).r), eth / std::abs(ref.theta(400e-6))};
}

TEST(PlantRk4, FourthOrderConvergence) {
    // GIVEN a 10 V step on X compared with the closed form over the first 400 us (3.6 L/R)
    // WHEN dt is halved twice: 40, 20, 10 us
    const auto e40 = errors_at(40e-6);
    const auto e20 = errors_at(20e-6);
    const auto e10 = errors_at(10e-6);
    const double ri1 = e40.first / e20.first, ri2 = e20.first / e10.first;
    const double rt1 = e40.second / e20.second, rt2 = e20.second / e10.second;
    std::printf("current error %.3e %.3e %.3e  ratios %.2f %.2f\n", e40.first, e20.first, e10.first,
                ri1, ri2);
    std::printf("theta   error %.3e %.3e %.3e  ratios %.2f %.2f\n", e40.second, e20.second,
                e10.second, rt1, rt2);
    // THEN each halving divides the error by ~2^4 = 16: within [14, 21] (measured 18.6 then 17.3,
    // approaching 16 from above as h R/L shrinks from 0.36; second order would give 4)
    for (double r : {ri1, ri2, rt1, rt2}) {
        EXPECT_GT(r, 14.0);
        EXPECT_LT(r, 21.0);
    }
    EXPECT_LT(ri2, ri1); // tending to the asymptotic 16
}

TEST(PlantRk4, SubstepsEqualRepeatedSmallSteps) {
    // GIVEN two copies of a moving state
    const CartesianModel m;
    CartesianState a;
    a.theta << 0.1, -0.2, 0.3;
    a.omega << 5.0, -3.0, 1.0;
    a.current << 2.0, -1.0, 0.5;
    CartesianState b = a;
    const Eigen::Vector3d v(150.0, -150.0, 75.0);
    const double dt = kDefaultTickS;
    // WHEN one takes 20 ticks with 4 sub-steps and the other 80 steps of dt/4 (same voltage)
    for (int k = 0; k < 20; ++k) {
        ASSERT_EQ(step(m, a, v, dt, k * dt, 4), StepStatus::kOk);
        for (int q = 0; q < 4; ++q) {
            ASSERT_EQ(step(m, b, v, dt / 4.0, k * dt + q * (dt / 4.0)), StepStatus::kOk);
        }
    }
    // THEN they agree bit for bit (same arithmetic; dt/4 is exact)
    for (int j = 0; j < kNumJoints; ++j) {
        EXPECT_EQ(a.theta(j), b.theta(j));
        EXPECT_EQ(a.omega(j), b.omega(j));
        EXPECT_EQ(a.current(j), b.current(j));
    }
}

TEST(PlantRk4, SubstepsImproveAccuracyAtTheTick) {
    // GIVEN a 10 V step on X at the 50 us tick
    const CartesianModel m;
    const test::LinearStepResponse ref(m.motor(kJointX), m.j_tot()(kJointX), 10.0);
    double err[2] = {0.0, 0.0};
    const int subs[2] = {1, 4};
    for (int c = 0; c < 2; ++c) {
        CartesianState s;
        for (int k = 1; k <= 20; ++k) {
            ASSERT_EQ(step(m, s, Eigen::Vector3d::Constant(10.0), kDefaultTickS,
                           (k - 1) * kDefaultTickS, subs[c]),
                      StepStatus::kOk);
            err[c] =
                std::max(err[c], std::abs(s.current(kJointX) - ref.current(k * kDefaultTickS)));
        }
    }
    // THEN 4 sub-steps cut the current error by ~4^4 = 256 (at least 100)
    std::printf("current error: 1 substep %.3e, 4 substeps %.3e\n", err[0], err[1]);
    EXPECT_GT(err[0] / err[1], 100.0);
}

TEST(PlantRk4, BadArgumentsLeaveStateUnchanged) {
    // GIVEN a state
    const CartesianModel m;
    CartesianState s;
    s.omega << 1.0, 2.0, 3.0;
    const CartesianState before = s;
    const Eigen::Vector3d v = Eigen::Vector3d::Constant(1.0);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    // WHEN step gets a bad dt, sub-step count or a NaN input
    // THEN it returns the typed status and leaves the state alone
    EXPECT_EQ(step(m, s, v, 0.0, 0.0), StepStatus::kBadDt);
    EXPECT_EQ(step(m, s, v, -1e-6, 0.0), StepStatus::kBadDt);
    EXPECT_EQ(step(m, s, v, nan, 0.0), StepStatus::kBadDt);
    EXPECT_EQ(step(m, s, v, kDefaultTickS, 0.0, 0), StepStatus::kBadSubsteps);
    EXPECT_EQ(step(m, s, Eigen::Vector3d(nan, 0, 0), kDefaultTickS, 0.0), StepStatus::kNonFinite);
    EXPECT_EQ(step(m, s, v, Eigen::Vector3d(0, nan, 0), kDefaultTickS, 0.0),
              StepStatus::kNonFinite);
    EXPECT_EQ(s.omega, before.omega);
    EXPECT_EQ(s.theta, before.theta);
    EXPECT_EQ(s.current, before.current);
}

TEST(PlantRk4, StepAndReadDoNotAllocate) {
    if (!PFR_COUNT_ALLOCS) {
        GTEST_SKIP() << "operator new is AddressSanitizer's in this build";
    }
    // GIVEN a model with a disturbance table and a lambda (std::function) profile
    CartesianOptions o;
    o.gravity_on_z = true;
    o.disturbance[kJointX] = torque_pulse(0.01, 0.02, 5.0);
    o.disturbance[kJointY] = [](double t) { return 2.0 * std::sin(100.0 * t); };
    const CartesianModel m(o);
    CartesianState s;
    SensorOptions so;
    so.encoder_counts_per_rev = 4096;
    so.tach_noise_rad_s = 0.01;
    std::mt19937_64 rng(7);
    long sink = 0;
    // WHEN 10000 ticks of read + step (4 sub-steps) run
    const long before = g_allocs.load();
    for (int k = 0; k < 10000; ++k) {
        const Sensors r = read(m, s, so, rng);
        sink += r.encoder_rad[0];
        const Eigen::Vector3d v(k % 400 < 200 ? 150.0 : -150.0, 10.0, 0.0);
        if (step(m, s, v, kDefaultTickS, k * kDefaultTickS, 4) != StepStatus::kOk) {
            sink = -1;
        }
    }
    const long after = g_allocs.load();
    // THEN nothing was allocated
    EXPECT_EQ(after - before, 0);
    EXPECT_NE(sink, -1);
}

} // namespace
} // namespace pfr::plant
