// Sequencer (firmware/core/seq.c) and controller (ctl.c): methods, excitations, skips, faults.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "pfr/common/fixq.hpp"
extern "C" {
#include "ctl.h"
}

namespace {

using Wp = std::array<q16_t, CTL_MAX_JOINTS>;

q16_t fx(double v) {
    return pfr::fixq::from_double(v);
}

ctl_config_t make_cfg(seq_method_t m, seq_excitation_t x, uint32_t tv = 150u,
                      uint32_t tstep = 160u) {
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    cfg.method = static_cast<uint32_t>(m);
    cfg.excitation = static_cast<uint32_t>(x);
    cfg.tv_ticks = tv;
    cfg.tstep_ticks = tstep;
    return cfg;
}

// A sequencer driven directly: the test supplies |E| per joint, so "reached" is under its control.
struct Seq {
    seq_t s{};
    Wp ref{};
    seq_events_t ev{};
    explicit Seq(const ctl_config_t &cfg, const Wp &initial = Wp{}) {
        seq_init(&s, &cfg, initial.data());
    }
    seq_status_t push(const Wp &w) { return seq_push(&s, w.data()); }
    seq_status_t push_km(const Wp &w, const Wp &km) { return seq_push_km(&s, w.data(), km.data()); }
    Wp target_km() const { return Wp{s.target_km[0], s.target_km[1], s.target_km[2]}; }
    // Whether a waypoint with a KM became active since the last call (clears it, as ctl_tick does).
    bool take_km_new() {
        const bool k = s.km_new;
        s.km_new = false;
        return k;
    }
    // One tick with every |E| = err.
    void step(q16_t err) {
        const Wp e{err, err, err};
        seq_step(&s, e.data(), ref.data(), &ev);
    }
    void step_far() { step(Q16_MAX); }
    void step_near() { step(0); }
};

constexpr q16_t kValmin = 66; // the default VALMIN, 0.001 rad, in LSB

TEST(FwSeq, IdleHoldsTheInitialReference) {
    // GIVEN a sequencer with waypoints queued but not started
    Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP), Wp{fx(0.5), fx(-0.5), 7});
    ASSERT_EQ(q.push(Wp{1, 2, 3}), SEQ_OK);
    // WHEN it ticks
    for (int i = 0; i < 10; i++) {
        q.step_near();
        // THEN it holds the initial reference and reports nothing
        EXPECT_EQ(q.ref, (Wp{fx(0.5), fx(-0.5), 7}));
        EXPECT_EQ(q.ev.done_count, 0u);
        EXPECT_FALSE(q.ev.underrun);
        EXPECT_EQ(q.s.state, SEQ_IDLE);
    }
    EXPECT_EQ(q.s.active, SEQ_NONE);
}

TEST(FwSeq, PositionMethodStepAdvancesWhenEveryErrorIsBelowValmin) {
    // GIVEN the position method, STEP excitation and two waypoints
    Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP));
    const Wp w0{fx(1.0), fx(2.0), fx(-3.0)}, w1{fx(1.5), fx(2.0), fx(-2.0)};
    ASSERT_EQ(q.push(w0), SEQ_OK);
    ASSERT_EQ(q.push(w1), SEQ_OK);
    seq_start(&q.s);
    // WHEN it runs its first tick THEN the reference jumps to the first waypoint at once
    q.step_far();
    EXPECT_EQ(q.ref, w0);
    EXPECT_EQ(q.s.active, 0u);
    EXPECT_EQ(q.ev.done_count, 0u);
    // WHEN one joint is still at VALMIN (the test is strict) THEN it holds
    for (int i = 0; i < 50; i++) {
        const Wp e{0, kValmin, 0};
        seq_step(&q.s, e.data(), q.ref.data(), &q.ev);
        EXPECT_EQ(q.ref, w0);
        EXPECT_EQ(q.ev.done_count, 0u);
    }
    // WHEN every |E| < VALMIN THEN waypoint 0 is done and waypoint 1 applied in the same tick
    const Wp e{kValmin - 1, kValmin - 1, kValmin - 1};
    seq_step(&q.s, e.data(), q.ref.data(), &q.ev);
    EXPECT_EQ(q.ev.done_count, 1u);
    EXPECT_EQ(q.ev.done_first, 0u);
    EXPECT_EQ(q.ref, w1);
    EXPECT_EQ(q.s.active, 1u);
}

TEST(FwSeq, VelocityMethodAdvancesEveryTstepTicks) {
    // GIVEN the velocity method with TSTEP = 7 ticks and STEP excitation
    const uint32_t tstep = 7u;
    Seq q(make_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_STEP, 150u, tstep));
    std::vector<Wp> wps;
    for (int i = 0; i < 5; i++) {
        wps.push_back(Wp{fx(0.1 * (i + 1)), fx(-0.1 * (i + 1)), fx(0.01 * i)});
        ASSERT_EQ(q.push(wps.back()), SEQ_OK);
    }
    seq_end_of_path(&q.s);
    seq_start(&q.s);
    // WHEN it runs with errors that never close (the velocity method ignores them)
    std::vector<uint32_t> done_at;
    for (uint32_t t = 0; t < 100 && q.s.state != SEQ_DONE; t++) {
        q.step_far();
        // THEN waypoint i is the reference for exactly the ticks [i*7, i*7 + 7)
        if (q.s.state != SEQ_DONE) {
            EXPECT_EQ(q.ref, wps[t / tstep]) << "tick " << t;
        }
        for (uint32_t k = 0; k < q.ev.done_count; k++) {
            EXPECT_EQ(q.ev.done_first + k, done_at.size());
            done_at.push_back(t);
        }
    }
    ASSERT_EQ(done_at.size(), wps.size());
    for (uint32_t i = 0; i < done_at.size(); i++) {
        EXPECT_EQ(done_at[i], (i + 1) * tstep);
    }
    EXPECT_EQ(q.s.state, SEQ_DONE);
    EXPECT_EQ(q.ref, wps.back());
}

// Checks one ramp of n ticks from `from` to `to`, the first ramp tick being the next step(), with
// |E| = 0 throughout (so only the ramp can hold the position method). The first tick may complete
// the previous waypoint (prev_done, SEQ_NONE if none): that and nothing else is reported.
void check_ramp(Seq &q, const Wp &from, const Wp &to, uint32_t n, uint32_t prev_done) {
    for (uint32_t k = 1; k <= n; k++) {
        q.step_near();
        for (uint32_t j = 0; j < CTL_MAX_JOINTS; j++) {
            // ref_k within 1 LSB of from + k*delta/n: |n*(ref - from) - k*delta| < n
            const int64_t delta = static_cast<int64_t>(to[j]) - from[j];
            const int64_t dev =
                static_cast<int64_t>(n) * (static_cast<int64_t>(q.ref[j]) - from[j]) -
                static_cast<int64_t>(k) * delta;
            ASSERT_LT(std::llabs(dev), static_cast<long long>(n))
                << "joint " << j << " tick " << k << " of " << n << " delta " << delta;
        }
        if (k == n) {
            ASSERT_EQ(q.ref, to) << "lands exactly on the target at tick TV";
        }
        if (k == 1 && prev_done != SEQ_NONE) {
            ASSERT_EQ(q.ev.done_count, 1u);
            ASSERT_EQ(q.ev.done_first, prev_done);
        } else {
            ASSERT_EQ(q.ev.done_count, 0u) << "not done while ramping, tick " << k;
        }
    }
}

TEST(FwSeq, RampIsLinearWithinOneLsbAndLandsExactly) {
    // GIVEN the position method with RAMP excitation over several TV, seeded random deltas and
    //       the awkward ones (+-1, +-(n-1), +-n, +-(n+1) LSB, 0 or 1 LSB on a joint, the full
    //       +-2*pos_limit), all queued at once
    const uint64_t seed = 0x5e4f0101u;
    std::printf("[ seed     ] 0x%" PRIx64 "\n", seed);
    std::mt19937_64 rng(seed);
    for (uint32_t n : {1u, 2u, 3u, 7u, 150u, 1000u, 4097u}) {
        SCOPED_TRACE(n);
        const ctl_config_t cfg = make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_RAMP, n);
        const q16_t lim = cfg.pos_limit;
        std::uniform_int_distribution<q16_t> pos(-lim, lim);
        const int64_t nn = n;
        Wp prev{};
        std::vector<Wp> wps;
        for (int64_t d : {int64_t{1}, -nn + 1, nn, nn + 1, -nn - 1, -nn}) {
            // each a delta of d from the previous waypoint on joints 0 and 1
            prev = Wp{static_cast<q16_t>(prev[0] + d), static_cast<q16_t>(prev[1] - d),
                      static_cast<q16_t>(prev[2] + (d == 1 ? 0 : 1))};
            wps.push_back(prev);
        }
        wps.push_back(Wp{lim, -lim, 0});
        wps.push_back(Wp{-lim, lim, 1});
        for (int i = 0; i < 8; i++) {
            wps.push_back(Wp{pos(rng), pos(rng), pos(rng)});
        }
        Seq q(cfg);
        for (const Wp &w : wps) {
            ASSERT_EQ(q.push(w), SEQ_OK);
        }
        seq_end_of_path(&q.s);
        seq_start(&q.s);
        // WHEN they run and |E| is 0 throughout
        // THEN each ramp is the exact line, lands at tick TV, and the waypoint is done on the
        //      tick after (when the next ramp starts), never before
        Wp from{};
        for (uint32_t i = 0; i < wps.size(); i++) {
            check_ramp(q, from, wps[i], n, i == 0 ? SEQ_NONE : i - 1);
            from = wps[i];
        }
        q.step_near();
        EXPECT_EQ(q.ev.done_count, 1u);
        EXPECT_EQ(q.ev.done_first, wps.size() - 1);
        EXPECT_EQ(q.s.state, SEQ_DONE);
    }
}

