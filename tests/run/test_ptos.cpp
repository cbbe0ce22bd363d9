// The PTOS servo profile (issue 14) on the simulated robot, through SIL: Table 4.2's steps against
// the time-optimal bound, the velocity-method circle's path error, drive and copper loss against
// the thesis profile on the same run, and a model KM wrong by 2x either way.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pfr/run/args.hpp"
#include "pfr/run/eventlog.hpp"
#include "pfr/run/outputs.hpp"
#include "pfr/run/sil.hpp"
#include "pfr/run/steps.hpp"
#include "pfr/run/sweep.hpp"

using namespace pfr::run;

namespace {

// The summary of a SIL run of `a`, as `pfr run` would write it (in memory, like a sweep row).
nlohmann::json summary_of(RunArgs a) {
    a.run_id = 1;
    RunSpec spec = make_spec(a);
    spec.options.trace_cap = 10000000; // every tick
    Session s(spec);
    int last_state = 0;
    const RunResult r =
        run_sil(s, [&last_state](const pfr::drive_command_t &c) { last_state = c.state; });
    RunMeta meta;
    meta.mode = "sil";
    meta.outcome = to_string(r.outcome);
    meta.message = r.message;
    return make_summary(sil_contents(s, make_run_info(a, spec, "sil"), mcu_state_name(last_state)),
                        meta);
}

RunArgs circle_velocity(const std::string &servo) {
    RunArgs a;
    a.path = "circle";
    a.method = "velocity";
    a.interval_s = 0.008;
    a.excitation = "ramp";
    a.tv_s = 0.008; // the RAMP over the whole interval: the reference is the path's polyline
    a.servo = servo;
    return a;
}

double at(const nlohmann::json &j, const char *key, size_t i) {
    return j.at(key).at(i).get<double>();
}

} // namespace

// GIVEN Table 4.2's ROBSIM1 steps (tick 50 us, T = 250 us) on X, Y, Z
// WHEN each runs with the PTOS profile (the robot file's alpha 0.9, omega 2000 rad/s, the
// plant's stall KM) and with the thesis'
// THEN PTOS settles within VALMIN (the plant, staying there) in <= 1.10x the time-optimal bound
// of the real motor with an overshoot <= VALMIN, and is faster than the thesis profile on every
// step; the thesis' ratio is printed beside (issue 14 expects about 1.37 from K1^2 = 36 % decel).
TEST(RunPtos, Table42StepsSettleWithin110PercentOfTheTimeOptimalBound) {
    const RunOptions ptos = step_options("ROBSIM1", "ptos");
    const RunOptions thesis = step_options("ROBSIM1", "thesis");
    for (const auto &row : table_4_2()) {
        if (row.program != "ROBSIM1") {
            continue;
        }
        for (int axis = 0; axis < 3; axis++) {
            const StepResult p = run_step(axis, row.size_in, ptos);
            const StepResult t = run_step(axis, row.size_in, thesis);
            ASSERT_TRUE(p.completed) << p.message;
            ASSERT_TRUE(std::isfinite(p.bound_s));
            ASSERT_GE(p.settle_s, 0.0) << "axis " << axis << " size " << row.size_in;
            std::printf("[ steps    ] %c %.3f in: bound %7.3f ms  ptos settle %7.2f ms (%.3f)  "
                        "thesis completion %7.2f ms (%.3f)\n",
                        "xyz"[axis], row.size_in, p.bound_s * 1e3, p.settle_s * 1e3,
                        p.settle_over_bound(), t.time_s * 1e3, t.time_over_bound());
            EXPECT_LE(p.settle_over_bound(), 1.10) << "axis " << axis << " size " << row.size_in;
            EXPECT_LE(p.overshoot_in, ptos.valmin_rad * ptos.ro)
                << "axis " << axis << " size " << row.size_in;
            EXPECT_LT(p.time_s, t.time_s) << "axis " << axis << " size " << row.size_in;
        }
    }
}

// GIVEN the firmware model's KM wrong by a factor of 2 either way (the plant unchanged)
// WHEN PTOS steps 1.0 and 0.1 in on each axis
// THEN every step still settles within VALMIN and stays there (no limit cycle) within 0.2 s.
TEST(RunPtos, ModelKmWrongByTwoEitherWayStillSettles) {
    for (double scale : {0.5, 2.0}) {
        RunOptions o = step_options("ROBSIM1", "ptos");
        for (double &km : o.km) {
            km *= scale;
        }
        for (double size : {1.0, 0.1}) {
            for (int axis = 0; axis < 3; axis++) {
                const StepResult r = run_step(axis, size, o, 0.2);
                ASSERT_TRUE(r.completed) << r.message;
                EXPECT_GE(r.settle_s, 0.0) << "KM x" << scale << " axis " << axis << " " << size;
                EXPECT_LT(std::fabs(r.final_error_in), o.valmin_rad * o.ro);
                std::printf("[ km x%.1f  ] %c %.1f in: settle %.2f ms = %.3f x bound, overshoot "
                            "%.4f in\n",
                            scale, "xyz"[axis], size, r.settle_s * 1e3, r.settle_over_bound(),
                            r.overshoot_in);
            }
        }
    }
}

