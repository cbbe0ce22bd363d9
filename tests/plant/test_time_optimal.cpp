// Time-optimal move bound: limits, RK4 replay on the plant, Table 4.2 steps, gravity, bad inputs.
// SPDX-License-Identifier: MIT
#include "pfr/plant/time_optimal.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace pfr::plant {
namespace {

constexpr double kVsat = 150.0; // V, the thesis' VSAT

// Table 4.2's step sizes (tip inches; ROBSIM1-3) as motor radians: 1/RO = 2 rad per inch.
constexpr double kTable42Rad[] = {2.0, 1.0, 0.4, 0.2, 0.1, 0.04, 0.02, 0.01};

// Stall acceleration a = Kt VSAT/(R J), rad/s^2: the double integrator's |theta''| bound.
double stall_acceleration(const DcMotorParams &p, double j_tot) {
    return p.kt * kVsat / (p.r * j_tot);
}

// What the plant did under the returned switching sequence.
struct Replay {
    CartesianState end;
    double min_w = std::numeric_limits<double>::infinity(); // over the RK4 grid, rad/s
    double max_w = -std::numeric_limits<double>::infinity();
    double max_abs_i = 0.0; // A
};

// Drives joint `joint` of `m` from rest (w = 0, i = TL/Kt) with s VSAT on [0, t1), -s VSAT on
// [t1, t2), s VSAT on [t2, T), by pfr::plant::step (the RK4 of the SIL), each interval cut into
// equal steps of at most h_max so that the voltage switches exactly on a step boundary. The other
// joints get 0 V and stay at rest.
Replay replay(const CartesianModel &m, int joint, const TimeOptimalMove &mv, double distance,
              double h_max) {
    Replay r;
    r.end.current(joint) = m.gravity_torque()(joint) / m.motor(joint).kt;
    const double sgn = distance > 0.0 ? 1.0 : -1.0;
    const double len[3] = {mv.t1_s, mv.t2_s - mv.t1_s, mv.time_s - mv.t2_s};
    double t = 0.0;
    for (int k = 0; k < 3; ++k) {
        const long n = std::max(1L, static_cast<long>(std::ceil(len[k] / h_max)));
        const double h = len[k] / static_cast<double>(n);
        Eigen::Vector3d v = Eigen::Vector3d::Zero();
        v(joint) = (k == 1 ? -sgn : sgn) * kVsat;
        for (long s = 0; s < n; ++s) {
            EXPECT_EQ(step(m, r.end, v, h, t), StepStatus::kOk);
            t += h;
            r.min_w = std::min(r.min_w, r.end.omega(joint));
            r.max_w = std::max(r.max_w, r.end.omega(joint));
            r.max_abs_i = std::max(r.max_abs_i, std::fabs(r.end.current(joint)));
        }
    }
    return r;
}

// The first-order (L -> 0) time-optimal move, closed form. With the current algebraic the joint is
// w' = alpha (W u/VSAT - w), alpha = (R Bm + Kt Kv)/(R J), W = Kt VSAT/(R Bm + Kt Kv); from rest,
// +VSAT for t1 gives w1 = W (1 - e^(-alpha t1)), then -VSAT stops it after
// s2 = ln(2 - e^(-alpha t1))/alpha, and the distance covered is exactly W (t1 - s2). Solved for t1
// by bisection (W (t1 - s2) is increasing in t1); T = t1 + s2.
double first_order_time(const DcMotorParams &p, double j_tot, double d) {
    const double c = p.r * p.bm + p.kt * p.kv;
    const double alpha = c / (p.r * j_tot), w = p.kt * kVsat / c;
    auto s2 = [&](double t1) { return std::log(2.0 - std::exp(-alpha * t1)) / alpha; };
    double lo = 0.0, hi = 1.0;
    while (w * (hi - s2(hi)) < d) {
        hi *= 2.0;
    }
    for (int n = 0; n < 200; ++n) {
        const double mid = 0.5 * (lo + hi);
        (w * (mid - s2(mid)) < d ? lo : hi) = mid;
    }
    return lo + s2(lo);
}

TEST(PlantTimeOptimal, DoubleIntegratorLimit) {
    // GIVEN a motor without back-EMF or friction (Kv = Bm = 0: a double pole at 0) and a 1 ns
    // armature (L = 1e-9 H, L/R = 1.1 ns), the X joint's inertia, VSAT = 150 V
    const CartesianModel model;
    DcMotorParams p = model.motor(kJointX);
    p.kv = 0.0;
    p.bm = 0.0;
    p.l = 1e-9;
    const double j = model.j_tot()(kJointX);
    const double a = stall_acceleration(p, j);
    const double lag = p.l / p.r;
    for (double d : kTable42Rad) {
        // WHEN the bound is computed
        const TimeOptimalMove mv = time_optimal_move(p, j, kVsat, d);
        ASSERT_TRUE(mv.ok) << mv.message;
        // THEN it is Pontryagin's bang-bang for y'' = a u, |u| <= 1 (switch at T/2, peak speed
        // sqrt(a d)), T_DI = 2 sqrt(d/a), up to the lag. The lag is exact here too: this plant
        // is y'' = a c, (L/R) c' = u - c. With c(0) = c(T) = 0 one has int c = int u and
        // int (T - t) c = int (T - t) u, so w(T) = 0 and theta(T) = d ask int u = 0 and
        // a int (T - t) u = d of the +,-,+ control, and c(T) = 0 asks a last interval of
        // tau3 = (L/R) ln 2 (up to exp(-T R/L) = 0 here). Solving: t1 = T/2 - tau3, t2 = T - tau3,
        // T = 2 tau3 + 2 sqrt(d/a + tau3^2) = T_DI + 2 ln2 L/R + O(L^2). To 1e-12 s (Newton's
        // residuals, 1e-10 rad at the 60-125 rad/s of the end, move T by < 1e-12 s).
        const double tau3 = lag * std::log(2.0);
        const double t_exact = 2.0 * tau3 + 2.0 * std::sqrt(d / a + tau3 * tau3);
        const double t_di = 2.0 * std::sqrt(d / a);
        std::printf("DI limit d = %4.2f rad: T = %.12f s, T_DI = %.12f s, (T - T_DI)/(L/R) = %.4f, "
                    "T - T_exact = %.1e s\n",
                    d, mv.time_s, t_di, (mv.time_s - t_di) / lag, mv.time_s - t_exact);
        EXPECT_NEAR(mv.time_s, t_exact, 1e-12);
        EXPECT_NEAR(mv.t1_s, 0.5 * t_exact - tau3, 1e-12);
        EXPECT_NEAR(mv.t2_s, t_exact - tau3, 1e-12);
        // AND so T -> T_DI: within 1.5 L/R (> 2 ln2 L/R) = 1.6 ns, 7e-7 of the 0.01 rad step's T
        EXPECT_NEAR(mv.time_s, t_di, 1.5 * lag);
        EXPECT_NEAR(mv.peak_speed_rad_s, std::sqrt(a * d), 1e-6 * std::sqrt(a * d));
    }
}

TEST(PlantTimeOptimal, FirstOrderLimitReplaysToRestOnThePlant) {
    // GIVEN Table 3.1's Kv and Bm with a 100x smaller armature (L = 1e-6 H, L/R = 1.1 us) on
    // each joint of the default arm
    CartesianOptions o;
    for (auto &p : o.motors) {
        p.l = 1e-6;
    }
    const CartesianModel model(o);
    for (int joint = 0; joint < kNumJoints; ++joint) {
        const DcMotorParams &p = model.motor(joint);
        const double lag = p.l / p.r;
        for (double d : {2.0, 0.04}) {
            // WHEN the bound is computed and its switching sequence replayed on the plant with
            // RK4 at h <= 1e-8 s (h R/L = 0.009: RK4's error on the fast mode, (h R/L)^5/120 =
            // 5e-13 per step, leaves ~1e-10 of the 330 A swing after a switch; the slow modes are
            // exact to rounding)
            const TimeOptimalMove mv = time_optimal_move(model, joint, kVsat, d);
            ASSERT_TRUE(mv.ok) << mv.message;
            const Replay r = replay(model, joint, mv, d, 1e-8);
            // THEN the joint ends at the target, at rest, with no current: to 1e-8 rad (rounding
            // over up to 3.2e6 steps; seen 2e-10), 1e-7 rad/s (seen 8e-9) and 1e-7 A (RK4's
            // fast-mode error over the ~100-step transient after each switch; seen 7e-9)
            std::printf("first-order limit joint %d d = %.2f: T = %.9f s, end theta err %.3e rad, "
                        "w %.3e rad/s, i %.3e A\n",
                        joint, d, mv.time_s, r.end.theta(joint) - d, r.end.omega(joint),
                        r.end.current(joint));
            EXPECT_NEAR(r.end.theta(joint), d, 1e-8);
            EXPECT_NEAR(r.end.omega(joint), 0.0, 1e-7);
            EXPECT_NEAR(r.end.current(joint), 0.0, 1e-7);
            // AND T is the closed-form first-order (L = 0) optimum plus about 2 ln2 L/R, the
            // lag's share in the double-integrator limit (measured 1.19-1.37 L/R): within 3 L/R
            const double t_fo = first_order_time(p, model.j_tot()(joint), d);
            std::printf("  T_first_order = %.9f s, (T - T_fo)/(L/R) = %.4f\n", t_fo,
                        (mv.time_s - t_fo) / lag);
            EXPECT_NEAR(mv.time_s, t_fo, 3.0 * lag);
        }
    }
}

TEST(PlantTimeOptimal, Table42StepsOnTheDefaultArm) {
    // GIVEN the default arm (Table 3.1 motors, listing masses, no gravity)
    const CartesianModel model;
    const char *names = "XYZ";
    for (int joint = 0; joint < kNumJoints; ++joint) {
        const DcMotorParams &p = model.motor(joint);
        const double j = model.j_tot()(joint);
        const double a = stall_acceleration(p, j);
        double previous = std::numeric_limits<double>::infinity();
        for (double d : kTable42Rad) { // largest first
            // WHEN the bound is computed for +d and -d
            const TimeOptimalMove mv = time_optimal_move(model, joint, kVsat, d);
            const TimeOptimalMove neg = time_optimal_move(model, joint, kVsat, -d);
            ASSERT_TRUE(mv.ok) << mv.message;
            ASSERT_TRUE(neg.ok) << neg.message;
            // THEN its switching sequence, replayed on the plant (RK4, h <= 1e-7 s: h R/L =
            // 9e-4, truncation ~1e-17 per step, so rounding over <= 3.2e5 steps dominates), ends
            // at d at rest: 1e-9 rad, 1e-7 rad/s, 1e-8 A (seen: 1.3e-11, 6e-10, 6e-11)
            const Replay r = replay(model, joint, mv, d, 1e-7);
            EXPECT_NEAR(r.end.theta(joint), d, 1e-9) << names[joint] << " d = " << d;
            EXPECT_NEAR(r.end.omega(joint), 0.0, 1e-7) << names[joint] << " d = " << d;
            EXPECT_NEAR(r.end.current(joint), 0.0, 1e-8) << names[joint] << " d = " << d;
            // AND the reported peaks are the replay's (sampled every <= 1e-7 s, so its maxima
            // sit within ~1e-7 relative below the true ones)
            EXPECT_NEAR(mv.peak_speed_rad_s, r.max_w, 1e-6 * r.max_w);
            EXPECT_NEAR(mv.peak_current_a, r.max_abs_i, 1e-6 * r.max_abs_i);
            // AND it is symmetric in the sign (no load), to rounding
            EXPECT_NEAR(neg.time_s, mv.time_s, 1e-12 * mv.time_s);
            EXPECT_NEAR(neg.t1_s, mv.t1_s, 1e-12 * mv.time_s);
            EXPECT_NEAR(neg.t2_s, mv.t2_s, 1e-12 * mv.time_s);
            // AND it increases with |d| (kTable42Rad is decreasing)
            EXPECT_LT(mv.time_s, previous) << names[joint] << " d = " << d;
            previous = mv.time_s;
            // AND it respects a bound we can prove. The motion never reverses (w >= 0 on the
            // replay grid, to its end tolerance: w(T) = w'(T) = 0 with w''(T) = Kt VSAT/(L J) > 0,
            // so it ends from above). Then from i(0) = 0, L i' <= VSAT - R i keeps i <= VSAT/R,
            // so theta'' <= a; and L i' >= -VSAT - Kv w_pk - R i keeps i >= -(VSAT + Kv w_pk)/R,
            // so theta'' >= -D, D = a + (Kt Kv/R + Bm) w_pk/J. No path with -D <= theta'' <= a
            // goes d from rest to rest faster than sqrt(2 d (a + D)/(a D)). T >= T_DI =
            // 2 sqrt(d/a) holds too (T/T_DI = 1.005-1.17, printed) but is not asserted: back-EMF
            // and friction brake harder than a, so nothing forbids a motor that beats T_DI.
            EXPECT_GT(r.min_w, -1e-7) << names[joint] << " d = " << d;
            const double big_d = a + (p.kt * p.kv / p.r + p.bm) * mv.peak_speed_rad_s / j;
            const double t_proven = std::sqrt(2.0 * d * (a + big_d) / (a * big_d));
            EXPECT_GE(mv.time_s, t_proven) << names[joint] << " d = " << d;
            const double t_di = 2.0 * std::sqrt(d / a);
            std::printf("%c %5.2f rad (%5.3f in): T = %8.4f ms (t1 %7.4f, t2 %7.4f), T/T_DI = "
                        "%.4f, T/proven = %.4f, peak w %7.2f rad/s, peak i %6.1f A; replay end "
                        "%.1e rad %.1e rad/s %.1e A\n",
                        names[joint], d, d * model.ro(), 1e3 * mv.time_s, 1e3 * mv.t1_s,
                        1e3 * mv.t2_s, mv.time_s / t_di, mv.time_s / t_proven, mv.peak_speed_rad_s,
                        mv.peak_current_a, r.end.theta(joint) - d, r.end.omega(joint),
                        r.end.current(joint));
        }
    }
}

TEST(PlantTimeOptimal, GravityLoadStartsAndEndsHoldingTheLoad) {
    // GIVEN gravity on Z (TL = 51.78 oz-in: i_r = TL/Kt = 3.60 A, V_r = 3.27 V)
    CartesianOptions o;
    o.gravity_on_z = true;
    const CartesianModel model(o);
    const double tl = model.gravity_torque()(kJointZ);
    const double i_rest = tl / model.motor(kJointZ).kt;
    for (double d : {2.0, -2.0, 0.04, -0.04}) {
        // WHEN the bound is computed for up (+) and down (-) moves and replayed on the plant
        // (which applies the same gravity torque), from rest at i_r
        const TimeOptimalMove mv = time_optimal_move(model, kJointZ, kVsat, d);
        ASSERT_TRUE(mv.ok) << mv.message;
        const Replay r = replay(model, kJointZ, mv, d, 1e-7);
        // THEN the joint ends at d, at rest, still holding the load (i = TL/Kt)
        std::printf(
            "Z with gravity d = %+.2f: T = %.4f ms (no load: %.4f ms), end %.1e rad "
            "%.1e rad/s, i - i_r %.1e A\n",
            d, 1e3 * mv.time_s, 1e3 * time_optimal_move(CartesianModel(), kJointZ, kVsat, d).time_s,
            r.end.theta(kJointZ) - d, r.end.omega(kJointZ), r.end.current(kJointZ) - i_rest);
        EXPECT_NEAR(r.end.theta(kJointZ), d, 1e-9);
        EXPECT_NEAR(r.end.omega(kJointZ), 0.0, 1e-7);
        EXPECT_NEAR(r.end.current(kJointZ), i_rest, 1e-8);
        // AND the peak current it reports (load current included) is the replay's
        EXPECT_NEAR(mv.peak_current_a, r.max_abs_i, 1e-6 * r.max_abs_i);
    }
    // AND the general entry point with the same TL gives the same result
    const TimeOptimalMove a = time_optimal_move(model, kJointZ, kVsat, 0.1);
    const TimeOptimalMove b =
        time_optimal_move(model.motor(kJointZ), model.j_tot()(kJointZ), kVsat, 0.1, tl);
    EXPECT_EQ(a.time_s, b.time_s);

    // AND a load that VSAT cannot hold (R TL/Kt > VSAT) is refused, naming the load
    const DcMotorParams &p = model.motor(kJointZ);
    const double tl_max = kVsat * p.kt / p.r;
    const TimeOptimalMove heavy =
        time_optimal_move(p, model.j_tot()(kJointZ), kVsat, 0.1, 1.01 * tl_max);
    EXPECT_FALSE(heavy.ok);
    EXPECT_EQ(heavy.status, TimeOptimalStatus::kBadInput);
    EXPECT_NE(heavy.message.find("load_torque"), std::string::npos) << heavy.message;
    // (through the model too: 3 V cannot hold the 3.27 V that gravity on Z needs)
    const TimeOptimalMove low = time_optimal_move(model, kJointZ, 3.0, 0.1);
    EXPECT_FALSE(low.ok);
    EXPECT_NE(low.message.find("load_torque"), std::string::npos) << low.message;
}

TEST(PlantTimeOptimal, BadInputsAreNamedNotThrown) {
    // GIVEN the X joint's motor and inertia, and each input spoilt in turn
    const CartesianModel model;
    const DcMotorParams good = model.motor(kJointX);
    const double j = model.j_tot()(kJointX);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    auto with = [&](auto change) {
        DcMotorParams p = good;
        change(p);
        return p;
    };
    constexpr auto kBad = TimeOptimalStatus::kBadInput;
    struct Case {
        const char *what;
        TimeOptimalMove result;
        const char *field; // must appear in the message
        TimeOptimalStatus status;
    };
    const Case cases[] = {
        {"zero distance", time_optimal_move(good, j, kVsat, 0.0), "distance_rad", kBad},
        {"NaN distance", time_optimal_move(good, j, kVsat, nan), "distance_rad", kBad},
        {"infinite distance", time_optimal_move(good, j, kVsat, inf), "distance_rad", kBad},
        {"zero VSAT", time_optimal_move(good, j, 0.0, 1.0), "vsat", kBad},
        {"negative VSAT", time_optimal_move(good, j, -150.0, 1.0), "vsat", kBad},
        {"NaN VSAT", time_optimal_move(good, j, nan, 1.0), "vsat", kBad},
        {"zero inertia", time_optimal_move(good, 0.0, kVsat, 1.0), "j_tot", kBad},
        {"NaN inertia", time_optimal_move(good, nan, kVsat, 1.0), "j_tot", kBad},
        {"zero R", time_optimal_move(with([](auto &p) { p.r = 0.0; }), j, kVsat, 1.0), "motor.r",
         kBad},
        {"zero L", time_optimal_move(with([](auto &p) { p.l = 0.0; }), j, kVsat, 1.0), "motor.l",
         kBad},
        {"zero Kt", time_optimal_move(with([](auto &p) { p.kt = 0.0; }), j, kVsat, 1.0), "motor.kt",
         kBad},
        {"NaN Kv", time_optimal_move(with([nan](auto &p) { p.kv = nan; }), j, kVsat, 1.0),
         "motor.kv", kBad},
        {"negative Bm", time_optimal_move(with([](auto &p) { p.bm = -1.0; }), j, kVsat, 1.0),
         "motor.bm", kBad},
        {"NaN load", time_optimal_move(good, j, kVsat, 1.0, nan), "load_torque", kBad},
        {"joint 3", time_optimal_move(model, 3, kVsat, 1.0), "joint", kBad},
        {"joint -1", time_optimal_move(model, -1, kVsat, 1.0), "joint", kBad},
        // (R J - L Bm)^2 < 4 L J Kt Kv: a 10 H armature makes the poles complex
        {"complex poles", time_optimal_move(with([](auto &p) { p.l = 10.0; }), j, kVsat, 1.0),
         "complex poles", TimeOptimalStatus::kComplexPoles},
        // a 1e5 rad move (70 s) on a 1e-15 H armature: 6e16 L/R, beyond double precision; the
        // solver must give up with a message, not loop or return a wrong T
        {"unresolvable", time_optimal_move(with([](auto &p) { p.l = 1e-15; }), j, kVsat, 1e5),
         "did not converge", TimeOptimalStatus::kNoConvergence},
    };
    // THEN each call returned (an exception would fail this test) with ok = false, its status,
    // a message naming the field, and no time
    for (const Case &c : cases) {
        EXPECT_FALSE(c.result.ok) << c.what;
        EXPECT_EQ(c.result.status, c.status) << c.what;
        EXPECT_NE(c.result.message.find(c.field), std::string::npos)
            << c.what << ": " << c.result.message;
        EXPECT_EQ(c.result.time_s, 0.0) << c.what;
    }
}

TEST(PlantTimeOptimal, PrintsTheBoundForTheThesisSteps) {
    // Orientation only (no golden): Table 4.2 (ROBSIM1) measured the thesis servo's completion
    // at 40.5 / 30.0 / 34.0 ms (X / Y / Z) for 1.00 in and 5.0 / 3.0 / 4.0 ms for 0.02 in;
    // "complete" there means |E| < VALMIN, not at rest, so a servo may even beat this bound on a
    // short step.
    const CartesianModel model;
    for (double inches : {1.0, 0.02}) {
        const double d = inches / model.ro();
        double t[kNumJoints];
        for (int joint = 0; joint < kNumJoints; ++joint) {
            const TimeOptimalMove mv = time_optimal_move(model, joint, kVsat, d);
            ASSERT_TRUE(mv.ok) << mv.message;
            t[joint] = mv.time_s;
        }
        std::printf("time-optimal bound, %.2f in (%.2f rad): X %.3f ms, Y %.3f ms, Z %.3f ms\n",
                    inches, d, 1e3 * t[0], 1e3 * t[1], 1e3 * t[2]);
        // The bound grows from Y (lightest, 0.0535) through Z (0.167) to X (0.301 oz-in-s^2).
        EXPECT_LT(t[kJointY], t[kJointZ]);
        EXPECT_LT(t[kJointZ], t[kJointX]);
    }
}

} // namespace
} // namespace pfr::plant