// One waypoint at a time: each ramp starts from a finished one, and its completion tick stands
// alone (followed by an underrun) instead of sharing a tick with the next ramp's first step.
TEST(FwSeq, RampsChainFromTheCurrentReference) {
    const uint64_t seed = 0x5e4f0102u;
    std::printf("[ seed     ] 0x%" PRIx64 "\n", seed);
    std::mt19937_64 rng(seed);
    for (uint32_t n : {1u, 2u, 3u, 7u, 150u, 4097u}) {
        SCOPED_TRACE(n);
        // GIVEN the position method, RAMP over n ticks, and seeded random waypoints pushed one at
        //       a time (so each ramp starts from a finished one)
        ctl_config_t cfg = make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_RAMP, n);
        const q16_t lim = cfg.pos_limit;
        std::uniform_int_distribution<q16_t> pos(-lim, lim);
        Seq q(cfg);
        seq_start(&q.s);
        Wp from{};
        const int64_t nn = n;
        std::vector<Wp> wps = {Wp{1, -1, 0}, Wp{static_cast<q16_t>(nn), 0, -1},
                               Wp{static_cast<q16_t>(-nn + 1), static_cast<q16_t>(nn + 1), 0},
                               Wp{lim, -lim, lim}, Wp{-lim, lim, -lim}};
        for (int i = 0; i < 6; i++) {
            wps.push_back(Wp{pos(rng), pos(rng), pos(rng)});
        }
        q.step_near(); // nothing queued yet: underrun
        EXPECT_TRUE(q.ev.underrun);
        for (uint32_t i = 0; i < wps.size(); i++) {
            ASSERT_EQ(q.push(wps[i]), SEQ_OK);
            // WHEN it runs with |E| = 0
            // THEN the reference follows the line within 1 LSB and lands exactly at tick n
            check_ramp(q, from, wps[i], n, SEQ_NONE);
            // THEN it completes on the next tick, then waits (underrun)
            q.step_near();
            EXPECT_EQ(q.ev.done_count, 1u);
            EXPECT_EQ(q.ev.done_first, i);
            EXPECT_TRUE(q.ev.underrun);
            EXPECT_EQ(q.ref, wps[i]);
            from = wps[i];
        }
    }
}

TEST(FwSeq, LargestRampIsFreeOfOverflow) {
    // GIVEN the largest pos_limit ctl_init accepts (16000 rad) and a ramp across all of it
    ctl_config_t cfg = make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_RAMP, 3u);
    cfg.pos_limit = 16000 * Q16_ONE;
    const q16_t lim = cfg.pos_limit;
    Seq q(cfg, Wp{-lim, lim, 0});
    ASSERT_EQ(q.push(Wp{lim, -lim, lim}), SEQ_OK);
    seq_start(&q.s);
    // WHEN it ramps (UBSan aborts on any signed overflow)
    // THEN it stays on the line and lands exactly
    check_ramp(q, Wp{-lim, lim, 0}, Wp{lim, -lim, lim}, 3u, SEQ_NONE);
}

TEST(FwSeq, VelocityMethodRampRestartsFromTheCurrentReference) {
    // GIVEN the velocity method with TSTEP (4) shorter than TV (10)
    Seq q(make_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_RAMP, 10u, 4u));
    const Wp w0{1000, -1000, 0}, w1{0, 0, 500};
    ASSERT_EQ(q.push(w0), SEQ_OK);
    ASSERT_EQ(q.push(w1), SEQ_OK);
    seq_start(&q.s);
    // WHEN waypoint 0 has ramped for 4 ticks (400 of 1000 LSB) and waypoint 1 takes over
    for (int i = 0; i < 4; i++) {
        q.step_far();
    }
    const Wp mid = q.ref;
    EXPECT_EQ(mid, (Wp{400, -400, 0}));
    // THEN waypoint 0 is done and the new ramp goes from the current reference to waypoint 1
    q.step_far();
    EXPECT_EQ(q.ev.done_count, 1u);
    EXPECT_EQ(q.ev.done_first, 0u);
    EXPECT_EQ(q.ref, (Wp{360, -360, 50}));
}

TEST(FwSeq, RepeatedWaypointIsDoneInTheSameTick) {
    // GIVEN the position method and a path that repeats waypoints, starting with one equal to the
    //       initial position, and a near-repeat that differs by 1 LSB on one joint
    Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP), Wp{5, 6, 7});
    const Wp a{5, 6, 7}, b{100, 200, 300}, c{100, 200, 301};
    for (const Wp &w : {a, b, b, b, c}) {
        ASSERT_EQ(q.push(w), SEQ_OK);
    }
    seq_start(&q.s);
    // WHEN the first tick runs
    q.step_far();
    // THEN waypoint 0 (= initial) is done at once and waypoint 1 applied in that same tick
    EXPECT_EQ(q.ev.done_first, 0u);
    EXPECT_EQ(q.ev.done_count, 1u);
    EXPECT_EQ(q.ref, b);
    EXPECT_EQ(q.s.active, 1u);
    // WHEN waypoint 1 is reached
    q.step_far();
    EXPECT_EQ(q.ev.done_count, 0u);
    q.step_near();
    // THEN 1 and its two repeats (2, 3) are done in one tick, in order, and 4 is applied
    EXPECT_EQ(q.ev.done_first, 1u);
    EXPECT_EQ(q.ev.done_count, 3u);
    EXPECT_EQ(q.ref, c);
    EXPECT_EQ(q.s.active, 4u);
    // WHEN the 1-LSB move is reached with end of path THEN it is done and the run is DONE
    seq_end_of_path(&q.s);
    q.step_near();
    EXPECT_EQ(q.ev.done_first, 4u);
    EXPECT_EQ(q.ev.done_count, 1u);
    EXPECT_EQ(q.s.state, SEQ_DONE);
    EXPECT_EQ(q.ref, c);
}

TEST(FwSeq, RepeatAtTheEndOfThePathFinishesAtOnce) {
    // GIVEN the path ends with two repeats of its last waypoint
    Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_RAMP, 5u));
    const Wp b{100, 200, 300};
    for (int i = 0; i < 3; i++) {
        ASSERT_EQ(q.push(b), SEQ_OK);
    }
    seq_end_of_path(&q.s);
    seq_start(&q.s);
    for (int i = 0; i < 5; i++) {
        q.step_near();
        EXPECT_EQ(q.s.state, SEQ_RUNNING);
    }
    // WHEN the last ramp is done
    q.step_near();
    // THEN all three are reported in that one tick and the run is DONE
    EXPECT_EQ(q.ev.done_first, 0u);
    EXPECT_EQ(q.ev.done_count, 3u);
    EXPECT_EQ(q.s.state, SEQ_DONE);
}

TEST(FwSeq, UnderrunHoldsTheReferenceAndResumes) {
    // GIVEN the position method with one waypoint queued
    Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP));
    const Wp w0{10, 20, 30}, w1{-10, -20, -30};
    ASSERT_EQ(q.push(w0), SEQ_OK);
    seq_start(&q.s);
    q.step_far();
    EXPECT_FALSE(q.ev.underrun);
    // WHEN it is reached and the FIFO is empty (path not ended)
    q.step_near();
    EXPECT_EQ(q.ev.done_count, 1u);
    EXPECT_TRUE(q.ev.underrun);
    // THEN it holds the reference, flags underrun every tick, invents nothing, reports no advance
    for (int i = 0; i < 25; i++) {
        i % 2 ? q.step_near() : q.step_far();
        EXPECT_TRUE(q.ev.underrun);
        EXPECT_EQ(q.ev.done_count, 0u);
        EXPECT_EQ(q.ref, w0);
        EXPECT_EQ(q.s.active, 0u);
        EXPECT_EQ(q.s.state, SEQ_RUNNING);
    }
    EXPECT_EQ(q.s.underruns, 26u);
    // WHEN a waypoint arrives THEN it is applied on the next tick and the flag clears
    ASSERT_EQ(q.push(w1), SEQ_OK);
    q.step_far();
    EXPECT_FALSE(q.ev.underrun);
    EXPECT_EQ(q.ev.done_count, 0u);
    EXPECT_EQ(q.ref, w1);
    EXPECT_EQ(q.s.active, 1u);
}