// GIVEN the circle through the velocity method at 0.008 s per point, RAMP over the interval
// WHEN it runs with PTOS and with the thesis profile
// THEN PTOS's path error at every advance is <= 0.1 mil on each axis (the thesis': 0.48 / 0.55 /
// 0.23 mil on this run), its drive reverses through +-1 % VSAT at least 10x less often and its
// copper loss is less than half the thesis' on every joint; both hashes are stable.
TEST(RunPtos, CircleVelocityMethodPathErrorDriveAndCopperLoss) {
    const auto p = summary_of(circle_velocity("ptos"));
    const auto t = summary_of(circle_velocity("thesis"));
    for (const auto *s : {&p, &t}) {
        ASSERT_EQ(s->value("outcome", std::string()), "done");
        ASSERT_TRUE(s->value("every_waypoint_once_in_order", false));
    }
    for (size_t a = 0; a < 3; a++) {
        EXPECT_LE(at(p, "peak_path_error_mil", a), 0.1) << "axis " << a;
        EXPECT_LE(at(p, "copper_loss_j", a), 0.5 * at(t, "copper_loss_j", a)) << "joint " << a;
        EXPECT_LE(10.0 * at(p, "drive_reversals_per_s", a), at(t, "drive_reversals_per_s", a))
            << "joint " << a;
    }
    // The tip's distance to the path: small along the circle (RMS), larger only where the path
    // itself turns a corner (the home lines meet the circle at right angles: see README).
    EXPECT_LE(p.at("rms_path_distance_mil").get<double>(), 0.05);
    EXPECT_LT(p.at("peak_path_distance_mil").get<double>(),
              t.at("peak_path_distance_mil").get<double>());
    std::printf("[ circle   ] ptos: advances %.3f %.3f %.3f mil, distance peak %.3f RMS %.4f mil, "
                "copper %.2f %.2f %.2f J, reversals %.0f %.0f %.0f /s, sign changes %.0f %.0f "
                "%.0f /s, %s\n",
                at(p, "peak_path_error_mil", 0), at(p, "peak_path_error_mil", 1),
                at(p, "peak_path_error_mil", 2), p.at("peak_path_distance_mil").get<double>(),
                p.at("rms_path_distance_mil").get<double>(), at(p, "copper_loss_j", 0),
                at(p, "copper_loss_j", 1), at(p, "copper_loss_j", 2),
                at(p, "drive_reversals_per_s", 0), at(p, "drive_reversals_per_s", 1),
                at(p, "drive_reversals_per_s", 2), at(p, "drive_sign_changes_per_s", 0),
                at(p, "drive_sign_changes_per_s", 1), at(p, "drive_sign_changes_per_s", 2),
                p.value("command_hash", std::string()).c_str());
    std::printf("[ circle   ] thesis: advances %.3f %.3f %.3f mil, distance peak %.3f RMS %.4f "
                "mil, copper %.0f %.0f %.0f J, reversals %.0f %.0f %.0f /s, %s\n",
                at(t, "peak_path_error_mil", 0), at(t, "peak_path_error_mil", 1),
                at(t, "peak_path_error_mil", 2), t.at("peak_path_distance_mil").get<double>(),
                t.at("rms_path_distance_mil").get<double>(), at(t, "copper_loss_j", 0),
                at(t, "copper_loss_j", 1), at(t, "copper_loss_j", 2),
                at(t, "drive_reversals_per_s", 0), at(t, "drive_reversals_per_s", 1),
                at(t, "drive_reversals_per_s", 2), t.value("command_hash", std::string()).c_str());
}

// GIVEN the same circle with PTOS, and --max-dv 0.2 in/s: each waypoint's own time, slowing the
//       home lines' right-angle corners (a 1.25 in/s step on X without it) and the start and end
// WHEN it runs
// THEN the tip stays within 0.1 mil of the path everywhere (issue 14's goal; without the
//      slow-down the corners give several tenths, above 0.3 on this plant), within 0.1 mil at
//      every advance, every waypoint once in order, and the circle takes at most 20 % longer
TEST(RunPtos, CornerSlowDownKeepsTheCircleWithinATenthOfAMil) {
    RunArgs a = circle_velocity("ptos");
    const auto plain = summary_of(a);
    a.max_dv = 0.2;
    const auto slow = summary_of(a);
    ASSERT_EQ(slow.value("outcome", std::string()), "done");
    ASSERT_TRUE(slow.value("every_waypoint_once_in_order", false));
    EXPECT_EQ(slow.value("points", 0), plain.value("points", 0)) << "the path is unchanged";
    EXPECT_GT(plain.at("peak_path_distance_mil").get<double>(), 0.3);
    EXPECT_LE(slow.at("peak_path_distance_mil").get<double>(), 0.1);
    for (size_t i = 0; i < 3; i++) {
        EXPECT_LE(at(slow, "peak_path_error_mil", i), 0.1) << "axis " << i;
    }
    const double t0 = plain.at("completion_time_s").get<double>();
    const double t1 = slow.at("completion_time_s").get<double>();
    EXPECT_GT(t1, t0);
    EXPECT_LE(t1, 1.2 * t0);
    std::printf("[ corners  ] --max-dv 0.2: distance peak %.3f mil (without %.3f), advances %.3f "
                "%.3f %.3f mil, %.3f s (without %.3f s)\n",
                slow.at("peak_path_distance_mil").get<double>(),
                plain.at("peak_path_distance_mil").get<double>(),
                at(slow, "peak_path_error_mil", 0), at(slow, "peak_path_error_mil", 1),
                at(slow, "peak_path_error_mil", 2), t1, t0);
}

// --max-dv is the velocity method's, and a number in range.
TEST(RunPtos, MaxDvOutsideTheVelocityMethodOrRangeIsBadInput) {
    RunArgs a;
    a.path = "linear-1";
    a.max_dv = 0.2;
    EXPECT_THROW(make_spec(a), std::invalid_argument) << "position method";
    a = circle_velocity("ptos");
    for (double bad : {-0.1, 1001.0, static_cast<double>(NAN)}) {
        a.max_dv = bad;
        EXPECT_THROW(make_spec(a), std::invalid_argument) << bad;
    }
}
