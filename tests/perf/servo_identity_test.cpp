// The optimised servo tick and integer square root are bit-identical to the code they replaced:
// servo_drive vs a verbatim copy of the previous one, fix_isqrt64_fast vs the digit recurrence.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

extern "C" {
#include "ctl.h"
}

namespace {

// ---- Reference: firmware/core as of commit da7854f, copied verbatim (renamed ref_*), including
// the fix.h helpers it used, so later edits of fix.h cannot move the reference. ----------------

int64_t ref_rshift_round(int64_t v, unsigned s) {
    const int64_t half = (int64_t)1 << (s - 1u);
    if (v >= 0) {
        return (v + half) >> s;
    }
    return -((-v + half) >> s);
}
q16_t ref_sat64(int64_t v) {
    if (v > (int64_t)Q16_MAX) {
        return Q16_MAX;
    }
    if (v < (int64_t)Q16_MIN) {
        return Q16_MIN;
    }
    return (q16_t)v;
}
q16_t ref_add_sat(q16_t a, q16_t b) {
    return ref_sat64((int64_t)a + (int64_t)b);
}
q16_t ref_sub_sat(q16_t a, q16_t b) {
    return ref_sat64((int64_t)a - (int64_t)b);
}
q16_t ref_abs_sat(q16_t a) {
    return (a == Q16_MIN) ? Q16_MAX : (a < 0 ? -a : a);
}
q16_t ref_mul_sat(q16_t a, q16_t b) {
    return ref_sat64(ref_rshift_round((int64_t)a * (int64_t)b, 16u));
}
q16_t ref_mul_q32(q16_t a, q32_t c) {
    return ref_sat64(ref_rshift_round((int64_t)a * c, 32u));
}

uint32_t ref_isqrt64(uint64_t v) {
    /* Bit-by-bit (digit recurrence) square root: 32 iterations of shifts, adds and compares. */
    uint64_t rem = 0;
    uint64_t root = 0;
    for (int i = 0; i < 32; i++) {
        rem = (rem << 2) | (v >> 62);
        v <<= 2;
        root <<= 1;
        const uint64_t trial = (root << 1) | 1u;
        if (rem >= trial) {
            rem -= trial;
            root |= 1u;
        }
    }
    return (uint32_t)root;
}

q16_t ref_clamp(int64_t v, q16_t lim) {
    if (v > (int64_t)lim) {
        return lim;
    }
    if (v < -(int64_t)lim) {
        return -lim;
    }
    return (q16_t)v;
}

void ref_servo_drive(servo_t *s, const servo_consts_t *k, q16_t r, servo_out_t *out) {
    const q16_t e = ref_sub_sat(r, s->c);
    const uint64_t ue = (uint64_t)(uint32_t)ref_abs_sat(e) << 32;
    uint64_t sq24 = ref_isqrt64(ue); /* sqrt|E| * 2^24, rounded to nearest below */
    if (ue > sq24 * sq24 + sq24) {
        sq24++;
    }
    const q16_t mag = ref_sat64(ref_rshift_round(s->ak1_q20 * (int64_t)sq24, 28u));
    const q16_t xd = (e < 0) ? -mag : mag; /* mag >= 0 and <= Q16_MAX: negation is safe */
    const q16_t xe = ref_sub_sat(xd, ref_mul_sat(k->k, s->cd));
    const q16_t v = ref_clamp(ref_rshift_round((int64_t)k->k2 * (int64_t)xe, 16u), k->vsat);

    const q16_t cd1 = ref_add_sat(s->cd, ref_mul_q32(v, s->kmt));
    const int64_t dc = ref_rshift_round(((int64_t)s->cd + (int64_t)cd1) * k->half_t, 32u);
    s->c = ref_sat64((int64_t)s->c + dc);
    s->cd = cd1;
    s->v = v;
    s->xd = xd;
    out->e = e;
    out->xd = xd;
    out->v = v;
}

// ---- Harness --------------------------------------------------------------------------------

constexpr uint64_t kSeed = 20240613u;
constexpr int32_t kPosRange = 6588400; // 2*pi*16 rad, raw q16 (the configured position limit)
constexpr int32_t kVelRange = 2000 * 65536;

struct Rig {
    std::string name;
    servo_params_t p{};
    servo_consts_t k{};
};

Rig make_rig(const std::string &name, const servo_params_t &p, uint32_t tick_ns) {
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    cfg.tick_ns = tick_ns;
    Rig g;
    g.name = name;
    g.p = p;
    EXPECT_TRUE(servo_consts_init(&g.k, &g.p, &cfg)) << name;
    return g;
}

// A q16 in [lo, hi] (inclusive), uniform.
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

struct Compare {
    long cases = 0, failures = 0;
    long saturated = 0, linear = 0;