TEST(FwSeq, DoneAfterEndOfPathHoldsAndRefusesPushes) {
    // GIVEN one waypoint and end of path
    Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP));
    const Wp w0{10, 20, 30};
    ASSERT_EQ(q.push(w0), SEQ_OK);
    seq_end_of_path(&q.s);
    // THEN pushes after end of path are refused (without a fault)
    EXPECT_EQ(q.push(w0), SEQ_ERR_STATE);
    EXPECT_EQ(q.s.state, SEQ_IDLE);
    seq_start(&q.s);
    q.step_far();
    EXPECT_EQ(q.s.state, SEQ_RUNNING);
    // WHEN it is reached
    q.step_near();
    // THEN it is done, the state is DONE (no underrun), and it stays so holding the reference
    EXPECT_EQ(q.ev.done_count, 1u);
    EXPECT_FALSE(q.ev.underrun);
    EXPECT_EQ(q.s.state, SEQ_DONE);
    for (int i = 0; i < 10; i++) {
        q.step_far();
        EXPECT_EQ(q.s.state, SEQ_DONE);
        EXPECT_EQ(q.ref, w0);
        EXPECT_EQ(q.ev.done_count, 0u);
        EXPECT_FALSE(q.ev.underrun);
    }
    EXPECT_EQ(q.push(w0), SEQ_ERR_STATE);
}

// Velocity method with TV > TSTEP: the last waypoint is "done" after TSTEP ticks, mid-ramp, and
// the run goes DONE. seq_step then no longer advances the ramps (they only tick while RUNNING), so
// the held reference stays where the ramp was cut: a point that is not the last waypoint (seq.h:
// "DONE: last waypoint completed: holds it"). Fails with the current core.
TEST(FwSeq, DoneAfterVelocityRampHoldsTheLastWaypoint) {
    // GIVEN the velocity method, TSTEP 4 ticks, RAMP over TV 10 ticks, one waypoint, end of path
    Seq q(make_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_RAMP, 10u, 4u));
    const Wp w0{1000, -1000, 0};
    ASSERT_EQ(q.push(w0), SEQ_OK);
    seq_end_of_path(&q.s);
    seq_start(&q.s);
    // WHEN it runs well past TV
    for (int i = 0; i < 40; i++) {
        q.step_far();
    }
    // THEN it is DONE and holds the last waypoint (actual: {500, -500, 0}, 5 of 10 ramp ticks)
    EXPECT_EQ(q.s.state, SEQ_DONE);
    EXPECT_EQ(q.ref, w0);
}

TEST(FwSeq, EndOfPathWhileWaitingFinishes) {
    // GIVEN a run waiting on an empty FIFO
    Seq q(make_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_STEP, 150u, 2u));
    ASSERT_EQ(q.push(Wp{1, 1, 1}), SEQ_OK);
    seq_start(&q.s);
    for (int i = 0; i < 5; i++) {
        q.step_far();
    }
    EXPECT_TRUE(q.ev.underrun);
    // WHEN the host ends the path THEN the next tick is DONE
    seq_end_of_path(&q.s);
    q.step_far();
    EXPECT_EQ(q.s.state, SEQ_DONE);
    EXPECT_FALSE(q.ev.underrun);
}

// Long seeded random path, all four method/excitation combinations: random flow control (so the
// FIFO wraps and underruns happen), repeats and 1-LSB near-repeats, random |E|.
void long_random_path(seq_method_t m, seq_excitation_t x, uint64_t seed) {
    std::printf("[ seed     ] 0x%" PRIx64 " (method %d, excitation %d)\n", seed, m, x);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    // GIVEN a path of N waypoints streamed in random chunks
    const uint32_t n_wp = 3000u;
    ctl_config_t cfg = make_cfg(m, x, 6u, 4u);
    const q16_t lim = cfg.pos_limit;
    std::uniform_int_distribution<q16_t> step(-5000, 5000);
    std::vector<Wp> wps;
    Wp prev{};
    for (uint32_t i = 0; i < n_wp; i++) {
        Wp w = prev;
        const double r = u(rng);
        if (r < 0.2) {
            // repeat
        } else if (r < 0.25) {
            w[static_cast<size_t>(i % 3)] += (u(rng) < 0.5 ? 1 : -1);
        } else {
            for (q16_t &v : w) {
                v = std::clamp<q16_t>(v + step(rng), -lim, lim);
            }
        }
        wps.push_back(w);
        prev = w;
    }
    Seq q(cfg);
    seq_start(&q.s);
    // WHEN it runs until DONE
    uint32_t next_push = 0;
    std::vector<uint32_t> done;
    long underrun_ticks = 0;
    Wp ramp_from{};
    uint32_t last_active = SEQ_NONE;
    Wp last_ref{};
    long stall = 0; // ticks the link stays silent
    for (long t = 0; t < 400000 && q.s.state != SEQ_DONE; t++) {
        if (stall > 0) {
            stall--;
        } else if (u(rng) < 0.01) {
            stall = static_cast<long>(u(rng) * 400.0);
        } else if (u(rng) < 0.15) { // a chunk arrives
            uint32_t k = static_cast<uint32_t>(u(rng) * 80.0);
            while (k-- > 0 && next_push < n_wp && seq_free(&q.s) > 0) {
                ASSERT_EQ(q.push(wps[next_push]), SEQ_OK);
                next_push++;
            }
            if (next_push == n_wp) {
                seq_end_of_path(&q.s);
            }
        }
        q.step(u(rng) < 0.3 ? kValmin - 1 : kValmin);
        ASSERT_NE(q.s.state, SEQ_FAULT);
        for (uint32_t k = 0; k < q.ev.done_count; k++) {
            done.push_back(q.ev.done_first + k);
        }
        underrun_ticks += q.ev.underrun ? 1 : 0;
        // THEN the reference is never invented: it is the initial one before any waypoint, on a
        //      ramp between the previous reference and the active waypoint, or that waypoint
        if (q.s.active != last_active) {
            ramp_from = last_ref;
            last_active = q.s.active;
        }
        if (q.s.active == SEQ_NONE) {
            ASSERT_EQ(q.ref, Wp{});
        } else {
            ASSERT_LT(q.s.active, next_push);
            const Wp &tgt = wps[q.s.active];
            for (size_t j = 0; j < CTL_MAX_JOINTS; j++) {
                if (x == SEQ_EXC_STEP || q.s.ramp[j].left == 0u) {
                    ASSERT_EQ(q.ref[j], tgt[j]) << "tick " << t;
                } else {
                    ASSERT_GE(q.ref[j], std::min(ramp_from[j], tgt[j])) << "tick " << t;
                    ASSERT_LE(q.ref[j], std::max(ramp_from[j], tgt[j])) << "tick " << t;
                }
            }
        }
        last_ref = q.ref;
    }
    // THEN it ends DONE, and the completions are 0..N-1, each exactly once, in order
    ASSERT_EQ(q.s.state, SEQ_DONE);
    ASSERT_EQ(done.size(), n_wp);
    for (uint32_t i = 0; i < n_wp; i++) {
        ASSERT_EQ(done[i], i);
    }
    EXPECT_GT(underrun_ticks, 0) << "the random flow control should starve the FIFO sometimes";
    EXPECT_EQ((Wp{q.s.target[0], q.s.target[1], q.s.target[2]}), wps.back());
    if (!(m == SEQ_METHOD_VELOCITY && x == SEQ_EXC_RAMP)) { // see DoneAfterVelocityRamp...
        EXPECT_EQ(q.ref, wps.back());
    }
}

TEST(FwSeq, LongRandomPathPositionStep) {
    long_random_path(SEQ_METHOD_POSITION, SEQ_EXC_STEP, 0x5e4f0201u);
}
TEST(FwSeq, LongRandomPathPositionRamp) {
    long_random_path(SEQ_METHOD_POSITION, SEQ_EXC_RAMP, 0x5e4f0202u);
}
TEST(FwSeq, LongRandomPathVelocityStep) {
    long_random_path(SEQ_METHOD_VELOCITY, SEQ_EXC_STEP, 0x5e4f0203u);
}
TEST(FwSeq, LongRandomPathVelocityRamp) {
    long_random_path(SEQ_METHOD_VELOCITY, SEQ_EXC_RAMP, 0x5e4f0204u);
}

TEST(FwSeq, PushIntoFullFifoFaults) {
    // GIVEN a FIFO filled to SEQ_FIFO_LEN
    Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP));
    for (int i = 0; i < SEQ_FIFO_LEN; i++) {
        ASSERT_EQ(q.push(Wp{i, i, i}), SEQ_OK) << i;
    }
    EXPECT_EQ(seq_free(&q.s), 0u);
    // WHEN one more is pushed
    // THEN it is refused, and the run faults with FIFO_OVERFLOW (the point would be lost)
    EXPECT_EQ(q.push(Wp{1, 1, 1}), SEQ_ERR_FULL);
    EXPECT_EQ(q.s.state, SEQ_FAULT);
    EXPECT_EQ(q.s.fault, SEQ_FAULT_FIFO_OVERFLOW);
    EXPECT_EQ(q.push(Wp{1, 1, 1}), SEQ_ERR_STATE);
}

