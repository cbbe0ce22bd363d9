// The servo's saturation decided without the square root (servo_sat_side, servo_drive_v) equals
// the exact path's (servo_drive) on every reachable input class, and ctl_tick (which uses it, with
// no memset of its output and a countdown for the sample phase) equals a reference copy of the
// ctl_tick it replaced, every output field and the whole controller state, tick by tick, over a
// closed-loop circle.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

extern "C" {
#include "ctl.h"
}

namespace {

__extension__ typedef unsigned __int128 u128;

constexpr uint64_t kSeed = 0x15a7dec1u;
constexpr int32_t kPosRange = 6588400; // 2*pi*16 rad, raw q16 (the configured position limit)
constexpr int32_t kVelRange = 2000 * 65536;

u128 to_u128(fix_u128_t a) {
    return (static_cast<u128>(a.hi) << 64) | a.lo;
}

int32_t uni(std::mt19937_64 &rng, int64_t lo, int64_t hi) {
    return static_cast<int32_t>(std::uniform_int_distribution<int64_t>(lo, hi)(rng));
}
// Mostly the physical ranges, sometimes anywhere in int32 (the saturating paths), sometimes tiny.
int32_t pick(std::mt19937_64 &rng, int32_t range) {
    switch (rng() % 8u) {
    case 0:
        return uni(rng, INT32_MIN, INT32_MAX);
    case 1:
        return uni(rng, -64, 64);
    default:
        return uni(rng, -range, range);
    }
}

// ---- The 128-bit helpers (portable, UMULL-shaped) against the compiler's __int128 ------------

TEST(FwSatDecision, U128HelpersMatchNativeArithmetic) {
    std::mt19937_64 rng(kSeed);
    const uint64_t edges64[] = {0u,
                                1u,
                                2u,
                                0xFFFFFFFFu,
                                0x100000000u,
                                0x100000001u,
                                0x7FFFFFFFFFFFFFFFu,
                                0x8000000000000000u,
                                0xFFFFFFFF00000000u,
                                0xFFFFFFFFFFFFFFFFu};
    const uint32_t edges32[] = {0u, 1u, 2u, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFEu, 0xFFFFFFFFu};
    long bad = 0;
    auto check = [&](uint64_t a, uint32_t b, unsigned sh) {
        const u128 p = static_cast<u128>(a) * b;
        const u128 q = static_cast<u128>(a) * a;
        bad += to_u128(fix_mul_u64_u32(a, b)) != p;
        bad += to_u128(fix_sqr_u64(a)) != q;
        // Shift only where the caller's bound holds (no bits lost).
        if ((p >> (128u - sh)) == 0u) {
            bad += to_u128(fix_u128_shl(fix_mul_u64_u32(a, b), sh)) != (p << sh);
        }
        const fix_u128_t x = fix_mul_u64_u32(a, b), y = fix_sqr_u64(a);
        bad += fix_u128_lt(x, y) != (p < q);
        bad += fix_u128_lt(y, x) != (q < p);
        bad += fix_u128_lt(x, x);
    };
    for (const uint64_t a : edges64) {
        for (const uint32_t b : edges32) {
            for (unsigned sh = 1; sh < 64; sh++) {
                check(a, b, sh);
            }
        }
    }
    for (long i = 0; i < 2000000; i++) {
        const uint64_t a = rng() >> (rng() % 64u);
        const uint32_t b = static_cast<uint32_t>(rng() >> (32u + rng() % 32u));
        check(a, b, 1u + static_cast<unsigned>(rng() % 63u));
    }
    // Equal high halves, the low halves deciding.
    for (long i = 0; i < 100000; i++) {
        const fix_u128_t x = {rng(), rng()}, y = {x.hi, rng()};
        bad += fix_u128_lt(x, y) != (to_u128(x) < to_u128(y));
    }
    EXPECT_EQ(bad, 0);
}

// ---- servo_sat_side and servo_drive_v against servo_drive -----------------------------------

struct Rig {
    std::string name;
    servo_params_t p{};
    ctl_config_t cfg{};
    servo_consts_t k{};
};

Rig make_rig(const std::string &name, const servo_params_t &p, uint32_t tick_ns, bool adapt) {
    Rig g;
    g.name = name;
    ctl_config_default(&g.cfg);
    g.cfg.tick_ns = tick_ns;
    g.cfg.adapt_km = adapt ? 1u : 0u;
    g.p = p;
    EXPECT_TRUE(servo_consts_init(&g.k, &g.p, &g.cfg)) << name;
    return g;
}

// Random parameters anywhere in the validated ranges.
Rig random_rig(std::mt19937_64 &rng, int i) {
    servo_params_t p;
    p.km = uni(rng, 1, 1000 * Q16_ONE);
    p.vsat = uni(rng, 1, 200 * Q16_ONE);
    p.k1 = uni(rng, 1, 2 * Q16_ONE);
    p.k = (rng() % 8u == 0u) ? Q16_ONE : uni(rng, 0, 10 * Q16_ONE);
    p.k2 = (rng() % 4u == 0u) ? uni(rng, 1, INT32_MAX) : uni(rng, Q16_ONE, 20000 * Q16_ONE);
    const auto tick = static_cast<uint32_t>(uni(rng, 1000, 1000000));
    return make_rig("random gains #" + std::to_string(i), p, tick, rng() % 4u == 0u);
}

std::vector<Rig> test_rigs(std::mt19937_64 &rng, int n_random) {
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    std::vector<Rig> rigs;
    for (uint32_t j = 0; j < 3; j++) {
        rigs.push_back(
            make_rig("listing joint " + std::to_string(j + 1), cfg.joint[j], 50000u, false));
    }
    rigs.push_back(make_rig("listing joint 1, adapting", cfg.joint[0], 50000u, true));
    const servo_params_t hi{10 * Q16_ONE,  2 * Q16_ONE, INT32_MAX, 1000 * Q16_ONE,
                            200 * Q16_ONE, 0,           0};
    rigs.push_back(make_rig("largest gains, 1 ms", hi, 1000000u, false));
    const servo_params_t big{10 * Q16_ONE,  2 * Q16_ONE, Q16_ONE, 1000 * Q16_ONE,
                             200 * Q16_ONE, 0,           0};
    rigs.push_back(make_rig("largest KM, VSAT, K1; K2 = 1", big, 50000u, false));
    const servo_params_t lo{0, 1, 1, 1, 1, 0, 0};
    rigs.push_back(make_rig("smallest gains, 1 us (never saturates)", lo, 1000u, false));
    const servo_params_t k2min{Q16_ONE, Q16_ONE, 1, 59 * Q16_ONE, 1, 0, 0};
    rigs.push_back(make_rig("K2 = 1 LSB, VSAT = 1 LSB", k2min, 50000u, false));
    for (int i = 0; i < n_random; i++) {
        rigs.push_back(random_rig(rng, i));
    }
    return rigs;
}

struct Compare {
    long cases = 0, failures = 0;
    long decided = 0, saturated = 0, saturated_undecided = 0, loose = 0;