    // One state through both implementations; every output and state field must be equal.
    void run(const Rig &g, const servo_t &s0, q16_t r) {
        servo_t a = s0, b = s0;
        servo_out_t oa{}, ob{};
        servo_drive(&a, &g.k, r, &oa);
        ref_servo_drive(&b, &g.k, r, &ob);
        cases++;
        if (ob.v == g.k.vsat || ob.v == -g.k.vsat) {
            saturated++;
        } else {
            linear++;
        }
        const bool same = oa.e == ob.e && oa.xd == ob.xd && oa.v == ob.v && a.c == b.c &&
                          a.cd == b.cd && a.v == b.v && a.xd == b.xd && a.km == b.km &&
                          a.kmt == b.kmt && a.ak1_q20 == b.ak1_q20 && a.n == b.n && a.sw == b.sw;
        if (!same && ++failures <= 10) {
            ADD_FAILURE() << g.name << ": r=" << r << " c=" << s0.c << " cd=" << s0.cd
                          << " kmt=" << s0.kmt << " | new E=" << oa.e << " X'=" << oa.xd
                          << " V=" << oa.v << " C=" << a.c << " C'=" << a.cd << " | old E=" << ob.e
                          << " X'=" << ob.xd << " V=" << ob.v << " C=" << b.c << " C'=" << b.cd;
        }
    }
    void report(const char *what) const {
        std::printf("[ identity ] %s: %ld states (%ld saturated, %ld in the linear band), %ld "
                    "differ (seed %" PRIu64 ")\n",
                    what, cases, saturated, linear, failures, kSeed);
    }
};

servo_t state_for(const Rig &g, std::mt19937_64 &rng, q16_t km) {
    servo_t s;
    servo_reset(&s, &g.k, km, pick(rng, kPosRange), pick(rng, kVelRange));
    s.v = uni(rng, -g.k.vsat, g.k.vsat);
    s.xd = pick(rng, kVelRange);
    return s;
}

// Random parameters anywhere in the validated ranges (servo_consts_init accepts all of them).
Rig random_rig(std::mt19937_64 &rng, int i) {
    servo_params_t p;
    p.km = uni(rng, 1, 1000 * Q16_ONE);
    p.vsat = uni(rng, 1, 200 * Q16_ONE);
    p.k1 = uni(rng, 1, 2 * Q16_ONE);
    p.k = uni(rng, 0, 10 * Q16_ONE);
    p.k2 = (rng() % 4u == 0u) ? uni(rng, 1, INT32_MAX) : uni(rng, Q16_ONE, 20000 * Q16_ONE);
    const auto tick = static_cast<uint32_t>(uni(rng, 1000, 1000000));
    return make_rig("random gains #" + std::to_string(i), p, tick);
}

TEST(PerfServoIdentity, ListingJointsRandomStates) {
    // GIVEN the three default (listing) joints at the 50 us tick
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    std::mt19937_64 rng(kSeed);
    Compare cmp;
    for (uint32_t j = 0; j < 3; j++) {
        const Rig g = make_rig("listing joint " + std::to_string(j + 1), cfg.joint[j], 50000u);
        // WHEN 1.5 M random states (and model KMs, as the adaptation may set) go through both
        for (int i = 0; i < 1500000; i++) {
            const q16_t km = (i % 16 == 0) ? uni(rng, 1, 1000 * Q16_ONE) : g.p.km;
            const servo_t s = state_for(g, rng, km);
            cmp.run(g, s, pick(rng, kPosRange));
        }
    }
    cmp.report("listing joints");
    // THEN every output and every state field is identical
    EXPECT_EQ(cmp.failures, 0);
}

TEST(PerfServoIdentity, RandomGainsRandomStates) {
    std::mt19937_64 rng(kSeed + 1u);
    Compare cmp;
    // GIVEN 1000 random parameter sets within the validated ranges, 3000 states each
    for (int i = 0; i < 1000; i++) {
        const Rig g = random_rig(rng, i);
        for (int n = 0; n < 3000; n++) {
            const q16_t km = (n % 4 == 0) ? uni(rng, 1, 1000 * Q16_ONE) : g.p.km;
            cmp.run(g, state_for(g, rng, km), pick(rng, kPosRange));
        }
    }
    cmp.report("random gains");
    // THEN every output and every state field is identical
    EXPECT_EQ(cmp.failures, 0);
}

TEST(PerfServoIdentity, StatesAroundTheLinearBand) {
    // GIVEN states placed within a few band widths of the switching curve, where V leaves
    // saturation (|X' - K*C'| < VSAT/K2), for the listing joints and random gains
    std::mt19937_64 rng(kSeed + 2u);
    Compare cmp;
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    std::vector<Rig> rigs;
    for (uint32_t j = 0; j < 3; j++) {
        rigs.push_back(make_rig("listing joint " + std::to_string(j + 1), cfg.joint[j], 50000u));
    }
    for (int i = 0; i < 200; i++) {
        rigs.push_back(random_rig(rng, i));
    }
    for (const Rig &g : rigs) {
        // Band half-width in X'E LSB: V saturates once |K2 * X'E| >= VSAT.
        const int64_t band = ((int64_t)g.k.vsat << 16) / g.k.k2 + 2;
        for (int n = 0; n < 10000; n++) {
            servo_t s = state_for(g, rng, g.p.km);
            const q16_t r = pick(rng, kPosRange);
            // X' of this E (the reference's own), then C' so that X' - K*C' lands near the band.
            servo_t probe = s;
            servo_out_t po{};
            ref_servo_drive(&probe, &g.k, r, &po);
            const int64_t want_xe =
                std::uniform_int_distribution<int64_t>(-4 * band, 4 * band)(rng);
            if (g.k.k > 0) {
                const int64_t kcd = (int64_t)po.xd - want_xe; // K*C' wanted, raw q16
                const int64_t cd = kcd * 65536 / g.k.k;
                s.cd = ref_sat64(cd + uni(rng, -2, 2));
            }
            cmp.run(g, s, r);
        }
    }
    cmp.report("around the band");
    // THEN every output is identical, and the sweep did reach the linear band
    EXPECT_EQ(cmp.failures, 0);
    EXPECT_GT(cmp.linear, cmp.cases / 20);
}

TEST(PerfServoIdentity, EdgeStates) {
    // GIVEN the extremes: E = 0, +-1 LSB, saturated E, C' and K*C', zero K, 1-LSB gains
    std::mt19937_64 rng(kSeed + 3u);
    Compare cmp;
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    std::vector<Rig> rigs;
    for (uint32_t j = 0; j < 3; j++) {
        rigs.push_back(make_rig("listing joint " + std::to_string(j + 1), cfg.joint[j], 50000u));
    }
    servo_params_t hi{10 * Q16_ONE, 2 * Q16_ONE, INT32_MAX, 1000 * Q16_ONE, 200 * Q16_ONE, 0, 0};
    rigs.push_back(make_rig("largest gains, 1 ms", hi, 1000000u));
    servo_params_t lo{0, 1, 1, 1, 1, 0, 0};
    rigs.push_back(make_rig("smallest gains, 1 us", lo, 1000u));
    const q16_t vals[] = {0,         1,          -1,         2,          -2,          65,
                          66,        -66,        Q16_ONE,    -Q16_ONE,   kPosRange,   -kPosRange,
                          kVelRange, -kVelRange, Q16_MAX,    Q16_MIN,    Q16_MAX - 1, Q16_MIN + 1,
                          1 << 30,   -(1 << 30), 0x40000001, -0x40000001};
    for (const Rig &g : rigs) {
        for (const q16_t c : vals) {
            for (const q16_t cd : vals) {
                for (const q16_t r : vals) {
                    servo_t s;
                    servo_reset(&s, &g.k, g.p.km, c, cd);
                    cmp.run(g, s, r);
                    s.kmt = (q32_t)1 << 32; // the largest KM*tick the ranges allow
                    cmp.run(g, s, r);
                }
            }
        }
    }
    cmp.report("edge states");
    // THEN every output is identical (and UBSan saw no undefined behaviour)
    EXPECT_EQ(cmp.failures, 0);
}

// ---- fix_isqrt64_fast ----------------------------------------------------------------------

bool isqrt_ok(uint64_t v, uint64_t r) {
    // r = floor(sqrt(v)) <=> r^2 <= v < (r+1)^2, checked without overflow for r < 2^32.
    if (r > 0xFFFFFFFFu || r * r > v) {
        return false;
    }
    return r == 0xFFFFFFFFu || (r + 1u) * (r + 1u) > v;
}

TEST(PerfIsqrt, RandomAndEdgeInputsMatchTheDigitRecurrence) {
    // GIVEN 20 M 64-bit inputs: uniform, every magnitude, and within +-3 of perfect squares
    std::mt19937_64 rng(kSeed + 4u);
    long bad = 0;
    for (long i = 0; i < 20000000; i++) {
        uint64_t v = rng();
        switch (i % 4) {
        case 1:
            v >>= rng() % 64u;
            break;
        case 2: {
            const uint64_t s = rng() >> (32u + rng() % 32u);
            v = s * s + (rng() % 7u) - 3u; // wraps below 0 for s = 0: then a huge v, also fine
            break;
        }
        default:
            break;
        }
        // WHEN both square roots are taken  THEN they are equal
        if (fix_isqrt64_fast(v) != ref_isqrt64(v) && ++bad <= 10) {
            ADD_FAILURE() << "v=" << v << " fast=" << fix_isqrt64_fast(v)
                          << " ref=" << ref_isqrt64(v);
        }
    }
    const uint64_t edges[] = {0u,
                              1u,
                              2u,
                              3u,
                              4u,
                              UINT64_MAX,
                              UINT64_MAX - 1u,
                              0xFFFFFFFE00000001u, // (2^32 - 1)^2
                              0xFFFFFFFE00000000u,
                              (uint64_t)1 << 62,
                              ((uint64_t)1 << 62) - 1u,
                              (uint64_t)1 << 63,
                              ((uint64_t)1 << 63) - 1u,
                              0x3FFFFFFF00000000u};
    for (const uint64_t v : edges) {
        EXPECT_EQ(fix_isqrt64_fast(v), ref_isqrt64(v)) << "v=" << v;
    }
    EXPECT_EQ(bad, 0);
}

// Every input servo_drive can give it: |E| << 32 for all |E| in [0, 2^31), in 8 shards.
class PerfIsqrtServoDomain : public ::testing::TestWithParam<int> {};

TEST_P(PerfIsqrtServoDomain, ExhaustiveShard) {
    const uint64_t shard = static_cast<uint64_t>(GetParam());
    const uint64_t lo = shard << 28, hi = (shard + 1u) << 28;
    long bad = 0;
    // WHEN the square root of every |E| * 2^32 of the shard is taken
    for (uint64_t e = lo; e < hi; e++) {
        const uint64_t v = e << 32;
        const uint32_t r = fix_isqrt64_fast(v);
        // THEN it is exactly floor(sqrt) (which is what the digit recurrence returns)
        if (!isqrt_ok(v, r) && ++bad <= 10) {
            ADD_FAILURE() << "|E|=" << e << " r=" << r << " ref=" << ref_isqrt64(v);
        }
    }
    std::printf("[ isqrt    ] |E| in [%" PRIu64 ", %" PRIu64 "): %ld wrong\n", lo, hi, bad);
    EXPECT_EQ(bad, 0);
}
INSTANTIATE_TEST_SUITE_P(AllOfIt, PerfIsqrtServoDomain, ::testing::Range(0, 8));

} // namespace