TEST(FwSeq, APauseKeepsTakingWaypointsAndResumeRunsThemInOrder) {
    // GIVEN a running sequencer on waypoint 0, then paused by an EXTERNAL fault (watchdog, STOP)
    Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP));
    ASSERT_EQ(q.push(Wp{10, 10, 10}), SEQ_OK);
    seq_start(&q.s);
    q.step_far();
    seq_set_fault(&q.s, SEQ_FAULT_EXTERNAL);
    // WHEN three more arrive during the pause THEN they are queued
    for (int i = 1; i <= 3; i++) {
        EXPECT_EQ(q.push(Wp{10 * (i + 1), 0, 0}), SEQ_OK) << i;
    }
    EXPECT_EQ(q.s.pushed, 4u);
    // WHEN the run resumes THEN waypoints 0..3 complete once each, in order
    ASSERT_TRUE(seq_resume(&q.s));
    std::vector<uint32_t> done;
    for (int i = 0; i < 10; i++) {
        q.step_near();
        for (uint32_t k = 0; k < q.ev.done_count; k++) {
            done.push_back(q.ev.done_first + k);
        }
    }
    EXPECT_EQ(done, (std::vector<uint32_t>{0, 1, 2, 3}));
}

TEST(FwSeq, OverflowOrRangeDuringAPauseIsFinal) {
    for (bool overflow : {true, false}) {
        // GIVEN a paused sequencer (EXTERNAL fault), full when testing overflow
        Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP));
        seq_set_fault(&q.s, SEQ_FAULT_EXTERNAL);
        if (overflow) {
            for (int i = 0; i < SEQ_FIFO_LEN; i++) {
                ASSERT_EQ(q.push(Wp{i, i, i}), SEQ_OK) << i;
            }
        }
        // WHEN one more, or one beyond pos_limit, is pushed
        const seq_status_t st = q.push(overflow ? Wp{1, 1, 1} : Wp{0, Q16_MAX, 0});
        // THEN it is refused with the final fault, which resume does not clear
        EXPECT_EQ(st, overflow ? SEQ_ERR_FULL : SEQ_ERR_RANGE);
        EXPECT_EQ(q.s.fault, overflow ? SEQ_FAULT_FIFO_OVERFLOW : SEQ_FAULT_WAYPOINT_RANGE);
        EXPECT_FALSE(seq_resume(&q.s));
        EXPECT_EQ(q.s.state, SEQ_FAULT);
        EXPECT_EQ(q.push(Wp{1, 1, 1}), SEQ_ERR_STATE);
    }
}

TEST(FwSeq, WaypointOutOfRangeFaults) {
    const ctl_config_t cfg = make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP);
    const q16_t lim = cfg.pos_limit;
    for (size_t j = 0; j < CTL_MAX_JOINTS; j++) {
        for (int sgn : {1, -1}) {
            // GIVEN a sequencer: exactly +-pos_limit is accepted
            Seq q(cfg);
            Wp ok{};
            ok[j] = sgn * lim;
            EXPECT_EQ(q.push(ok), SEQ_OK);
            // WHEN a waypoint 1 LSB beyond it is pushed THEN WAYPOINT_RANGE fault
            Wp bad{};
            bad[j] = sgn * (lim + 1);
            EXPECT_EQ(q.push(bad), SEQ_ERR_RANGE);
            EXPECT_EQ(q.s.state, SEQ_FAULT);
            EXPECT_EQ(q.s.fault, SEQ_FAULT_WAYPOINT_RANGE);
            // and the faulted run refuses everything after
            EXPECT_EQ(q.push(ok), SEQ_ERR_STATE);
        }
    }
}

// ---- Scheduled model KM (seq_push_km) ----

TEST(FwSeqKm, EachKmBecomesActiveWithItsOwnWaypoint) {
    // GIVEN the position method, STEP, and four waypoints: one with a KM on every joint, one
    //       pushed without KM (seq_push), one with NULL, one with a KM on joint 1 only
    Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP));
    const Wp w0{100, 200, 300}, w1{-100, 0, 5}, w2{7, 8, 9}, w3{70, 80, 90};
    const Wp k0{fx(10.0), fx(20.5), 1000 * Q16_ONE}, k3{0, fx(33.25), 0};
    ASSERT_EQ(q.push_km(w0, k0), SEQ_OK);
    ASSERT_EQ(q.push(w1), SEQ_OK);
    ASSERT_EQ(seq_push_km(&q.s, w2.data(), nullptr), SEQ_OK);
    ASSERT_EQ(q.push_km(w3, k3), SEQ_OK);
    // THEN each FIFO entry holds its own KM (NULL and seq_push store zeros)
    EXPECT_EQ((Wp{q.s.fifo_km[0][0], q.s.fifo_km[0][1], q.s.fifo_km[0][2]}), k0);
    EXPECT_EQ((Wp{q.s.fifo_km[1][0], q.s.fifo_km[1][1], q.s.fifo_km[1][2]}), Wp{});
    EXPECT_EQ((Wp{q.s.fifo_km[2][0], q.s.fifo_km[2][1], q.s.fifo_km[2][2]}), Wp{});
    EXPECT_EQ((Wp{q.s.fifo_km[3][0], q.s.fifo_km[3][1], q.s.fifo_km[3][2]}), k3);
    // WHEN nothing has run yet THEN no KM is active
    EXPECT_FALSE(q.take_km_new());
    EXPECT_EQ(q.target_km(), Wp{});
    seq_start(&q.s);
    // WHEN waypoint 0 becomes active THEN its KM is the target KM and km_new is set
    q.step_far();
    EXPECT_EQ(q.s.active, 0u);
    EXPECT_TRUE(q.take_km_new());
    EXPECT_EQ(q.target_km(), k0);
    // WHEN it is not reached THEN km_new is not raised again
    q.step_far();
    EXPECT_FALSE(q.take_km_new());
    // WHEN waypoints 1 and 2 (no KM) become active THEN the target KM is zero, km_new stays clear
    for (uint32_t i = 1; i <= 2; i++) {
        q.step_near();
        EXPECT_EQ(q.s.active, i);
        EXPECT_FALSE(q.take_km_new()) << i;
        EXPECT_EQ(q.target_km(), Wp{}) << i;
    }
    // WHEN waypoint 3 (KM on joint 1 only) becomes active THEN km_new, with 0 on joints 0 and 2
    q.step_near();
    EXPECT_EQ(q.s.active, 3u);
    EXPECT_EQ(q.ref, w3);
    EXPECT_TRUE(q.take_km_new());
    EXPECT_EQ(q.target_km(), k3);
}

TEST(FwSeqKm, ARepeatOfTheCurrentTargetAppliesNoKm) {
    // GIVEN the path a (KM ka), a again (KM kb: a repeat, done at once), b (no KM), b again (KM
    //       kb), and first a waypoint equal to the initial position with a KM
    const Wp init{5, 6, 7}, a{100, 200, 300}, b{-1, -2, -3};
    const Wp ka{fx(50.0), fx(60.0), fx(70.0)}, kb{fx(1.5), fx(2.5), fx(3.5)};
    Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP), init);
    ASSERT_EQ(q.push_km(init, kb), SEQ_OK);
    ASSERT_EQ(q.push_km(a, ka), SEQ_OK);
    ASSERT_EQ(q.push_km(a, kb), SEQ_OK);
    ASSERT_EQ(q.push(b), SEQ_OK);
    ASSERT_EQ(q.push_km(b, kb), SEQ_OK);
    seq_start(&q.s);
    // WHEN the first tick runs THEN the repeat of the initial position is done without its KM and
    //      waypoint 1 is applied with ka
    q.step_far();
    EXPECT_EQ(q.ev.done_first, 0u);
    EXPECT_EQ(q.ev.done_count, 1u);
    EXPECT_EQ(q.s.active, 1u);
    EXPECT_TRUE(q.take_km_new());
    EXPECT_EQ(q.target_km(), ka);
    // WHEN a is reached THEN its repeat (kb) is done in the same tick without applying kb, and b
    //      (no KM) is applied: nothing new, target KM 0
    q.step_near();
    EXPECT_EQ(q.ev.done_first, 1u);
    EXPECT_EQ(q.ev.done_count, 2u);
    EXPECT_EQ(q.s.active, 3u);
    EXPECT_FALSE(q.take_km_new());
    EXPECT_EQ(q.target_km(), Wp{});
    // WHEN b is reached THEN its repeat with kb is done at once, without km_new, and the run waits
    q.step_near();
    EXPECT_EQ(q.ev.done_first, 3u);
    EXPECT_EQ(q.ev.done_count, 2u);
    EXPECT_TRUE(q.ev.underrun);
    EXPECT_FALSE(q.take_km_new());
    EXPECT_EQ(q.target_km(), Wp{});
}