    // One state: servo_sat_side's answer must be servo_drive's V when nonzero, and servo_drive_v
    // must leave every output and state field as servo_drive does (X' too when it took the
    // exact path, and always while the adaptation runs).
    void run(const Rig &g, const servo_t &s0, q16_t r) {
        cases++;
        const q16_t e = q16_sub_sat(r, s0.c);
        const int side = servo_sat_side(&s0, &g.k, e);
        servo_t a = s0, b = s0;
        servo_out_t oa{};
        servo_drive(&a, &g.k, r, &oa);
        q16_t eb = 0;
        const q16_t vb = servo_drive_v(&b, &g.k, r, 0, &eb);
        const bool sat = oa.v == g.k.vsat || oa.v == -g.k.vsat;
        saturated += sat;
        decided += side != 0;
        bool ok = side == 0 || oa.v == (side > 0 ? g.k.vsat : -g.k.vsat);
        ok = ok && eb == oa.e && vb == oa.v && b.c == a.c && b.cd == a.cd && b.v == a.v &&
             b.km == a.km && b.kmt == a.kmt && b.ak1_q20 == a.ak1_q20 && b.dv_sat == a.dv_sat &&
             b.n == a.n && b.sw == a.sw;
        const bool fast = g.k.sat_fast && (!g.k.adapt_km || s0.sw) && side != 0;
        ok = ok && (fast || b.xd == a.xd);
        if (!ok && ++failures <= 10) {
            ADD_FAILURE() << g.name << ": r=" << r << " c=" << s0.c << " cd=" << s0.cd
                          << " ak1=" << s0.ak1_q20 << " side=" << side << " | exact E=" << oa.e
                          << " X'=" << oa.xd << " V=" << oa.v << " C=" << a.c << " C'=" << a.cd
                          << " | fast E=" << eb << " V=" << vb << " C=" << b.c << " C'=" << b.cd;
        }
        // Tightness: a saturated V left undecided must have X' within the proof's margin
        // (ak1/2^28 + 1 LSB) of its threshold; otherwise the fast path would be missing ticks.
        if (sat && side == 0 && g.k.sat_fast) {
            saturated_undecided++;
            const int64_t sg = (e < 0) ? -1 : 1;
            const int64_t kcs = sg * q16_mul_sat(g.k.k, s0.cd);
            const int64_t mag = (oa.xd < 0) ? -(int64_t)oa.xd : oa.xd;
            const bool toward = oa.v == (sg > 0 ? g.k.vsat : -g.k.vsat);
            const int64_t dist = toward ? mag - (g.k.xe_sat + kcs) : (kcs - g.k.xe_sat) - mag;
            const int64_t margin = (s0.ak1_q20 >> 28) + 2;
            if (dist < 0 || dist > margin) {
                if (++loose <= 10) {
                    ADD_FAILURE() << g.name << ": saturated V undecided " << dist
                                  << " LSB from its threshold (margin " << margin << "), E=" << e
                                  << " C'=" << s0.cd;
                }
            }
        }
    }
    void report(const char *what) const {
        std::printf("[ sat side ] %s: %ld states, %ld saturated, %ld decided without sqrt, %ld "
                    "saturated but undecided (near a threshold), %ld wrong\n",
                    what, cases, saturated, decided, saturated_undecided, failures);
    }
};

servo_t state_for(const Rig &g, std::mt19937_64 &rng, q16_t km, q16_t c, q16_t cd) {
    servo_t s;
    servo_reset(&s, &g.k, km, c, cd);
    s.v = uni(rng, -g.k.vsat, g.k.vsat);
    s.xd = pick(rng, kVelRange);
    s.n = static_cast<uint32_t>(rng() % 4u);
    s.sw = (rng() % 2u) != 0u;
    return s;
}

// C' values whose K*C' lands within +-spread of kc_want (every one when K = 1).
std::vector<q16_t> cd_for_kc(const servo_consts_t &k, int64_t kc_want, int spread) {
    std::vector<q16_t> out;
    if (k.k == 0) {
        out.push_back(0);
        return out;
    }
    const int64_t cd0 = kc_want * 65536 / k.k;
    for (int64_t d = -spread; d <= spread; d++) {
        const int64_t cd = cd0 + d;
        if (cd >= INT32_MIN && cd <= INT32_MAX) {
            out.push_back(static_cast<q16_t>(cd));
        }
    }
    return out;
}

// States with K*C' at and around both switching boundaries of this E: t1 = mag (V = sg*VSAT from
// here up) and t2 = mag (V = -sg*VSAT from here down).
void boundary_states(Compare &cmp, const Rig &g, std::mt19937_64 &rng, q16_t km, q16_t c, q16_t r,
                     int spread) {
    servo_t probe = state_for(g, rng, km, c, 0);
    servo_out_t po{};
    servo_drive(&probe, &g.k, r, &po);
    const q16_t e = q16_sub_sat(r, c);
    const int64_t sg = (e < 0) ? -1 : 1;
    const int64_t mag = (po.xd < 0) ? -(int64_t)po.xd : po.xd;
    const int64_t xh = g.k.xe_sat;
    for (const int64_t kcs : {mag - xh, mag + xh}) {
        for (const q16_t cd : cd_for_kc(g.k, sg * kcs, spread)) {
            cmp.run(g, state_for(g, rng, km, c, cd), r);
        }
    }
}

TEST(FwSatDecision, RandomStatesAllGains) {
    // GIVEN the listing's joints, extreme gains and 300 random parameter sets, random states
    //       (positions, velocities, model KMs anywhere, often beyond the physical ranges)
    std::mt19937_64 rng(kSeed + 1u);
    Compare cmp;
    for (const Rig &g : test_rigs(rng, 300)) {
        for (int i = 0; i < 20000; i++) {
            const q16_t km = (i % 8 == 0) ? uni(rng, 1, 1000 * Q16_ONE) : g.p.km;
            cmp.run(g, state_for(g, rng, km, pick(rng, kPosRange), pick(rng, kVelRange)),
                    pick(rng, kPosRange));
        }
    }
    cmp.report("random states");
    // THEN every nonzero decision is servo_drive's V, servo_drive_v's outputs are servo_drive's,
    //      and most saturated ticks were decided without the square root
    EXPECT_EQ(cmp.failures, 0);
    EXPECT_EQ(cmp.loose, 0);
    EXPECT_GT(cmp.decided, cmp.saturated * 9 / 10);
}

TEST(FwSatDecision, KcAtAndAroundEverySwitchingBoundary) {
    // GIVEN states whose K*C' is at each threshold of X' and +-1, +-2, ... LSB around it (for
    //       K = 1 every value; for other K the neighbouring C' values), at random E
    std::mt19937_64 rng(kSeed + 2u);
    Compare cmp;
    for (const Rig &g : test_rigs(rng, 200)) {
        for (int i = 0; i < 2000; i++) {
            const q16_t km = (i % 8 == 0) ? uni(rng, 1, 1000 * Q16_ONE) : g.p.km;
            const q16_t c = pick(rng, kPosRange);
            boundary_states(cmp, g, rng, km, c, pick(rng, kPosRange), 4);
        }
    }
    cmp.report("K*C' around the boundaries");
    // THEN every decision made is right, and the undecided ones are within the proof's margin
    EXPECT_EQ(cmp.failures, 0);
    EXPECT_EQ(cmp.loose, 0);
}

TEST(FwSatDecision, ErrorsWhereTheRoundedRootSteps) {
    // GIVEN |E| at and around each place where round(sqrt(|E| * 2^32)) steps (ue crossing
    //       (S - 1/2)^2) and K*C' at the boundaries of that X': the cases the half-LSB margin of
    //       the proof is for
    std::mt19937_64 rng(kSeed + 3u);
    Compare cmp;
    for (const Rig &g : test_rigs(rng, 50)) {
        for (int i = 0; i < 1500; i++) {
            const uint64_t s24 = 1u + rng() % 0xB504F333u; // sqrt(2^63) ~ 0xB504F333
            const uint64_t step = s24 * s24 - s24;         // ue > step <=> root rounds to >= s24
            const int64_t ae0 = static_cast<int64_t>(step >> 32);
            for (int64_t d = -1; d <= 1; d++) {
                const int64_t ae = std::clamp<int64_t>(ae0 + d, 0, INT32_MAX);
                const q16_t c = uni(rng, -kPosRange, kPosRange);
                const int64_t r64 = (rng() % 2u) ? c + ae : c - ae;
                if (r64 < INT32_MIN || r64 > INT32_MAX) {
                    continue;
                }
                boundary_states(cmp, g, rng, g.p.km, c, static_cast<q16_t>(r64), 2);
            }
        }
    }
    cmp.report("|E| at root steps");
    EXPECT_EQ(cmp.failures, 0);
    EXPECT_EQ(cmp.loose, 0);
}

TEST(FwSatDecision, ExhaustiveSmallErrorsListingJoints) {
    // GIVEN every |E| in [0, 2^17) LSB (0 to 2 rad, both signs) for the three listing joints,
    //       with K*C' at each switching boundary and +-1, +-2 LSB (K = 1: exactly those values)
    Compare cmp;
    std::mt19937_64 rng(kSeed + 4u);
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    for (uint32_t j = 0; j < 3; j++) {
        const Rig g =
            make_rig("listing joint " + std::to_string(j + 1), cfg.joint[j], 50000u, false);
        for (int32_t ae = 0; ae < (1 << 17); ae++) {
            for (const int32_t sgn : {1, -1}) {
                boundary_states(cmp, g, rng, g.p.km, 0, sgn * ae, 2);
            }
        }
    }
    cmp.report("every small |E|, listing joints");
    EXPECT_EQ(cmp.failures, 0);
    EXPECT_EQ(cmp.loose, 0);
}

TEST(FwSatDecision, ExtremeValues) {
    // GIVEN the extremes of the q16 ranges: E = 0, +-1 LSB, saturated E (R - C beyond int32),
    //       C' and K*C' saturated, zero K, 1-LSB gains
    std::mt19937_64 rng(kSeed + 5u);
    Compare cmp;
    const q16_t vals[] = {0,         1,          -1,         2,          -2,          65,
                          66,        -66,        Q16_ONE,    -Q16_ONE,   kPosRange,   -kPosRange,
                          kVelRange, -kVelRange, Q16_MAX,    Q16_MIN,    Q16_MAX - 1, Q16_MIN + 1,
                          1 << 30,   -(1 << 30), 0x40000001, -0x40000001};
    for (const Rig &g : test_rigs(rng, 20)) {
        for (const q16_t km : {g.p.km, 1, 1000 * Q16_ONE}) {
            for (const q16_t c : vals) {
                for (const q16_t cd : vals) {
                    for (const q16_t r : vals) {
                        cmp.run(g, state_for(g, rng, km, c, cd), r);
                    }
                }
            }
        }
    }
    cmp.report("extreme values");
    EXPECT_EQ(cmp.failures, 0);
    EXPECT_EQ(cmp.loose, 0);
}

// ---- ctl_tick against the ctl_tick it replaced ------------------------------------------------

// Verbatim copy of ctl_tick before issue 15 (memset of the output, tick % divider, the exact
// servo_drive), renamed: the reference the new one must equal bit for bit.
void ref_ctl_tick(ctl_t *c, const ctl_input_t *in, ctl_output_t *out) {
    const uint32_t nj = c->cfg.num_joints;
    memset(out, 0, sizeof(*out));
    out->tick = c->tick;

    for (uint32_t j = 0; j < nj && c->seq.state != SEQ_FAULT; j++) {
        if (in->pos[j] > c->cfg.pos_limit || in->pos[j] < -c->cfg.pos_limit) {
            seq_set_fault(&c->seq, SEQ_FAULT_SENSOR_RANGE);
        }
    }

    if (c->seq.state == SEQ_FAULT) {
        for (uint32_t j = 0; j < nj; j++) {
            c->servo[j].c = in->pos[j];
            c->servo[j].cd = in->vel[j];
            c->servo[j].v = 0;
            out->ref[j] = c->seq.ramp[j].ref;
            out->model_pos[j] = in->pos[j];
        }
    } else {
        const bool sample = (c->tick % c->cfg.sample_divider) == 0u;
        q16_t abs_err[CTL_MAX_JOINTS] = {0};
        for (uint32_t j = 0; j < nj; j++) {
            if (sample) {
                servo_sample(&c->servo[j], &c->k[j], in->pos[j], in->vel[j]);
            }
            abs_err[j] = q16_abs_sat(servo_error(&c->servo[j], c->seq.ramp[j].ref));
        }
        seq_events_t ev;
        seq_step(&c->seq, abs_err, out->ref, &ev);
        if (c->seq.km_new) {
            c->seq.km_new = false;
            for (uint32_t j = 0; j < nj; j++) {
                if (c->seq.target_km[j] != 0) {
                    servo_set_km(&c->servo[j], &c->k[j], c->seq.target_km[j]);
                }
            }
        }
        for (uint32_t j = 0; j < nj; j++) {
            servo_out_t so;
            servo_drive(&c->servo[j], &c->k[j], out->ref[j], &so);
            out->volt[j] = so.v;
            out->err[j] = so.e;
            out->model_pos[j] = c->servo[j].c;
        }
        out->done_first = ev.done_first;
        out->done_count = ev.done_count;
        out->underrun = ev.underrun;
    }
    out->wp_index = c->seq.active;
    out->state = (uint32_t)c->seq.state;
    out->fault = (uint32_t)c->seq.fault;
    c->tick++;
}

// Decoupled DC motors (Goodway 1987, Table 3.1; cartesian JTOT = J + TM*RO), explicit Euler on
// 10 us sub-steps: the plant only has to make a realistic sensor stream, the comparison is of
// the two controllers on the same stream.
struct Motor {
    double jtot = 0, x = 0, w = 0, i = 0;
    void advance(double v, double tick) {
        const double h = tick / 5.0;
        for (int n = 0; n < 5; n++) {
            const double di = ((v - 0.1012 * w) / 0.91 - i) / (100e-6 / 0.91);
            const double dw = (14.4 * i - 0.04297 * w) / jtot;
            x += h * w;
            w += h * dw;
            i += h * di;
        }
    }
};

q16_t q16_of(double v) {
    const double r = std::round(v * 65536.0);
    return static_cast<q16_t>(std::clamp(r, -2147483648.0, 2147483647.0));
}

// The circle of paths/circle.toml in motor radians (cartesian robot: position / RO, RO = 0.5):
// home (0, 0, 0) to (1, .5, .5) in 0.01 steps, the upper half y = .5 + sqrt(.25 - (x - .5)^2)
// from x = 1 to 0, its end repeated, the lower half back, home.
std::vector<std::array<q16_t, 3>> circle_waypoints() {
    std::vector<std::array<double, 3>> tip;
    const std::array<double, 3> home{0, 0, 0}, start{1, .5, .5};
    for (int i = 1; i <= 100; i++) {
        const double f = i / 100.0;
        tip.push_back({home[0] + f * (start[0] - home[0]), home[1] + f * (start[1] - home[1]),
                       home[2] + f * (start[2] - home[2])});
    }
    for (int half = 0; half < 2; half++) {
        for (int i = 0; i <= 100; i++) {
            const double x = half == 0 ? 1.0 - i / 100.0 : i / 100.0;
            const double s = std::sqrt(std::fabs(.25 - (x - .5) * (x - .5)));
            tip.push_back({x, half == 0 ? .5 + s : .5 - s, .5});
        }
    }
    for (int i = 1; i <= 100; i++) {
        const double f = i / 100.0;
        tip.push_back({start[0] * (1 - f), start[1] * (1 - f), start[2] * (1 - f)});
    }
    std::vector<std::array<q16_t, 3>> wp;
    for (const auto &p : tip) {
        wp.push_back({q16_of(p[0] / 0.5), q16_of(p[1] / 0.5), q16_of(p[2] / 0.5)});
    }
    return wp;
}

struct Variant {
    std::string name;
    uint32_t method, excitation, divider, adapt, resync, tstep;
    bool with_km;           // scheduled KM with every 7th waypoint
    bool pause;             // an EXTERNAL fault for 40 ticks, then resume
    bool sensor_fault;      // a position beyond the limit near the end (a final fault)
    uint32_t start_tick;    // the tick counter's start (near 2^32: the countdown's wrap)
    double encoder_lsb_rad; // sensor quantisation (0: ideal)
};

struct ReplayResult {
    long ticks = 0, diffs = 0, saturated = 0;
};

// Both controllers from the same configuration; the new one's voltages drive the motors, and
// both get the same sensor stream, waypoints and app calls. Every output field of every joint
// slot and the controller state (except X' where the proof allows it to be stale) must agree.
ReplayResult replay(const Variant &vr) {
    ReplayResult res;
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    cfg.method = vr.method;
    cfg.excitation = vr.excitation;
    cfg.sample_divider = vr.divider;
    cfg.adapt_km = vr.adapt;
    cfg.resync_always = vr.resync;
    cfg.tstep_ticks = vr.tstep;
    const q16_t init[CTL_MAX_JOINTS] = {0, 0, 0};
    static ctl_t a, b; // large (the FIFO): not on the stack
    EXPECT_EQ(ctl_init(&a, &cfg, init), CTL_OK);
    EXPECT_EQ(ctl_init(&b, &cfg, init), CTL_OK);
    a.tick = b.tick = vr.start_tick;
    a.phase = vr.start_tick % vr.divider; // ctl_t's documented invariant
    const double tm[3] = {0.082 + 0.041 + 0.041 + 2 * 0.186, 0.041, 0.041 + 0.041 + 0.186};
    std::array<Motor, 3> m{};
    for (int j = 0; j < 3; j++) {
        m[j].jtot = 0.033 + tm[j] * 0.5;
    }
    const auto wps = circle_waypoints();
    size_t next = 0;
    auto feed = [&]() {
        while (next < wps.size() && ctl_fifo_free(&a) > 0u) {
            std::array<q16_t, 3> km{0, 0, 0};
            const bool sched = vr.with_km && next % 7u == 3u;
            if (sched) {
                km = {q16_of(59.29 * (1.0 + 0.02 * static_cast<double>(next % 5u))), 0,
                      q16_of(77.44 * 0.97)};
            }
            const seq_status_t sa = sched ? ctl_push_waypoint_km(&a, wps[next].data(), km.data())
                                          : ctl_push_waypoint(&a, wps[next].data());
            const seq_status_t sb = sched ? ctl_push_waypoint_km(&b, wps[next].data(), km.data())
                                          : ctl_push_waypoint(&b, wps[next].data());
            EXPECT_EQ(sa, sb);
            next++;
        }
        if (next == wps.size()) {
            ctl_end_of_path(&a);
            ctl_end_of_path(&b);
        }
    };
    feed();
    ctl_start(&a);
    ctl_start(&b);
    const long max_ticks = 400000;
    for (long t = 0; t < max_ticks; t++) {
        if (t % 64 == 0) {
            feed();
        }
        if (vr.pause && t == 3000) {
            ctl_fault(&a, SEQ_FAULT_EXTERNAL);
            ctl_fault(&b, SEQ_FAULT_EXTERNAL);
        }
        if (vr.pause && t == 3040) {
            EXPECT_EQ(ctl_resume(&a), ctl_resume(&b));
        }
        ctl_input_t in{};
        for (uint32_t j = 0; j < 3; j++) {
            double x = m[j].x;
            if (vr.encoder_lsb_rad > 0) {
                x = std::round(x / vr.encoder_lsb_rad) * vr.encoder_lsb_rad;
            }
            in.pos[j] = q16_of(x);
            in.vel[j] = q16_of(m[j].w);
        }
        if (vr.sensor_fault && t == 20000) {
            in.pos[1] = cfg.pos_limit + 1;
        }
        ctl_output_t oa, ob;
        std::memset(&oa, 0xA5, sizeof(oa)); // the new ctl_tick must write every field
        std::memset(&ob, 0x5A, sizeof(ob));
        ctl_tick(&a, &in, &oa);
        ref_ctl_tick(&b, &in, &ob);
        res.ticks++;
        bool same = oa.tick == ob.tick && oa.wp_index == ob.wp_index &&
                    oa.done_first == ob.done_first && oa.done_count == ob.done_count &&
                    oa.state == ob.state && oa.fault == ob.fault && oa.underrun == ob.underrun;
        for (uint32_t j = 0; j < CTL_MAX_JOINTS; j++) {
            same = same && oa.volt[j] == ob.volt[j] && oa.ref[j] == ob.ref[j] &&
                   oa.model_pos[j] == ob.model_pos[j] && oa.err[j] == ob.err[j];
            const servo_t &sa = a.servo[j], &sb = b.servo[j];
            same = same && sa.c == sb.c && sa.cd == sb.cd && sa.v == sb.v && sa.km == sb.km &&
                   sa.kmt == sb.kmt && sa.ak1_q20 == sb.ak1_q20 && sa.dv_sat == sb.dv_sat &&
                   sa.n == sb.n && sa.sw == sb.sw;
            // X' may be stale only where nothing reads it (servo.c's proof): never while the
            // adaptation runs.
            if (a.k[j].adapt_km && !sa.sw) {
                same = same && sa.xd == sb.xd;
            }
            res.saturated += (ob.volt[j] == cfg.joint[j].vsat || ob.volt[j] == -cfg.joint[j].vsat);
        }
        same = same && a.tick == b.tick && a.phase == b.tick % cfg.sample_divider &&
               a.seq.active == b.seq.active && a.seq.state == b.seq.state &&
               a.seq.count == b.seq.count && a.seq.underruns == b.seq.underruns;
        if (!same && ++res.diffs <= 5) {
            ADD_FAILURE() << vr.name << ": tick " << t << " differs: volt " << oa.volt[0] << "/"
                          << ob.volt[0] << " " << oa.volt[1] << "/" << ob.volt[1] << " "
                          << oa.volt[2] << "/" << ob.volt[2] << " err " << oa.err[0] << "/"
                          << ob.err[0] << " state " << oa.state << "/" << ob.state;
        }
        for (uint32_t j = 0; j < 3; j++) {
            m[j].advance(static_cast<double>(oa.volt[j]) / 65536.0, 50e-6);
        }
        if (oa.state == SEQ_DONE || (oa.state == SEQ_FAULT && oa.fault != SEQ_FAULT_EXTERNAL)) {
            break;
        }
    }
    return res;
}

TEST(FwSatDecision, CtlTickEqualsTheReplacedOneOverTheCircle) {
    // GIVEN the thesis' circle (cartesian, 402 waypoints) in closed loop, under the run
    //       options that change the tick's paths: both methods and excitations, sample
    //       dividers 1/5/7, the KM adaptation, resync_always, scheduled KMs, a pause, a final
    //       sensor fault, a quantised encoder, and the tick counter wrapping at 2^32
    const std::vector<Variant> vs = {
        {"position step (the demo)", 0, 0, 5, 0, 0, 160, false, false, false, 0, 0},
        {"position ramp, adapting", 0, 1, 5, 1, 0, 160, false, false, false, 0, 0},
        {"velocity ramp, divider 7", 1, 1, 7, 0, 0, 160, false, false, false, 0, 0},
        {"velocity step, divider 1, resync", 1, 0, 1, 0, 1, 120, false, false, false, 0, 0},
        {"position step, scheduled KM, pause", 0, 0, 5, 0, 0, 160, true, true, false, 0, 0},
        {"adapting, scheduled KM, resync", 0, 1, 3, 1, 1, 160, true, false, false, 0, 0},
        {"sensor fault", 0, 0, 5, 0, 0, 160, false, false, true, 0, 0},
        {"tick wraps at 2^32, divider 7", 0, 0, 7, 0, 0, 160, false, true, false,
         0xFFFFFFFFu - 1234u, 0},
        {"encoder 4096 counts/rev", 1, 1, 5, 0, 0, 160, false, false, false, 0,
         2 * 3.14159265358979 / 4096},
    };
    for (const Variant &v : vs) {
        const ReplayResult r = replay(v);
        std::printf("[ replay   ] %-38s %7ld ticks, %5.1f %% of voltages +-VSAT, %ld differ\n",
                    v.name.c_str(), r.ticks,
                    100.0 * static_cast<double>(r.saturated) / (3.0 * static_cast<double>(r.ticks)),
                    r.diffs);
        // THEN every output field and the controller state agree on every tick
        EXPECT_EQ(r.diffs, 0) << v.name;
        EXPECT_GT(r.ticks, 1000) << v.name;
    }
}

} // namespace
