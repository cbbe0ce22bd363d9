// SIL tests: Table 4.2 golden timings, closed-loop steps on every axis, flow-controlled streaming
// of long paths, determinism, and the circle's path error.
// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

#include "pfr/common/fixq.hpp"
#include "pfr/run/args.hpp"
#include "pfr/run/sil.hpp"
#include "pfr/run/steps.hpp"
#include "pfr/run/streamer.hpp"

using namespace pfr::run;

// Golden: Table 4.2 (Goodway 1987, Ch. IV.E, "DSL SINGLE RUN MODIFICATIONS"), ROBSIM1 rows,
// 18 values. Acceptance of issue 3: median |deviation| <= 10 %, every value within +-35 %.
TEST(RunSilGolden, Table42Robsim1WithinBounds) {
    std::vector<double> dev;
    for (const auto &row : table_4_2()) {
        if (row.program != "ROBSIM1") {
            continue;
        }
        for (int axis = 0; axis < 3; axis++) {
            const auto r = run_step(axis, row.size_in, program_options(row.program));
            ASSERT_TRUE(r.completed) << r.message;
            const double d = 100.0 * (r.time_s - row.thesis_s[axis]) / row.thesis_s[axis];
            std::printf("ROBSIM1 %5.2f %c: ours %6.2f ms thesis %6.2f ms (%+.1f %%)\n", row.size_in,
                        "xyz"[axis], r.time_s * 1e3, row.thesis_s[axis] * 1e3, d);
            EXPECT_LE(std::fabs(d), 35.0) << "size " << row.size_in << " axis " << axis;
            dev.push_back(std::fabs(d));
        }
    }
    ASSERT_EQ(dev.size(), 18u);
    std::sort(dev.begin(), dev.end());
    const double median = (dev[8] + dev[9]) / 2.0;
    EXPECT_LE(median, 10.0);
}

// GIVEN the robot at rest at the origin, WHEN one axis steps by +-0.005 .. 1.0 in (STEP, position
// method), THEN the sequencer completes, the tip never strays from the target by more than the
// step's length (the listing's assumption 1), and it ends within a few VALMIN of the target.
TEST(RunSilClosedLoop, StepsOnEveryAxisBothDirections) {
    const RunOptions o;
    const double valmin_in = o.valmin_rad * o.ro;
    for (int axis = 0; axis < 3; axis++) {
        for (double size : {0.005, 0.02, 0.1, 0.5, 1.0}) {
            for (double sign : {1.0, -1.0}) {
                const auto r = run_step(axis, sign * size, o);
                EXPECT_TRUE(r.completed) << r.message;
                EXPECT_LE(r.max_error_in, size + 1e-12) << "axis " << axis << " size " << size;
                EXPECT_LE(r.overshoot_in, size) << "axis " << axis << " size " << size;
                EXPECT_LT(std::fabs(r.final_error_in), 3 * valmin_in)
                    << "axis " << axis << " size " << sign * size;
                EXPECT_GT(r.time_s, 0.0);
            }
        }
    }
}

// With RAMP the reference only reaches the step's end after TV; E is small all along the ramp, so
// completion must wait for the end (it read 0 ms for steps under ~0.08 in before).
TEST(RunSilClosedLoop, RampCompletionNotBeforeTheRampEnds) {
    RunOptions o;
    o.excitation = Excitation::kRamp;
    for (int axis = 0; axis < 3; axis++) {
        for (double size : {0.005, 0.05, -0.05, 0.5}) {
            const auto r = run_step(axis, size, o);
            ASSERT_TRUE(r.completed) << r.message;
            EXPECT_GE(r.time_s, o.tv_s - o.tick_s) << "axis " << axis << " size " << size;
        }
    }
}

// With the listing's KM adaptation the step still completes (timings differ; off by default).
TEST(RunSilClosedLoop, KmAdaptationCompletes) {
    RunOptions o;
    o.adapt_km = true;
    for (int axis = 0; axis < 3; axis++) {
        const auto r = run_step(axis, 1.0, o);
        EXPECT_TRUE(r.completed) << r.message;
    }
}