TEST(FwSeqKm, KmOutsideZeroToThousandIsARangeFault) {
    const ctl_config_t cfg = make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP);
    const Wp w{1, 2, 3};
    for (size_t j = 0; j < CTL_MAX_JOINTS; j++) {
        for (q16_t bad : {q16_t{-1}, Q16_MIN, 1000 * Q16_ONE + 1, Q16_MAX}) {
            // GIVEN a sequencer: KM 0 and exactly 1000 are accepted on every joint
            Seq q(cfg);
            Wp ok{};
            ok[j] = 1000 * Q16_ONE;
            EXPECT_EQ(q.push_km(w, Wp{}), SEQ_OK);
            EXPECT_EQ(q.push_km(w, ok), SEQ_OK);
            // WHEN a KM just outside [0, 1000] (or far outside) is pushed on joint j
            Wp k{};
            k[j] = bad;
            // THEN WAYPOINT_RANGE fault, the point is not queued, and everything after is refused
            EXPECT_EQ(q.push_km(w, k), SEQ_ERR_RANGE) << j << " " << bad;
            EXPECT_EQ(q.s.state, SEQ_FAULT);
            EXPECT_EQ(q.s.fault, SEQ_FAULT_WAYPOINT_RANGE);
            EXPECT_EQ(q.s.count, 2u);
            EXPECT_EQ(q.s.pushed, 2u);
            EXPECT_EQ(q.push_km(w, ok), SEQ_ERR_STATE);
        }
    }
}

TEST(FwSeqKm, KmRangeFaultDuringAPauseIsFinal) {
    // GIVEN a running sequencer paused by an EXTERNAL fault (which still takes waypoints)
    Seq q(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP));
    ASSERT_EQ(q.push(Wp{10, 10, 10}), SEQ_OK);
    seq_start(&q.s);
    q.step_far();
    seq_set_fault(&q.s, SEQ_FAULT_EXTERNAL);
    ASSERT_EQ(q.push_km(Wp{20, 0, 0}, Wp{0, fx(5.0), 0}), SEQ_OK);
    // WHEN a waypoint in range with a KM above 1000 is pushed
    EXPECT_EQ(q.push_km(Wp{30, 0, 0}, Wp{0, 0, 1000 * Q16_ONE + 1}), SEQ_ERR_RANGE);
    // THEN the fault is WAYPOINT_RANGE, which resume does not clear, and no more are taken
    EXPECT_EQ(q.s.state, SEQ_FAULT);
    EXPECT_EQ(q.s.fault, SEQ_FAULT_WAYPOINT_RANGE);
    EXPECT_FALSE(seq_resume(&q.s));
    EXPECT_EQ(q.s.state, SEQ_FAULT);
    EXPECT_EQ(q.push_km(Wp{40, 0, 0}, Wp{}), SEQ_ERR_STATE);
    // (the same with a negative KM)
    Seq p(make_cfg(SEQ_METHOD_POSITION, SEQ_EXC_STEP));
    seq_set_fault(&p.s, SEQ_FAULT_EXTERNAL);
    EXPECT_EQ(p.push_km(Wp{1, 1, 1}, Wp{-1, 0, 0}), SEQ_ERR_RANGE);
    EXPECT_EQ(p.s.fault, SEQ_FAULT_WAYPOINT_RANGE);
    EXPECT_FALSE(seq_resume(&p.s));
}

TEST(FwSeqKm, FifoWrapAroundKeepsEachKmWithItsWaypoint) {
    // GIVEN the velocity method with TSTEP 1 (one waypoint per tick), 4 FIFO lengths of distinct
    //       waypoints, each with a KM derived from its index (every third without KM), and the
    //       FIFO kept nearly full so its head and tail wrap several times
    Seq q(make_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_STEP, 150u, 1u));
    const uint32_t n = 4u * SEQ_FIFO_LEN + 5u;
    auto wp_of = [](uint32_t i) {
        const q16_t v = static_cast<q16_t>(i + 1u);
        return Wp{v, -v, 2 * v};
    };
    auto km_of = [](uint32_t i) {
        if (i % 3u == 2u) {
            return Wp{};
        }
        const q16_t v = static_cast<q16_t>((i + 1u) * 1000u);
        return Wp{v, v + 1, i % 3u == 1u ? 0 : v + 2};
    };
    uint32_t next = 0;
    auto fill = [&]() {
        while (next < n && seq_free(&q.s) > 0u) {
            const Wp k = km_of(next);
            ASSERT_EQ(k == Wp{} ? q.push(wp_of(next)) : q.push_km(wp_of(next), k), SEQ_OK);
            if (++next == n) {
                seq_end_of_path(&q.s);
            }
        }
    };
    fill();
    seq_start(&q.s);
    uint32_t seen = 0;
    // WHEN it runs, topping the FIFO up every tick
    for (uint32_t t = 0; t < 2u * n && q.s.state != SEQ_DONE; t++) {
        q.step_far();
        fill();
        if (q.s.state == SEQ_DONE) {
            break;
        }
        // THEN every tick a new waypoint is active, and its target KM (and km_new) are its own
        ASSERT_EQ(q.s.active, t) << "tick " << t;
        ASSERT_EQ(q.ref, wp_of(t)) << "tick " << t;
        ASSERT_EQ(q.target_km(), km_of(t)) << "waypoint " << t;
        ASSERT_EQ(q.take_km_new(), km_of(t) != Wp{}) << "waypoint " << t;
        seen++;
    }
    EXPECT_EQ(seen, n);
    EXPECT_EQ(q.s.state, SEQ_DONE);
}

// ---- Timed waypoints (seq_push_timed: each waypoint's own time, issue 14's corners) ----

TEST(FwSeqTimed, EachWaypointLastsItsOwnTicksAndZeroMeansTstep) {
    // GIVEN the velocity method, STEP, TSTEP = 7, and waypoints with times 3, 0 (the default),
    //       12, 1 and 7 ticks (1 tick: the shortest; a time equal to TSTEP)
    const uint32_t tstep = 7u;
    Seq q(make_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_STEP, 150u, tstep));
    const std::vector<uint32_t> ticks{3u, 0u, 12u, 1u, 7u};
    std::vector<Wp> wps;
    for (size_t i = 0; i < ticks.size(); i++) {
        wps.push_back(Wp{fx(0.1 * static_cast<double>(i + 1)), 0, fx(-0.02)});
        ASSERT_EQ(seq_push_timed(&q.s, wps.back().data(), nullptr, ticks[i]), SEQ_OK);
    }
    seq_end_of_path(&q.s);
    seq_start(&q.s);
    // WHEN it runs
    std::vector<uint32_t> done_at;
    for (uint32_t t = 0; t < 200 && q.s.state != SEQ_DONE; t++) {
        q.step_far();
        for (uint32_t k = 0; k < q.ev.done_count; k++) {
            EXPECT_EQ(q.ev.done_first + k, done_at.size());
            done_at.push_back(t);
        }
    }
    // THEN waypoint i is done its own time after the one before (0: TSTEP), in order
    ASSERT_EQ(done_at.size(), ticks.size());
    uint32_t expect = 0u;
    for (size_t i = 0; i < ticks.size(); i++) {
        expect += ticks[i] == 0u ? tstep : ticks[i];
        EXPECT_EQ(done_at[i], expect) << "waypoint " << i;
    }
    EXPECT_EQ(q.ref, wps.back());
}

TEST(FwSeqTimed, ATimedRampIsScaledLikeItsTime) {
    // GIVEN the velocity method, RAMP with TV = 150 and TSTEP = 160 (the thesis' circle), and
    //       waypoints timed 320 (twice TSTEP: the ramp takes 300), 80 (75), 161 (150 * 161 / 160
    //       = 150.9: 150, rounded down), 0 (the configured 150)
    Seq q(make_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_RAMP, 150u, 160u));
    const Wp w0{fx(1.0), fx(-2.0), 3}, w1{fx(1.5), fx(-2.5), -300}, w2{0, 0, 0}, w3{fx(0.25), 1, 2};
    ASSERT_EQ(seq_push_timed(&q.s, w0.data(), nullptr, 320u), SEQ_OK);
    ASSERT_EQ(seq_push_timed(&q.s, w1.data(), nullptr, 80u), SEQ_OK);
    ASSERT_EQ(seq_push_timed(&q.s, w2.data(), nullptr, 161u), SEQ_OK);
    ASSERT_EQ(seq_push_timed(&q.s, w3.data(), nullptr, 0u), SEQ_OK);
    seq_end_of_path(&q.s);
    seq_start(&q.s);
    // THEN each ramp is linear within one LSB, lands exactly at its scaled length, and holds
    //      there until the waypoint's time is up
    const struct {
        Wp from, to;
        uint32_t ramp, time;
    } leg[] = {
        {Wp{}, w0, 300u, 320u}, {w0, w1, 75u, 80u}, {w1, w2, 150u, 161u}, {w2, w3, 150u, 160u}};
    uint32_t prev = SEQ_NONE;
    for (uint32_t i = 0; i < 4u; i++) {
        check_ramp(q, leg[i].from, leg[i].to, leg[i].ramp, prev);
        for (uint32_t k = leg[i].ramp; k < leg[i].time; k++) {
            q.step_far();
            ASSERT_EQ(q.ref, leg[i].to) << "leg " << i << " tick " << k;
            ASSERT_EQ(q.ev.done_count, 0u) << "leg " << i << " tick " << k;
        }
        prev = i;
    }
    q.step_far();
    EXPECT_EQ(q.ev.done_count, 1u);
    EXPECT_EQ(q.ev.done_first, 3u);
    EXPECT_EQ(q.s.state, SEQ_DONE);
}

TEST(FwSeqTimed, ATimeAboveTheLimitIsARangeFault) {
    // GIVEN a running sequencer
    Seq q(make_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_RAMP));
    const Wp w{fx(0.5), 0, 0};
    // WHEN a waypoint asks for exactly 2^24 ticks THEN it is accepted
    ASSERT_EQ(seq_push_timed(&q.s, w.data(), nullptr, SEQ_MAX_WAYPOINT_TICKS), SEQ_OK);
    // WHEN one asks for 2^24 + 1 (or a negative int32 off the wire, cast) THEN a range fault
    EXPECT_EQ(seq_push_timed(&q.s, w.data(), nullptr, SEQ_MAX_WAYPOINT_TICKS + 1u), SEQ_ERR_RANGE);
    EXPECT_EQ(q.s.state, SEQ_FAULT);
    EXPECT_EQ(q.s.fault, SEQ_FAULT_WAYPOINT_RANGE);
    Seq r(make_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_RAMP));
    EXPECT_EQ(seq_push_timed(&r.s, w.data(), nullptr, static_cast<uint32_t>(int32_t{-1})),
              SEQ_ERR_RANGE);
    EXPECT_EQ(r.s.fault, SEQ_FAULT_WAYPOINT_RANGE);
    // and the refused waypoints were not queued
    EXPECT_EQ(q.s.count, 1u);
    EXPECT_EQ(r.s.count, 0u);
}

// ---- Controller (ctl_init validation, faults, IDLE) ----

ctl_t g_ctl; // ~1 KiB; static so the tests do not depend on stack size

ctl_status_t init_with(void (*mutate)(ctl_config_t &), const Wp &initial = Wp{}) {
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    mutate(cfg);
    return ctl_init(&g_ctl, &cfg, initial.data());
}

TEST(FwCtl, DefaultConfigAndBoundaryValuesAreAccepted) {
    EXPECT_EQ(init_with([](ctl_config_t &) {}), CTL_OK);
    EXPECT_EQ(g_ctl.seq.state, SEQ_IDLE);
    // Each at the edge of its documented range.
    void (*edges[])(ctl_config_t &) = {
        [](ctl_config_t &c) { c.num_joints = 1u; },
        [](ctl_config_t &c) { c.tick_ns = 1000u; },
        [](ctl_config_t &c) { c.tick_ns = 1000000u; },
        [](ctl_config_t &c) { c.sample_divider = 1u; },
        [](ctl_config_t &c) { c.sample_divider = 10000u; },
        [](ctl_config_t &c) { c.method = SEQ_METHOD_VELOCITY; },
        [](ctl_config_t &c) { c.excitation = SEQ_EXC_RAMP; },
        [](ctl_config_t &c) { c.tv_ticks = 1u; },
        [](ctl_config_t &c) { c.tv_ticks = 0x7FFFFFFFu; },
        [](ctl_config_t &c) { c.tstep_ticks = 1u; },
        [](ctl_config_t &c) { c.valmin = 1; },
        [](ctl_config_t &c) { c.pos_limit = 16000 * Q16_ONE; },
        [](ctl_config_t &c) { c.joint[2].km = 1000 * Q16_ONE; },
        [](ctl_config_t &c) { c.joint[2].km = 1; },
        [](ctl_config_t &c) { c.joint[1].vsat = 200 * Q16_ONE; },
        [](ctl_config_t &c) { c.joint[0].k = 0; },
        [](ctl_config_t &c) { c.joint[0].k = 10 * Q16_ONE; },
        [](ctl_config_t &c) { c.joint[0].k1 = 2 * Q16_ONE; },
        [](ctl_config_t &c) {
            c.tick_ns = 1000000u;
            c.sample_divider = 1000u; /* T = 1 s exactly */
        },
        [](ctl_config_t &c) { c.joint[0].k2 = Q16_MAX; },
    };
    for (size_t i = 0; i < sizeof(edges) / sizeof(edges[0]); i++) {
        EXPECT_EQ(init_with(edges[i]), CTL_OK) << "edge #" << i;
    }
    // The initial position may sit on the limit.
    EXPECT_EQ(init_with([](ctl_config_t &) {}, Wp{fx(100.531), -fx(100.531), 0}), CTL_OK);
}

TEST(FwCtl, BadConfigsAreRejectedWithTheirStatus) {
    struct Bad {
        const char *what;
        void (*mutate)(ctl_config_t &);
        ctl_status_t want;
    };
    const Bad bad[] = {
        {"version", [](ctl_config_t &c) { c.version = CTL_CONFIG_VERSION + 1u; }, CTL_ERR_VERSION},
        {"0 joints", [](ctl_config_t &c) { c.num_joints = 0u; }, CTL_ERR_JOINTS},
        {"too many joints", [](ctl_config_t &c) { c.num_joints = CTL_MAX_JOINTS + 1u; },
         CTL_ERR_JOINTS},
        {"tick 999 ns", [](ctl_config_t &c) { c.tick_ns = 999u; }, CTL_ERR_TICK},
        {"tick 1000001 ns", [](ctl_config_t &c) { c.tick_ns = 1000001u; }, CTL_ERR_TICK},
        {"divider 0", [](ctl_config_t &c) { c.sample_divider = 0u; }, CTL_ERR_TICK},
        {"divider 10001", [](ctl_config_t &c) { c.sample_divider = 10001u; }, CTL_ERR_TICK},
        {"method 2", [](ctl_config_t &c) { c.method = 2u; }, CTL_ERR_SEQ},
        {"excitation 2", [](ctl_config_t &c) { c.excitation = 2u; }, CTL_ERR_SEQ},
        {"tv 0", [](ctl_config_t &c) { c.tv_ticks = 0u; }, CTL_ERR_SEQ},
        {"tv 2^31", [](ctl_config_t &c) { c.tv_ticks = 0x80000000u; }, CTL_ERR_SEQ},
        {"tstep 0", [](ctl_config_t &c) { c.tstep_ticks = 0u; }, CTL_ERR_SEQ},
        {"valmin 0", [](ctl_config_t &c) { c.valmin = 0; }, CTL_ERR_SEQ},
        {"valmin < 0", [](ctl_config_t &c) { c.valmin = -66; }, CTL_ERR_SEQ},
        {"pos_limit 0", [](ctl_config_t &c) { c.pos_limit = 0; }, CTL_ERR_SEQ},
        {"pos_limit > 16000", [](ctl_config_t &c) { c.pos_limit = 16000 * Q16_ONE + 1; },
         CTL_ERR_SEQ},
        {"km 0", [](ctl_config_t &c) { c.joint[0].km = 0; }, CTL_ERR_GAIN},
        {"km < 0", [](ctl_config_t &c) { c.joint[1].km = -Q16_ONE; }, CTL_ERR_GAIN},
        {"km > 1000", [](ctl_config_t &c) { c.joint[2].km = 1000 * Q16_ONE + 1; }, CTL_ERR_GAIN},
        {"vsat 0", [](ctl_config_t &c) { c.joint[0].vsat = 0; }, CTL_ERR_GAIN},
        {"vsat > 200", [](ctl_config_t &c) { c.joint[1].vsat = 200 * Q16_ONE + 1; }, CTL_ERR_GAIN},
        {"k2 0", [](ctl_config_t &c) { c.joint[2].k2 = 0; }, CTL_ERR_GAIN},
        {"k1 0", [](ctl_config_t &c) { c.joint[0].k1 = 0; }, CTL_ERR_GAIN},
        {"k1 > 2", [](ctl_config_t &c) { c.joint[0].k1 = 2 * Q16_ONE + 1; }, CTL_ERR_GAIN},
        {"T > 1 s",
         [](ctl_config_t &c) {
             c.tick_ns = 1000000u;
             c.sample_divider = 1001u;
         },
         CTL_ERR_TICK},
        {"k < 0", [](ctl_config_t &c) { c.joint[1].k = -1; }, CTL_ERR_GAIN},
        {"k > 10", [](ctl_config_t &c) { c.joint[1].k = 10 * Q16_ONE + 1; }, CTL_ERR_GAIN},
    };
    for (const Bad &b : bad) {
        // GIVEN a default config with one field out of range
        // WHEN ctl_init runs THEN it returns that field's status and leaves FAULT/BAD_CONFIG
        EXPECT_EQ(init_with(b.mutate), b.want) << b.what;
        EXPECT_EQ(g_ctl.seq.state, SEQ_FAULT) << b.what;
        EXPECT_EQ(g_ctl.seq.fault, SEQ_FAULT_BAD_CONFIG) << b.what;
        // and the controller drives nothing and accepts no waypoint
        ctl_input_t in{};
        ctl_output_t out{};
        in.pos[0] = fx(1.0);
        ctl_tick(&g_ctl, &in, &out);
        EXPECT_EQ(out.volt[0], 0) << b.what;
        EXPECT_EQ(out.state, static_cast<uint32_t>(SEQ_FAULT)) << b.what;
        const Wp w{};
        EXPECT_EQ(ctl_push_waypoint(&g_ctl, w.data()), SEQ_ERR_STATE) << b.what;
    }
    // An unused joint's gains are not checked (num_joints = 1).
    EXPECT_EQ(init_with([](ctl_config_t &c) {
                  c.num_joints = 1u;
                  c.joint[2].km = 0;
              }),
              CTL_OK);
    // The initial position is checked against pos_limit.
    EXPECT_EQ(init_with([](ctl_config_t &) {}, Wp{0, 0, fx(100.6)}), CTL_ERR_SEQ);
    EXPECT_EQ(g_ctl.seq.fault, SEQ_FAULT_BAD_CONFIG);
}