// Source: issue 3's calibration of the listing (a double re-implementation, adaptation on): the
// Y axis' 1.0 step drops to "about 19 ms" (30 ms without). The listing recomputes
// A = SQRT(2*KM*VSAT) in DERIVATIVE, so the switching curve follows the adapted KM; with A held
// at the configured KM2 the step took 29.8 ms. Bounds: +-20 % of 19 ms.
TEST(RunSilClosedLoop, KmAdaptationSpeedsUpTheYStep) {
    RunOptions o;
    o.adapt_km = true;
    const auto r = run_step(1, 1.0, o);
    ASSERT_TRUE(r.completed) << r.message;
    std::printf("[ adapt    ] Y 1.0 step with KM adaptation: %.2f ms\n", r.time_s * 1e3);
    EXPECT_GT(r.time_s, 0.019 * 0.8);
    EXPECT_LT(r.time_s, 0.019 * 1.2);
}

namespace {
RunSpec circle_spec(Method m, Excitation e) {
    RunArgs a;
    a.path = "circle";
    a.method = m == Method::kPosition ? "position" : "velocity";
    a.excitation = e == Excitation::kStep ? "step" : "ramp";
    return make_spec(a);
}
} // namespace

// Sensor noise is seeded: the same seed gives the same command stream, another seed another one;
// the run still completes with every waypoint in order.
TEST(RunSil, SensorNoiseIsSeeded) {
    RunArgs a;
    a.path = "linear-1";
    a.encoder_counts = 8192;
    a.encoder_noise = 1e-4;
    a.tach_noise = 0.05;
    a.sensor_seed = 7;
    a.run_id = 5;
    const auto spec7 = make_spec(a);
    a.sensor_seed = 8;
    const auto spec8 = make_spec(a);
    Session s1(spec7), s2(spec7), s3(spec8);
    const auto r1 = run_sil(s1), r2 = run_sil(s2), r3 = run_sil(s3);
    for (const auto *r : {&r1, &r2, &r3}) {
        EXPECT_EQ(r->outcome, Outcome::kDone) << r->message;
    }
    EXPECT_EQ(r1.command_hash, r2.command_hash);
    EXPECT_NE(r1.command_hash, r3.command_hash);
    // and the encoder reading is on a count: a multiple of 2 pi / 8192 (within the q16 rounding)
    const double count = 2.0 * 3.14159265358979323846 / 8192.0;
    const double pos = pfr::fixq::to_double(s1.state_message().pos[0]);
    EXPECT_NEAR(pos / count, std::round(pos / count), 0.5 / 65536.0 / count + 1e-9);
}

// The same inputs give the same command stream: two SIL runs, identical hash.
TEST(RunSil, DeterministicCommandStream) {
    const auto spec = circle_spec(Method::kVelocity, Excitation::kRamp);
    Session a(spec), b(spec);
    const auto ra = run_sil(a), rb = run_sil(b);
    EXPECT_EQ(ra.outcome, Outcome::kDone) << ra.message;
    EXPECT_EQ(ra.command_hash, rb.command_hash);
    EXPECT_EQ(ra.ticks, rb.ticks);
}

// Circle, position method, STEP, VALMIN 0.001: completes, every waypoint once in order.
TEST(RunSil, CirclePositionStepCompletesInOrder) {
    Session s(circle_spec(Method::kPosition, Excitation::kStep));
    const auto r = run_sil(s);
    ASSERT_EQ(r.outcome, Outcome::kDone) << r.message;
    ASSERT_EQ(s.trace().advances.size(), s.spec().waypoints_in.size());
    for (size_t i = 0; i < s.trace().advances.size(); i++) {
        ASSERT_EQ(s.trace().advances[i].index, i);
    }
    const auto pe = s.peak_path_error_in();
    std::printf("circle peak path error [%.3f %.3f %.3f] mil\n", pe[0] * 1e3, pe[1] * 1e3,
                pe[2] * 1e3);
    // The position method bounds it by VALMIN*RO (0.5 mil) plus the model-to-motor gap.
    for (double e : pe) {
        EXPECT_LE(e, 1.0e-3);
    }
}