// One tick with the motors standing at `pos`.
ctl_output_t tick_at(const Wp &pos) {
    ctl_input_t in{};
    for (size_t j = 0; j < CTL_MAX_JOINTS; j++) {
        in.pos[j] = pos[j];
    }
    ctl_output_t out{};
    ctl_tick(&g_ctl, &in, &out);
    return out;
}

TEST(FwCtl, IdleHoldsTheInitialReferenceAndStillDrives) {
    // GIVEN a controller initialised at (1, 2, 3) rad, not started, with a waypoint queued
    const Wp init{fx(1.0), fx(2.0), fx(3.0)};
    ASSERT_EQ(init_with([](ctl_config_t &) {}, init), CTL_OK);
    const Wp w{0, 0, 0};
    ASSERT_EQ(ctl_push_waypoint(&g_ctl, w.data()), SEQ_OK);
    // WHEN the motors stand on the initial position THEN nothing is driven
    ctl_output_t out = tick_at(init);
    EXPECT_EQ(out.state, static_cast<uint32_t>(SEQ_IDLE));
    EXPECT_EQ(out.ref[0], init[0]);
    EXPECT_EQ(out.volt[0], 0);
    EXPECT_EQ(out.wp_index, SEQ_NONE);
    // WHEN the model is half a radian short of the held reference (set directly: nothing moves
    //      it while IDLE and at rest)
    // THEN the servo drives towards the initial reference at full voltage
    ASSERT_EQ(init_with([](ctl_config_t &) {}, init), CTL_OK);
    g_ctl.servo[0].c = fx(0.5);
    out = tick_at(init);
    EXPECT_EQ(out.state, static_cast<uint32_t>(SEQ_IDLE));
    EXPECT_EQ(out.ref[0], init[0]);
    EXPECT_EQ(out.volt[0], g_ctl.cfg.joint[0].vsat);
}

TEST(FwCtl, SensorOutOfRangeFaultsAndCutsTheDrive) {
    // GIVEN a running controller driving joint 0 towards a waypoint
    ASSERT_EQ(init_with([](ctl_config_t &) {}), CTL_OK);
    const Wp w{fx(1.0), 0, 0};
    ASSERT_EQ(ctl_push_waypoint(&g_ctl, w.data()), SEQ_OK);
    ctl_start(&g_ctl);
    ctl_output_t out = tick_at(Wp{});
    EXPECT_EQ(out.volt[0], g_ctl.cfg.joint[0].vsat);
    // WHEN a measured position is beyond pos_limit (exactly the limit is fine)
    out = tick_at(Wp{0, g_ctl.cfg.pos_limit, 0});
    EXPECT_EQ(out.state, static_cast<uint32_t>(SEQ_RUNNING));
    out = tick_at(Wp{0, 0, -g_ctl.cfg.pos_limit - 1});
    // THEN SENSOR_RANGE fault, 0 V from that tick on
    EXPECT_EQ(out.state, static_cast<uint32_t>(SEQ_FAULT));
    EXPECT_EQ(out.fault, static_cast<uint32_t>(SEQ_FAULT_SENSOR_RANGE));
    for (int i = 0; i < 3; i++) {
        for (size_t j = 0; j < CTL_MAX_JOINTS; j++) {
            EXPECT_EQ(out.volt[j], 0);
        }
        out = tick_at(Wp{});
        EXPECT_EQ(out.fault, static_cast<uint32_t>(SEQ_FAULT_SENSOR_RANGE));
    }
}

TEST(FwCtl, ExternalFaultAndOverflowCutTheDrive) {
    // GIVEN a running controller
    ASSERT_EQ(init_with([](ctl_config_t &) {}), CTL_OK);
    const Wp w{fx(1.0), fx(-1.0), 0};
    ASSERT_EQ(ctl_push_waypoint(&g_ctl, w.data()), SEQ_OK);
    ctl_start(&g_ctl);
    EXPECT_NE(tick_at(Wp{}).volt[0], 0);
    // WHEN the application raises a fault THEN EXTERNAL, 0 V, and the first reason is kept
    ctl_fault(&g_ctl, SEQ_FAULT_EXTERNAL);
    ctl_fault(&g_ctl, SEQ_FAULT_SENSOR_RANGE);
    ctl_output_t out = tick_at(Wp{});
    EXPECT_EQ(out.fault, static_cast<uint32_t>(SEQ_FAULT_EXTERNAL));
    EXPECT_EQ(out.volt[0], 0);
    EXPECT_EQ(out.volt[1], 0);

    // GIVEN a fresh controller WHEN the host pushes 65 points THEN FIFO_OVERFLOW and 0 V
    ASSERT_EQ(init_with([](ctl_config_t &) {}), CTL_OK);
    ctl_start(&g_ctl);
    for (int i = 0; i < SEQ_FIFO_LEN; i++) {
        const Wp p{fx(1.0) + i, 0, 0};
        ASSERT_EQ(ctl_push_waypoint(&g_ctl, p.data()), SEQ_OK);
    }
    EXPECT_EQ(ctl_fifo_free(&g_ctl), 0u);
    EXPECT_EQ(ctl_push_waypoint(&g_ctl, w.data()), SEQ_ERR_FULL);
    out = tick_at(Wp{});
    EXPECT_EQ(out.fault, static_cast<uint32_t>(SEQ_FAULT_FIFO_OVERFLOW));
    EXPECT_EQ(out.volt[0], 0);

    // GIVEN a fresh controller WHEN a waypoint beyond pos_limit is pushed THEN WAYPOINT_RANGE
    ASSERT_EQ(init_with([](ctl_config_t &) {}), CTL_OK);
    const Wp far{0, fx(101.0), 0};
    EXPECT_EQ(ctl_push_waypoint(&g_ctl, far.data()), SEQ_ERR_RANGE);
    out = tick_at(Wp{});
    EXPECT_EQ(out.fault, static_cast<uint32_t>(SEQ_FAULT_WAYPOINT_RANGE));
}

TEST(FwCtl, SampleTicksResyncTheModelToTheSensors) {
    // GIVEN a running controller (divider 5) driving joint 0, the motor reported elsewhere
    ASSERT_EQ(init_with([](ctl_config_t &) {}), CTL_OK);
    const Wp w{fx(1.0), 0, 0};
    ASSERT_EQ(ctl_push_waypoint(&g_ctl, w.data()), SEQ_OK);
    ctl_start(&g_ctl);
    ctl_input_t in{};
    in.pos[0] = fx(0.25);
    in.vel[0] = fx(3.0);
    ctl_output_t out{};
    // WHEN it ticks: tick 0 (V was 0: no sample), tick 5 (first sample: count only), tick 10
    for (uint32_t t = 0; t <= 10; t++) {
        ctl_tick(&g_ctl, &in, &out);
        // THEN E at tick 10 is measured from the sensor position, before that from the model
        if (t < 10) {
            EXPECT_LT(g_ctl.servo[0].c, fx(0.01)) << t;
        }
    }
    EXPECT_EQ(out.err[0], w[0] - in.pos[0]);
    EXPECT_EQ(g_ctl.servo[0].n, 2u);
    // (the model then propagated one tick from the sensor state)
    EXPECT_GT(out.model_pos[0], in.pos[0]);
}

// The KM-derived fields of a servo reset to `km` with joint j's constants: what a scheduled KM
// must give (servo_set_km follows servo_reset).
servo_t reset_to(uint32_t j, q16_t km) {
    servo_t r;
    servo_reset(&r, &g_ctl.k[j], km, 0, 0);
    return r;
}

void expect_km(uint32_t j, q16_t km, const char *what) {
    const servo_t r = reset_to(j, km);
    EXPECT_EQ(g_ctl.servo[j].km, km) << what << ", joint " << j;
    EXPECT_EQ(g_ctl.servo[j].kmt, r.kmt) << what << ", joint " << j;
    EXPECT_EQ(g_ctl.servo[j].ak1_q20, r.ak1_q20) << what << ", joint " << j;
}

TEST(FwCtl, ScheduledKmIsUsedFromTheTickItsWaypointBecomesActive) {
    // GIVEN a controller (velocity method, TSTEP 3: waypoints become active at ticks 0, 3, 6, 9,
    //       none of them a resync) and four waypoints: KM on joints 0 and 2, KM on joint 1 only,
    //       no KM (ctl_push_waypoint), and all-zero KM
    ASSERT_EQ(init_with([](ctl_config_t &c) {
                  c.method = SEQ_METHOD_VELOCITY;
                  c.tstep_ticks = 3u;
              }),
              CTL_OK);
    const q16_t km_cfg[3] = {g_ctl.cfg.joint[0].km, g_ctl.cfg.joint[1].km, g_ctl.cfg.joint[2].km};
    const Wp w[4] = {{fx(1.0), fx(-1.0), fx(0.5)},
                     {fx(2.0), fx(1.0), fx(-0.5)},
                     {fx(-1.0), fx(2.0), fx(0.25)},
                     {fx(0.5), fx(-2.0), fx(1.0)}};
    const Wp k0{fx(12.5), 0, fx(400.0)}, k1{0, fx(3.75), 0};
    ASSERT_EQ(ctl_push_waypoint_km(&g_ctl, w[0].data(), k0.data()), SEQ_OK);
    ASSERT_EQ(ctl_push_waypoint_km(&g_ctl, w[1].data(), k1.data()), SEQ_OK);
    ASSERT_EQ(ctl_push_waypoint(&g_ctl, w[2].data()), SEQ_OK);
    const Wp zero{};
    ASSERT_EQ(ctl_push_waypoint_km(&g_ctl, w[3].data(), zero.data()), SEQ_OK);
    ctl_end_of_path(&g_ctl);
    // WHEN it is IDLE THEN the configured KM is in use
    for (uint32_t j = 0; j < 3; j++) {
        expect_km(j, km_cfg[j], "idle");
    }
    ctl_start(&g_ctl);
    // The KM each joint should use after each activation: a 0 keeps the one in use.
    const Wp want[4] = {{k0[0], km_cfg[1], k0[2]},
                        {k0[0], k1[1], k0[2]},
                        {k0[0], k1[1], k0[2]},
                        {k0[0], k1[1], k0[2]}};
    ctl_input_t in{}; // the motors never move: the drive is full voltage throughout
    for (uint32_t i = 0; i < 4; i++) {
        for (uint32_t t = 0; t < 3; t++) {
            const servo_t before[3] = {g_ctl.servo[0], g_ctl.servo[1], g_ctl.servo[2]};
            ctl_output_t out{};
            ctl_tick(&g_ctl, &in, &out);
            ASSERT_EQ(out.wp_index, i);
            // THEN from the tick waypoint i becomes active, each joint's model KM, KM*tick and
            //      A*K1 are those of a servo reset to the scheduled KM (or the one kept) ...
            for (uint32_t j = 0; j < 3; j++) {
                expect_km(j, want[i][j], "waypoint");
                // ... and that tick's drive already uses it: the same as a model with the tick's
                //     starting state (sampled as ctl_tick does) and that KM
                servo_t ref = before[j];
                if (out.tick % g_ctl.cfg.sample_divider == 0u) {
                    servo_sample(&ref, &g_ctl.k[j], in.pos[j], in.vel[j]);
                }
                const servo_t r = reset_to(j, want[i][j]);
                ref.km = r.km;
                ref.kmt = r.kmt;
                ref.ak1_q20 = r.ak1_q20;
                servo_out_t so{};
                servo_drive(&ref, &g_ctl.k[j], out.ref[j], &so);
                ASSERT_NE(so.v, 0);
                EXPECT_EQ(out.volt[j], so.v) << "waypoint " << i << " joint " << j;
                EXPECT_EQ(g_ctl.servo[j].c, ref.c) << "waypoint " << i << " joint " << j;
                EXPECT_EQ(g_ctl.servo[j].cd, ref.cd) << "waypoint " << i << " joint " << j;
            }
        }
    }
    EXPECT_FALSE(g_ctl.seq.km_new);
}

TEST(FwCtl, ARepeatedWaypointDoesNotApplyItsKm) {
    // GIVEN a controller at the origin, and a first waypoint equal to it with a KM
    ASSERT_EQ(init_with([](ctl_config_t &) {}), CTL_OK);
    const Wp here{}, there{fx(1.0), 0, 0}, k{fx(5.0), fx(6.0), fx(7.0)};
    ASSERT_EQ(ctl_push_waypoint_km(&g_ctl, here.data(), k.data()), SEQ_OK);
    ctl_start(&g_ctl);
    // WHEN the first tick completes it at once (a repeat of the current target)
    ctl_output_t out = tick_at(Wp{});
    EXPECT_EQ(out.done_count, 1u);
    EXPECT_TRUE(out.underrun);
    // THEN every joint keeps its configured KM
    for (uint32_t j = 0; j < 3; j++) {
        expect_km(j, g_ctl.cfg.joint[j].km, "after a repeat");
    }
    // WHEN a move without KM follows THEN still the configured KM
    ASSERT_EQ(ctl_push_waypoint(&g_ctl, there.data()), SEQ_OK);
    out = tick_at(Wp{});
    EXPECT_EQ(out.wp_index, 1u);
    for (uint32_t j = 0; j < 3; j++) {
        expect_km(j, g_ctl.cfg.joint[j].km, "after the move");
    }
}

TEST(FwCtl, KmOutOfRangeIsAWaypointRangeFault) {
    // GIVEN a running controller WHEN a waypoint with KM 1000 + 1 LSB is pushed
    ASSERT_EQ(init_with([](ctl_config_t &) {}), CTL_OK);
    ctl_start(&g_ctl);
    const Wp w{fx(1.0), 0, 0}, k{0, 1000 * Q16_ONE + 1, 0};
    EXPECT_EQ(ctl_push_waypoint_km(&g_ctl, w.data(), k.data()), SEQ_ERR_RANGE);
    // THEN WAYPOINT_RANGE, drive off
    const ctl_output_t out = tick_at(Wp{});
    EXPECT_EQ(out.fault, static_cast<uint32_t>(SEQ_FAULT_WAYPOINT_RANGE));
    EXPECT_EQ(out.volt[0], 0);
}

// A motor pushed off a target the model sits on at rest (the arm case resync_always is for):
// returns the drive after `ticks` ticks with the sensors reporting `pushed`.
ctl_output_t push_off_target(uint32_t resync_always, uint32_t ticks, const Wp &pushed) {
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    cfg.resync_always = resync_always;
    EXPECT_EQ(ctl_init(&g_ctl, &cfg, Wp{}.data()), CTL_OK);
    ctl_start(&g_ctl);
    ctl_output_t out{};
    for (uint32_t t = 0; t < ticks; t++) {
        out = tick_at(pushed);
    }
    return out;
}

TEST(FwCtl, ResyncAlwaysCorrectsAModelAtRestOnItsTarget) {
    // GIVEN the default config: resync_always is 0 (the listing)
    ctl_config_t def;
    ctl_config_default(&def);
    EXPECT_EQ(def.resync_always, 0u);
    EXPECT_EQ(def.version, CTL_CONFIG_VERSION);
    EXPECT_EQ(CTL_CONFIG_VERSION, 3u);
    ASSERT_EQ(init_with([](ctl_config_t &) {}), CTL_OK);
    EXPECT_FALSE(g_ctl.k[0].resync_always);
    // (a version-1 config, which has no resync_always, and a version-2 one, which has no servo
    // profile, are refused)
    EXPECT_EQ(init_with([](ctl_config_t &c) { c.version = 1u; }), CTL_ERR_VERSION);
    EXPECT_EQ(init_with([](ctl_config_t &c) { c.version = 2u; }), CTL_ERR_VERSION);
    // GIVEN a controller at rest on its initial reference, no waypoint, the motor of joint 1
    //       pushed 0.1 rad away (the sensors say so every tick)
    const Wp pushed{0, fx(0.1), 0};
    // WHEN it runs 3 T (tick 0: first sample counts only; tick 5: resync) with resync_always 0
    ctl_output_t out = push_off_target(0u, 11u, pushed);
    // THEN the model never learns: it stays at 0, E = 0, no drive
    EXPECT_EQ(g_ctl.servo[1].c, 0);
    EXPECT_EQ(out.err[1], 0);
    EXPECT_EQ(out.volt[1], 0);
    EXPECT_EQ(g_ctl.servo[1].n, 0u);
    // WHEN the same runs with resync_always 1
    out = push_off_target(1u, 11u, pushed);
    EXPECT_TRUE(g_ctl.k[1].resync_always);
    // THEN from the second sample (tick 5) the model is on the measured position, and the servo
    //      drives the motor back towards the reference at full voltage
    EXPECT_EQ(out.err[1], -pushed[1]);
    EXPECT_EQ(out.volt[1], -g_ctl.cfg.joint[1].vsat);
    // (the unpushed joints stay on target, undriven)
    EXPECT_EQ(out.volt[0], 0);
    EXPECT_EQ(out.volt[2], 0);
    EXPECT_EQ(out.err[0], 0);
}

} // namespace