// Issue 5's goal, peak path error <= 0.6 mil per axis on the circle (position, STEP, VALMIN
// 0.001): with the listing's T = 250 us the Y axis reaches ~0.71 mil (the model-to-motor gap
// between resyncs; see the test above); resyncing every 150 us or faster meets it.
TEST(RunSil, CirclePathErrorWithinGoalWithFasterResync) {
    for (int divider : {1, 3}) {
        auto spec = circle_spec(Method::kPosition, Excitation::kStep);
        spec.options.sample_divider = divider;
        Session s(spec);
        const auto r = run_sil(s);
        ASSERT_EQ(r.outcome, Outcome::kDone) << r.message;
        const auto pe = s.peak_path_error_in();
        std::printf("T = %d us: circle peak path error [%.3f %.3f %.3f] mil\n", 50 * divider,
                    pe[0] * 1e3, pe[1] * 1e3, pe[2] * 1e3);
        for (double e : pe) {
            EXPECT_LE(e, 0.6e-3) << "sample divider " << divider;
        }
    }
}

// A long path (10^5 points) streams through the 64-entry FIFO: every point once, in order, no
// underrun, and no chunk ever exceeded the space the MCU reported.
TEST(RunSil, LongPathStreamsThroughSmallFifo) {
    RunSpec spec;
    spec.name = "long";
    const size_t n = 100000;
    for (size_t i = 0; i < n; i++) {
        const double x = 0.2 + 0.3 * std::sin(static_cast<double>(i) * 1e-3);
        spec.waypoints_in.push_back({x, 0.5, 0.5 + 1e-5 * static_cast<double>(i % 7)});
    }
    spec.options.method = Method::kVelocity;
    spec.options.interval_s = 2 * spec.options.tick_s;
    spec.options.start_in = spec.waypoints_in.front();
    spec.options.trace_cap = 1000;
    Session s(spec);
    const auto r = run_sil(s);
    ASSERT_EQ(r.outcome, Outcome::kDone) << r.message;
    EXPECT_EQ(s.trace().advances.size(), n);
    EXPECT_EQ(s.underrun_ticks(), 0u);
    EXPECT_LE(s.trace().samples.size(), 1000u);
}

// Streamer flow control: never more points in flight than the reported free space; re-sends what
// was not acknowledged, in order; an old report does not undo a newer one.
TEST(RunStreamer, FlowControlAndRetransmit) {
    std::vector<JointPoint> pts(100, JointPoint{1, 2, 3});
    Streamer st(pts, 7, 3, 64, 0.02);
    auto c0 = st.poll(0.0);
    ASSERT_EQ(c0.size(), 4u); // 64 free: four chunks of 16
    int sent = 0;
    for (const auto &c : c0) {
        sent += c.num_points;
        EXPECT_EQ(c.run_id, 7);
    }
    EXPECT_EQ(sent, 64);
    EXPECT_TRUE(st.poll(0.001).empty()); // nothing fits, nothing overdue
    st.on_report(10, 1, 32);             // chunks 0, 1 applied; 32 free after draining 0
    EXPECT_TRUE(st.poll(0.002).empty()); // 32 free - 32 in flight = 0
    st.on_report(20, 3, 16);             // all four applied, 16 free
    auto c1 = st.poll(0.003);
    ASSERT_EQ(c1.size(), 1u);
    EXPECT_EQ(c1[0].seq, 4);
    EXPECT_EQ(c1[0].first_index, 64);
    st.on_report(5, 0, 64); // stale snapshot: ignored
    EXPECT_EQ(st.acked(), 3);
    auto re = st.poll(0.03); // chunk 4 overdue: re-sent
    ASSERT_EQ(re.size(), 1u);
    EXPECT_EQ(re[0].seq, 4);
    EXPECT_EQ(st.retransmits(), 1u);
}
