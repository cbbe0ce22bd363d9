// Branch tests of the firmware core (issue 16, `make coverage`): every branch of firmware/core's
// fix.h (its inline functions), fix.c, servo.c, seq.c, ctl.c and config.c taken, each by a test
// that asserts what that branch does. Golden values are worked out by hand from the documented
// semantics (fix.h's rounding and saturation, servo.c's law and "Deciding the saturation", the
// sequencer's state machine); each derivation is next to its value.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>

extern "C" {
#include "ctl.h"
}

namespace {

constexpr q16_t kOne = Q16_ONE;
using Wp = std::array<q16_t, CTL_MAX_JOINTS>;

// ---------------------------------------------------------------------------------------------
// fix.h and fix.c
// ---------------------------------------------------------------------------------------------

TEST(FwBranchFix, Sat64ClampsAboveAndBelowAndPassesTheRangeThrough) {
    EXPECT_EQ(q16_sat64(static_cast<int64_t>(INT32_MAX) + 1), Q16_MAX);
    EXPECT_EQ(q16_sat64(static_cast<int64_t>(INT32_MIN) - 1), Q16_MIN);
    EXPECT_EQ(q16_sat64(-12345), -12345);
    EXPECT_EQ(q16_sat64(INT32_MAX), Q16_MAX); // the ends themselves are in range
    EXPECT_EQ(q16_sat64(INT32_MIN), Q16_MIN);
}

TEST(FwBranchFix, RshiftRoundRoundsTiesAwayFromZeroOnBothSides) {
    EXPECT_EQ(fix_rshift_round(3, 1u), 2);   // 1.5 -> 2
    EXPECT_EQ(fix_rshift_round(-3, 1u), -2); // -1.5 -> -2
    EXPECT_EQ(fix_rshift_round(5, 2u), 1);   // 1.25 -> 1
    EXPECT_EQ(fix_rshift_round(-5, 2u), -1); // -1.25 -> -1
    EXPECT_EQ(fix_rshift_round(0, 16u), 0);
}

TEST(FwBranchFix, FromIntSaturatesOutsideTheQ16Range) {
    EXPECT_EQ(q16_from_int(-3), -3 * 65536);
    EXPECT_EQ(q16_from_int(40000), Q16_MAX);  // 40000 > 32767.99998
    EXPECT_EQ(q16_from_int(-40000), Q16_MIN); // below -32768
}

TEST(FwBranchFix, AddAndSubSaturateTowardTheSideOfA) {
    EXPECT_EQ(q16_add_sat(5 * kOne, -3 * kOne), 2 * kOne);
    EXPECT_EQ(q16_add_sat(Q16_MAX, 1), Q16_MAX);  // overflow upward, a > 0
    EXPECT_EQ(q16_add_sat(Q16_MIN, -1), Q16_MIN); // overflow downward, a < 0
    EXPECT_EQ(q16_sub_sat(5 * kOne, 3 * kOne), 2 * kOne);
    EXPECT_EQ(q16_sub_sat(Q16_MAX, -1), Q16_MAX); // a - b with b < 0: beyond the top
    EXPECT_EQ(q16_sub_sat(Q16_MIN, 1), Q16_MIN);  // beyond the bottom
    EXPECT_EQ(q16_sub_sat(0, Q16_MIN), Q16_MAX);  // -(-2^31) = 2^31 does not fit; a = 0 >= 0
}

TEST(FwBranchFix, AbsSatMapsMinToMaxAndNegatesNegatives) {
    EXPECT_EQ(q16_abs_sat(Q16_MIN), Q16_MAX);
    EXPECT_EQ(q16_abs_sat(-7), 7);
    EXPECT_EQ(q16_abs_sat(7), 7);
    EXPECT_EQ(q16_abs_sat(0), 0);
}

TEST(FwBranchFix, DivSatByZeroSaturatesByTheSignOfTheDividend) {
    EXPECT_EQ(q16_div_sat(kOne, 0), Q16_MAX);
    EXPECT_EQ(q16_div_sat(-kOne, 0), Q16_MIN);
    EXPECT_EQ(q16_div_sat(0, 0), 0);
}

TEST(FwBranchFix, DivSatSignsRoundingAndSaturation) {
    EXPECT_EQ(q16_div_sat(6 * kOne, 2 * kOne), 3 * kOne); // exact: remainder 0, no rounding up
    // 1/3: 2^32 / 196608 = 21845 rem 65536; 2 * 65536 < 196608: stays 21845.
    EXPECT_EQ(q16_div_sat(kOne, 3 * kOne), 21845);
    EXPECT_EQ(q16_div_sat(-kOne, 3 * kOne), -21845); // a < 0: the negative quotient
    // 2/3: 2^33 / 196608 = 43690 rem 131072; 2 * 131072 >= 196608: rounds up to 43691.
    EXPECT_EQ(q16_div_sat(2 * kOne, 3 * kOne), 43691);
    EXPECT_EQ(q16_div_sat(2 * kOne, -3 * kOne), -43691); // b < 0
    EXPECT_EQ(q16_div_sat(-kOne, -2 * kOne), kOne / 2);  // both negative: positive
    // MAX / 2^-16 = (2^31 - 1) * 2^16 raw and MIN / 2^-16 = -2^47: beyond q16 both ways.
    EXPECT_EQ(q16_div_sat(Q16_MAX, 1), Q16_MAX);
    EXPECT_EQ(q16_div_sat(Q16_MIN, 1), Q16_MIN);
}

TEST(FwBranchFix, Isqrt64IsTheFloorOfTheSquareRoot) {
    EXPECT_EQ(fix_isqrt64(0u), 0u);
    EXPECT_EQ(fix_isqrt64(1000000000000u), 1000000u); // (10^6)^2
    EXPECT_EQ(fix_isqrt64(999999999999u), 999999u);   // one below: the floor
    EXPECT_EQ(fix_isqrt64(UINT64_MAX), 4294967295u);  // (2^32 - 1)^2 < 2^64 - 1 < 2^64
}

TEST(FwBranchFix, Isqrt64FastIsTheFloorAtZeroAtTheTopAndAroundSquares) {
    EXPECT_EQ(fix_isqrt64_fast(0u), 0u);
    EXPECT_EQ(fix_isqrt64_fast(1u), 1u);
    EXPECT_EQ(fix_isqrt64_fast(15u), 3u);
    EXPECT_EQ(fix_isqrt64_fast(16u), 4u);
    // The top: floor(sqrt(2^64 - 1)) = 2^32 - 1, where the estimate is clamped to 2^32 - 2
    // before its corrections (so (r + 1)^2 stays below 2^64).
    EXPECT_EQ(fix_isqrt64_fast(UINT64_MAX), 4294967295u);
    EXPECT_EQ(fix_isqrt64_fast(4294967295ull * 4294967295ull), 4294967295u);
    EXPECT_EQ(fix_isqrt64_fast(4294967295ull * 4294967295ull - 1u), 4294967294u);
    EXPECT_EQ(fix_isqrt64_fast(1ull << 62), 1u << 31);
    // k^2 - 1, k^2 and k^2 + 2k (the last value with floor k) for k spread over every normalised
    // shift: the estimate's corrections go down for some and up for others.
    for (uint64_t k = 3; k < (1ull << 32); k = k * 7 / 5 + 1) {
        const uint64_t sq = k * k;
        ASSERT_EQ(fix_isqrt64_fast(sq - 1u), k - 1u) << k;
        ASSERT_EQ(fix_isqrt64_fast(sq), k) << k;
        ASSERT_EQ(fix_isqrt64_fast(sq + 2u * k), k) << k;
    }
}

TEST(FwBranchFix, SqrtRoundsToNearestAndIsZeroForNonPositive) {
    EXPECT_EQ(q16_sqrt(0), 0);
    EXPECT_EQ(q16_sqrt(-5), 0);
    EXPECT_EQ(q16_sqrt(4 * kOne), 2 * kOne); // exact root: no rounding up
    // sqrt(2) * 65536 = 92681.90: x = 2^33, floor 92681, x > 92681^2 + 92681: 92682.
    EXPECT_EQ(q16_sqrt(2 * kOne), 92682);
    // sqrt(3) * 65536 = 113511.68 -> 113512; sqrt(5) * 65536 = 146543.00 -> 146543.
    EXPECT_EQ(q16_sqrt(3 * kOne), 113512);
    EXPECT_EQ(q16_sqrt(5 * kOne), 146543);
}

TEST(FwBranchFix, MuldivIsTheFloorAndSaturates) {
    EXPECT_EQ(fix_muldiv_u64(1000000u, 1000000u, 7u), 142857142857u); // 10^12 / 7 = 142857142857.14
    EXPECT_EQ(fix_muldiv_u64(123u, 1u, 0u), UINT64_MAX);              // c == 0
    EXPECT_EQ(fix_muldiv_u64(UINT64_MAX, 2u, 1u), UINT64_MAX);        // 2^65 - 2 does not fit
    EXPECT_EQ(fix_muldiv_u64(UINT64_MAX, 2u, 2u), UINT64_MAX);        // fits exactly
    EXPECT_EQ(fix_muldiv_u64(UINT64_MAX, 3u, 4u), 13835058055282163711u); // (3*2^64 - 3) / 4
}

TEST(FwBranchFix, U128ProductsShiftsAndCompare) {
    // (2^64 - 1)^2 = 2^128 - 2^65 + 1: hi = 2^64 - 2, lo = 1; the low half's sum carries.
    const fix_u128_t top = fix_sqr_u64(UINT64_MAX);
    EXPECT_EQ(top.hi, UINT64_MAX - 1u);
    EXPECT_EQ(top.lo, 1u);
    const fix_u128_t nine = fix_sqr_u64(3u); // no carry
    EXPECT_EQ(nine.hi, 0u);
    EXPECT_EQ(nine.lo, 9u);
    // (2^64 - 1) * (2^32 - 1) = 2^96 - 2^64 - 2^32 + 1: hi = 2^32 - 2, lo = 2^64 - 2^32 + 1.
    const fix_u128_t p = fix_mul_u64_u32(UINT64_MAX, UINT32_MAX);
    EXPECT_EQ(p.hi, 4294967294u);
    EXPECT_EQ(p.lo, 18446744069414584321u);
    const fix_u128_t s = fix_u128_shl(fix_u128_t{0u, 3u}, 63u); // 3 * 2^63 = 2^64 + 2^63
    EXPECT_EQ(s.hi, 1u);
    EXPECT_EQ(s.lo, 1ull << 63);
    EXPECT_TRUE(fix_u128_lt(fix_u128_t{0u, 5u}, fix_u128_t{1u, 0u}));  // high words decide
    EXPECT_FALSE(fix_u128_lt(fix_u128_t{1u, 0u}, fix_u128_t{0u, 5u})); // high larger
    EXPECT_TRUE(fix_u128_lt(fix_u128_t{1u, 2u}, fix_u128_t{1u, 3u}));  // equal highs: lows
    EXPECT_FALSE(fix_u128_lt(fix_u128_t{1u, 3u}, fix_u128_t{1u, 3u})); // equal: not less
}

// ---------------------------------------------------------------------------------------------
// config.c
// ---------------------------------------------------------------------------------------------

TEST(FwBranchConfig, DefaultsAreTheListingsForEveryJoint) {
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    EXPECT_EQ(cfg.version, CTL_CONFIG_VERSION);
    EXPECT_EQ(cfg.num_joints, 3u);
    EXPECT_EQ(cfg.tick_ns, 50000u);
    EXPECT_EQ(cfg.sample_divider, 5u);
    EXPECT_EQ(cfg.tv_ticks, 150u);
    EXPECT_EQ(cfg.valmin, 66); // 0.001 * 65536 = 65.5 -> 66
    // KM1..3 = 59.29, 90.25, 77.44: round(x * 65536) = 3885629, 5914624, 5075108.
    const q16_t km[3] = {3885629, 5914624, 5075108};
    for (uint32_t j = 0; j < CTL_MAX_JOINTS; j++) {
        EXPECT_EQ(cfg.joint[j].km, km[j % 3u]) << j;
        EXPECT_EQ(cfg.joint[j].k, kOne) << j;
        EXPECT_EQ(cfg.joint[j].k1, 39322) << j; // 0.6 * 65536 = 39321.6 -> 39322
        EXPECT_EQ(cfg.joint[j].k2, 10000 * kOne) << j;
        EXPECT_EQ(cfg.joint[j].vsat, 150 * kOne) << j;
    }
}

// ---------------------------------------------------------------------------------------------
// servo.c
// ---------------------------------------------------------------------------------------------

ctl_config_t default_cfg() {
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    return cfg;
}

servo_params_t gains(q16_t km, q16_t vsat, q16_t k1 = kOne, q16_t k2 = 10000 * kOne,
                     q16_t k = kOne) {
    servo_params_t p = default_cfg().joint[0];
    p.km = km;
    p.vsat = vsat;
    p.k1 = k1;
    p.k2 = k2;
    p.k = k;
    return p;
}

// One joint: its constants from (p, cfg) and its model reset at rest at position 0.
struct Joint {
    servo_consts_t k{};
    servo_t s{};
    bool ok = false;
    Joint(const servo_params_t &p, const ctl_config_t &cfg) {
        ok = servo_consts_init(&k, &p, &cfg);
        if (ok) {
            servo_reset(&s, &k, p.km, 0, 0);
        }
    }
};

TEST(FwBranchServo, ConstsInitRejectsEachGainOutsideItsRange) {
    const ctl_config_t cfg = default_cfg();
    const servo_params_t good = cfg.joint[0];
    servo_consts_t k;
    ASSERT_TRUE(servo_consts_init(&k, &good, &cfg));
    // config.h's ranges: KM (0, 1000], VSAT (0, 200], K2 > 0, K1 (0, 2], K [0, 10].
    const struct {
        const char *what;
        q16_t servo_params_t::*field;
        q16_t value;
    } bad[] = {
        {"km 0", &servo_params_t::km, 0},
        {"km > 1000", &servo_params_t::km, 1000 * kOne + 1},
        {"vsat 0", &servo_params_t::vsat, 0},
        {"vsat > 200", &servo_params_t::vsat, 200 * kOne + 1},
        {"k2 0", &servo_params_t::k2, 0},
        {"k1 0", &servo_params_t::k1, 0},
        {"k1 > 2", &servo_params_t::k1, 2 * kOne + 1},
        {"k < 0", &servo_params_t::k, -1},
        {"k > 10", &servo_params_t::k, 10 * kOne + 1},
    };
    for (const auto &b : bad) {
        servo_params_t p = good;
        p.*b.field = b.value;
        EXPECT_FALSE(servo_consts_init(&k, &p, &cfg)) << b.what;
    }
    // The ends of each range are accepted.
    servo_params_t edge = good;
    edge.km = 1000 * kOne;
    edge.vsat = 200 * kOne;
    edge.k1 = 2 * kOne;
    edge.k = 0;
    EXPECT_TRUE(servo_consts_init(&k, &edge, &cfg));
    edge.k = 10 * kOne;
    EXPECT_TRUE(servo_consts_init(&k, &edge, &cfg));
}

TEST(FwBranchServo, ConstsInitChecksTheProfileAndPtosOnlyChecksAlphaAndOmega) {
    ctl_config_t cfg = default_cfg();
    servo_consts_t k;
    cfg.profile = 2u; // no such profile
    EXPECT_FALSE(servo_consts_init(&k, &cfg.joint[0], &cfg));
    // The thesis profile ignores alpha and omega: out-of-range ones are accepted.
    cfg.profile = SERVO_PROFILE_THESIS;
    servo_params_t p = cfg.joint[0];
    p.alpha = 0;
    p.omega = 0;
    EXPECT_TRUE(servo_consts_init(&k, &p, &cfg));
    // PTOS: alpha [1/64, 1], omega [1, 20000] rad/s.
    cfg.profile = SERVO_PROFILE_PTOS;
    const struct {
        const char *what;
        q16_t alpha, omega;
        bool ok;
    } cases[] = {
        {"alpha < 1/64", kOne / 64 - 1, 2000 * kOne, false},
        {"alpha > 1", kOne + 1, 2000 * kOne, false},
        {"omega < 1", kOne / 2, kOne - 1, false},
        {"omega > 20000", kOne / 2, 20000 * kOne + 1, false},
        {"alpha 1/64, omega 1", kOne / 64, kOne, true},
        {"alpha 1, omega 20000", kOne, 20000 * kOne, true},
    };
    for (const auto &c : cases) {
        p = cfg.joint[0];
        p.alpha = c.alpha;
        p.omega = c.omega;
        EXPECT_EQ(servo_consts_init(&k, &p, &cfg), c.ok) << c.what;
    }
}

TEST(FwBranchServo, ConstsOfBothProfiles) {
    ctl_config_t cfg = default_cfg();
    servo_consts_t k;
    // Thesis: no PTOS constants, K1 as given, resync only when asked, the sqrt-free saturation
    // with xe_sat = ceil((150 * 2^32 - 2^15) / (10000 * 2^16)) = ceil(983.04) = 984.
    ASSERT_TRUE(servo_consts_init(&k, &cfg.joint[0], &cfg));
    EXPECT_EQ(k.h, 0);
    EXPECT_EQ(k.lin_g, 0);
    EXPECT_EQ(k.k1, 39322);
    EXPECT_FALSE(k.resync_always);
    EXPECT_TRUE(k.sat_fast);
    EXPECT_EQ(k.xe_sat, 984);
    cfg.resync_always = 1u;
    ASSERT_TRUE(servo_consts_init(&k, &cfg.joint[0], &cfg));
    EXPECT_TRUE(k.resync_always);
    // PTOS, alpha 0.5: h = sqrt(0.25) = 0.5 exactly (x = 2^30, no rounding up); lin_g =
    // omega * h = 1000; K1 = sqrt(alpha) = 0.70711 -> 46341; resync always; no fast path.
    cfg.resync_always = 0u;
    cfg.profile = SERVO_PROFILE_PTOS;
    servo_params_t p = cfg.joint[0];
    p.alpha = kOne / 2;
    ASSERT_TRUE(servo_consts_init(&k, &p, &cfg));
    EXPECT_EQ(k.h, kOne / 2);
    EXPECT_EQ(k.lin_g, 1000 * kOne);
    EXPECT_EQ(k.k1, 46341); // 0.70710678 * 65536 = 46340.95
    EXPECT_TRUE(k.resync_always);
    EXPECT_FALSE(k.sat_fast);
    EXPECT_EQ(k.xe_sat, Q16_MAX);
    // alpha 0.9 (58982): h = sqrt(58982 * 2^15) = 43962.74 -> rounds up to 43963.
    p.alpha = 58982;
    ASSERT_TRUE(servo_consts_init(&k, &p, &cfg));
    EXPECT_EQ(k.h, 43963);
}

TEST(FwBranchServo, NoFastSaturationWhenK2IsTooSmallForVToSaturate) {
    // VSAT 200, K2 = 2^-16 V per rad/s: xe_sat = 200 * 2^32 - 2^15 > Q16_MAX, so no q16 X'E
    // saturates V (sat_fast false), and servo_sat_side decides nothing.
    const ctl_config_t cfg = default_cfg();
    Joint j(gains(kOne, 200 * kOne, kOne, 1), cfg);
    ASSERT_TRUE(j.ok);
    EXPECT_FALSE(j.k.sat_fast);
    EXPECT_EQ(j.k.xe_sat, Q16_MAX);
    EXPECT_EQ(servo_sat_side(&j.s, &j.k, 100 * kOne), 0);
}

TEST(FwBranchServo, AK1IsRoundedToNearestInQ20) {
    const ctl_config_t cfg = default_cfg();
    // KM 2, VSAT 1: A = sqrt(2 * 2 * 1) = 2 exactly -> 2^21 in Q.20 (K1 = 1).
    Joint a(gains(2 * kOne, kOne), cfg);
    ASSERT_TRUE(a.ok);
    EXPECT_EQ(a.s.ak1_q20, 2097152);
    // KM 4, VSAT 1: A = sqrt(8) = 2.8284271 -> 2965820.80 in Q.20: rounds up to 2965821.
    Joint b(gains(4 * kOne, kOne), cfg);
    ASSERT_TRUE(b.ok);
    EXPECT_EQ(b.s.ak1_q20, 2965821);
    // K1 = 0.5 halves it: 2^20.
    Joint c(gains(2 * kOne, kOne, kOne / 2), cfg);
    ASSERT_TRUE(c.ok);
    EXPECT_EQ(c.s.ak1_q20, 1048576);
}

TEST(FwBranchServo, PtosConstantsAreZeroForTheThesisAndSaturateAtTheEnds) {
    ctl_config_t cfg = default_cfg();
    Joint thesis(cfg.joint[0], cfg);
    ASSERT_TRUE(thesis.ok);
    EXPECT_EQ(thesis.s.p_yl, 0);
    EXPECT_EQ(thesis.s.p_voff, 0);
    EXPECT_EQ(thesis.s.p_k2, 0);

    cfg.profile = SERVO_PROFILE_PTOS;
    // KM 1, VSAT 8, alpha 0.5 (h = 0.5), omega 2: a = 8 rad/s^2, yl = a / omega^2 = 2 rad,
    // voff = a * h / omega = 2 rad/s, K2' = omega / (KM * h) = 4 V per rad/s; all exact.
    servo_params_t p = gains(kOne, 8 * kOne);
    p.alpha = kOne / 2;
    p.omega = 2 * kOne;
    Joint mid(p, cfg);
    ASSERT_TRUE(mid.ok);
    EXPECT_EQ(mid.s.p_yl, 2 * kOne);
    EXPECT_EQ(mid.s.p_voff, 2 * kOne);
    EXPECT_EQ(mid.s.p_k2, 4 * kOne);

    // KM 1000, VSAT 200, omega 1: yl = 200000 rad does not fit q16: Q16_MAX.
    p = gains(1000 * kOne, 200 * kOne);
    p.alpha = kOne / 2;
    p.omega = kOne;
    Joint wide(p, cfg);
    ASSERT_TRUE(wide.ok);
    EXPECT_EQ(wide.s.p_yl, Q16_MAX);

    // KM = 2^-16 and alpha 1/64 (h = sqrt(1/128) = 0.0884 -> 5793): KM * h rounds to 0, so
    // K2' = omega / 0 is taken as the largest gain, Q16_MAX; KM 1, h 0.5, omega 20000:
    // K2' = 40000 V per rad/s, beyond q16: Q16_MAX too.
    p = gains(1, kOne);
    p.alpha = kOne / 64;
    p.omega = 2000 * kOne;
    Joint tiny(p, cfg);
    ASSERT_TRUE(tiny.ok);
    EXPECT_EQ(tiny.k.h, 5793);
    EXPECT_EQ(tiny.s.p_k2, Q16_MAX);
    p = gains(kOne, kOne);
    p.alpha = kOne / 2;
    p.omega = 20000 * kOne;
    Joint stiff(p, cfg);
    ASSERT_TRUE(stiff.ok);
    EXPECT_EQ(stiff.s.p_k2, Q16_MAX);
}

// The listing's SAMPLE section with the adaptation, T = 1 s (tick 1 ms, divider 1000) and
// VSAT 1 V so the estimate KS = |2 CR| / ((N T)^2 |V|) is in round numbers.
struct Adapting : Joint {
    static ctl_config_t config(bool resync_always) {
        ctl_config_t cfg = default_cfg();
        cfg.tick_ns = 1000000u;
        cfg.sample_divider = 1000u;
        cfg.adapt_km = 1u;
        cfg.resync_always = resync_always ? 1u : 0u;
        return cfg;
    }
    explicit Adapting(bool resync_always = false)
        : Joint(gains(10 * kOne, kOne), config(resync_always)) {}
    q16_t drive(q16_t r) {
        servo_out_t o;
        servo_drive(&s, &k, r, &o);
        return o.v;
    }
};

TEST(FwBranchServo, SampleWhileTheDriveIsOffDoesNothing) {
    // The listing: |V| < VALMIN -> no resync, N does not count (V = 0 after the reset).
    Adapting a;
    servo_sample(&a.s, &a.k, 5 * kOne, kOne);
    EXPECT_EQ(a.s.n, 0u);
    EXPECT_EQ(a.s.c, 0);
    EXPECT_EQ(a.s.cd, 0);
}

TEST(FwBranchServo, AdaptationEstimatesKmFromTheSecondSampleOn) {
    Adapting a;
    ASSERT_EQ(a.drive(100 * kOne), kOne); // far below the target: V = +VSAT = 1 V
    servo_sample(&a.s, &a.k, 0, 0);       // first sample: counts only
    EXPECT_EQ(a.s.n, 1u);
    EXPECT_EQ(a.s.km, 10 * kOne);
    // N = 1: KS = 2 * 10 rad / (1 s^2 * 1 V) = 20; the model takes CR, CR'.
    servo_sample(&a.s, &a.k, 10 * kOne, 0);
    EXPECT_EQ(a.s.km, 20 * kOne);
    EXPECT_EQ(a.s.c, 10 * kOne);
    EXPECT_EQ(a.s.n, 2u);
    // N = 2: KS = 2 * 10 / (4 * 1) = 5.
    ASSERT_EQ(a.drive(100 * kOne), kOne);
    servo_sample(&a.s, &a.k, 10 * kOne, 0);
    EXPECT_EQ(a.s.km, 5 * kOne);
    // N = 3, CR = 0: KS = 0 is no estimate: KM is kept.
    ASSERT_EQ(a.drive(100 * kOne), kOne);
    servo_sample(&a.s, &a.k, 0, 0);
    EXPECT_EQ(a.s.km, 5 * kOne);
    // N = 4, CR = 1000 rad: KS = 2000 / 16 = 125.
    ASSERT_EQ(a.drive(100 * kOne), kOne);
    servo_sample(&a.s, &a.k, 1000 * kOne, 0);
    EXPECT_EQ(a.s.km, 125 * kOne);
    // N = 5: N T = 5 s = 5e9 ns does not fit the estimate's 32 bits: no estimate, KM kept
    // (CR = 10 would have given 0.8).
    ASSERT_EQ(a.s.n, 5u);
    ASSERT_EQ(a.drive(2000 * kOne), kOne); // (a move that is still accelerating: C' < X')
    servo_sample(&a.s, &a.k, 10 * kOne, 0);
    EXPECT_EQ(a.s.km, 125 * kOne);
    EXPECT_EQ(a.s.n, 6u);
}

TEST(FwBranchServo, AdaptationClampsTheEstimateTo1000) {
    Adapting a;
    ASSERT_EQ(a.drive(100 * kOne), kOne);
    servo_sample(&a.s, &a.k, 0, 0);
    servo_sample(&a.s, &a.k, 1000 * kOne, 0); // KS = 2000 / (1 * 1) > 1000
    EXPECT_EQ(a.s.km, 1000 * kOne);
}

TEST(FwBranchServo, AdaptationStopsOnceTheMotorOutrunsTheCommand) {
    // The listing's SW: C' > X' ends the adaptation; KM is kept from then on.
    Adapting a;
    ASSERT_EQ(a.drive(100 * kOne), kOne);
    servo_sample(&a.s, &a.k, 0, 0);
    servo_sample(&a.s, &a.k, 10 * kOne, 30000 * kOne); // KS = 20; C' = 30000 rad/s
    ASSERT_EQ(a.s.km, 20 * kOne);
    ASSERT_FALSE(a.s.sw);
    servo_sample(&a.s, &a.k, 10 * kOne, 0); // C' (30000) > X' of the last drive
    EXPECT_TRUE(a.s.sw);
    EXPECT_EQ(a.s.km, 20 * kOne);
    ASSERT_EQ(a.drive(100 * kOne), kOne);    // the sample set C' = 0 again
    servo_sample(&a.s, &a.k, 100 * kOne, 0); // no estimate after SW (N = 3 would give 200 / 9)
    EXPECT_EQ(a.s.km, 20 * kOne);
    EXPECT_EQ(a.s.c, 100 * kOne); // the resync goes on
}

TEST(FwBranchServo, AdaptationWithResyncAlwaysAtZeroVoltsMakesNoEstimate) {
    // resync_always samples with V = 0 too; V = 0 gives no estimate (KS would divide by 0).
    Adapting a(true);
    servo_sample(&a.s, &a.k, 0, 0);
    EXPECT_EQ(a.s.n, 1u);
    servo_sample(&a.s, &a.k, 10 * kOne, 0);
    EXPECT_EQ(a.s.km, 10 * kOne);
    EXPECT_EQ(a.s.c, 10 * kOne);
    EXPECT_EQ(a.s.n, 2u);
}

// The thesis law with KM 0.5, VSAT 4 (A = sqrt(2 * 0.5 * 4) = 2), K1 = 1, K2 = 1, K = 1:
// V = LIMIT(+-4, 2 sqrt|E| sign(E) - C'), so V is X' itself at rest, in the linear band.
TEST(FwBranchServo, ExactDriveFollowsTheCurveBothWaysAndClampsAtVsat) {
    const ctl_config_t cfg = default_cfg();
    Joint j(gains(kOne / 2, 4 * kOne, kOne, kOne), cfg);
    ASSERT_TRUE(j.ok);
    ASSERT_EQ(j.s.ak1_q20, 2097152);
    const struct {
        q16_t e, v;
    } cases[] = {
        {kOne / 4, kOne},       // 2 * sqrt(0.25) = 1 (exact root)
        {-kOne / 4, -kOne},     // the other side
        {2 * kOne, 185364},     // 2 * sqrt(2) = 2.8284271 -> 185363.8 -> 185364
        {3 * kOne, 227023},     // 2 * sqrt(3) = 3.4641016 -> 227023.37 -> 227023
        {5 * kOne, 4 * kOne},   // 2 * sqrt(5) = 4.47 > VSAT: +VSAT
        {-5 * kOne, -4 * kOne}, // -VSAT
        {0, 0},
    };
    for (const auto &c : cases) {
        servo_reset(&j.s, &j.k, kOne / 2, 0, 0);
        servo_out_t o;
        servo_drive(&j.s, &j.k, c.e, &o);
        EXPECT_EQ(o.e, c.e);
        EXPECT_EQ(o.v, c.v) << c.e;
        EXPECT_EQ(j.s.v, c.v) << c.e;
        // At rest with K2 = 1 the velocity command equals V until V clamps.
        if (c.v != 4 * kOne && c.v != -4 * kOne) {
            EXPECT_EQ(o.xd, c.v) << c.e;
        }
    }
}

// PTOS with KM 1, VSAT 8, alpha 0.5, omega 2 (PtosConstants... above: yl 2 rad, voff 2 rad/s,
// K2' 4 V per rad/s, lin_g = omega * h = 1 per s).
struct Ptos : Joint {
    static ctl_config_t config() {
        ctl_config_t cfg = default_cfg();
        cfg.profile = SERVO_PROFILE_PTOS;
        return cfg;
    }
    static servo_params_t params() {
        servo_params_t p = gains(kOne, 8 * kOne);
        p.alpha = kOne / 2;
        p.omega = 2 * kOne;
        return p;
    }
    Ptos() : Joint(params(), config()) {}
    servo_out_t drive(q16_t e, q16_t rd, q16_t cd) {
        servo_reset(&s, &k, kOne, 0, cd);
        servo_out_t o;
        servo_drive_ff(&s, &k, e, rd, &o);
        return o;
    }
};

TEST(FwBranchServo, PtosLinearZoneIsProportionalToTheError) {
    Ptos p;
    ASSERT_TRUE(p.ok);
    // |E| = 1 <= yl: X' = 1 * 1 = 1 rad/s, V = 4 * (1 - 0) = 4 V.
    servo_out_t o = p.drive(kOne, 0, 0);
    EXPECT_EQ(o.xd, kOne);
    EXPECT_EQ(o.v, 4 * kOne);
    // E = -0.5 with the reference moving at +0.25 rad/s: X' = -0.5 + 0.25, V = -1 V.
    o = p.drive(-kOne / 2, kOne / 4, 0);
    EXPECT_EQ(o.xd, -kOne / 4);
    EXPECT_EQ(o.v, -kOne);
    // The zone's edge, |E| = yl = 2: still linear, X' = 2, V = 8 = VSAT.
    o = p.drive(2 * kOne, 0, 0);
    EXPECT_EQ(o.xd, 2 * kOne);
    EXPECT_EQ(o.v, 8 * kOne);
}

TEST(FwBranchServo, PtosCurveBeyondTheLinearZone) {
    Ptos p;
    ASSERT_TRUE(p.ok);
    // |E| = 4.5 > yl: f = sqrt(2 * 0.5 * 8 * 4.5) - 2 = 6 - 2 = 4 rad/s. With C' = 3.5 rad/s,
    // V = 4 * (4 - 3.5) = 2 V. K1 = sqrt(alpha) is 46341 / 65536 = 0.70710754, 1.1e-6 above
    // sqrt(0.5): the curve is 6.0000064 (0.4 LSB high), so V within 4 * 1 LSB + rounding.
    servo_out_t o = p.drive(9 * kOne / 2, 0, 7 * kOne / 2);
    EXPECT_NEAR(o.xd, 4 * kOne, 1);
    EXPECT_NEAR(o.v, 2 * kOne, 5);
    // The other side, at rest: X' = -4, V = 4 * -4 = -16 V: -VSAT.
    o = p.drive(-9 * kOne / 2, 0, 0);
    EXPECT_NEAR(o.xd, -4 * kOne, 1);
    EXPECT_EQ(o.v, -8 * kOne);
    // |E| = 5 (sqrt(5 * 2^48) = 37514995.45: the root is not rounded up, unlike 4.5's):
    // f = sqrt(40) - 2 = 4.3245553 rad/s = 283414.1 raw, V = 4 * 4.32 = 17.3 V: +VSAT.
    o = p.drive(5 * kOne, 0, 0);
    EXPECT_NEAR(o.xd, 283414, 2);
    EXPECT_EQ(o.v, 8 * kOne);
}

TEST(FwBranchServo, PtosCurveBelowHalfAnLsbIsZero) {
    // KM = VSAT = 2^-16, alpha 1, omega 1: a = 2^-32 rad/s^2, so yl = a / omega^2 and voff =
    // a h / omega are 0 raw, and |E| = 2^-16 rad is beyond the linear zone. The law's
    // f = sqrt(2 a |E|) - voff = 2^-23.5 rad/s is 0.006 LSB: X' = 0 (mag rounds to 0, which is
    // not above voff = 0), and V = K2' * 0 = 0.
    ctl_config_t cfg = default_cfg();
    cfg.profile = SERVO_PROFILE_PTOS;
    servo_params_t p = gains(1, 1);
    p.alpha = kOne;
    p.omega = kOne;
    Joint j(p, cfg);
    ASSERT_TRUE(j.ok);
    ASSERT_EQ(j.s.p_yl, 0);
    ASSERT_EQ(j.s.p_voff, 0);
    servo_out_t o;
    servo_drive_ff(&j.s, &j.k, 1, 0, &o);
    EXPECT_EQ(o.xd, 0);
    EXPECT_EQ(o.v, 0);
    // At |E| = 1 rad the curve is 2^-15.5 * 2^16 = 1.41 LSB: mag = round(23 * 2^24 / 2^28) = 1
    // (A K1 = sqrt(2 * 2^-32 * 2^8) rounded to 23 in Q.20), above voff: X' = -1 for E < 0.
    servo_reset(&j.s, &j.k, 1, 0, 0);
    servo_drive_ff(&j.s, &j.k, -kOne, 0, &o);
    EXPECT_EQ(j.s.ak1_q20, 23);
    EXPECT_EQ(o.xd, -1);
}

// Issue 16 finding (coverage): beyond the linear zone, PTOS computed f = mag - voff from the
// saturated mag and voff. When both exceed Q16_MAX, f was 0 where the law's f is above Q16_MAX:
// the servo commanded X' = rd (no approach, V = 0) for a target far away. Now voff is kept in 64
// bits and the difference saturated. KM 1000, VSAT 200, alpha 1 (h = 0.70711), omega 4: a =
// 200000, yl = a / omega^2 = 12500 rad, voff = a h / omega = 35355.3 rad/s. At E = 13000 rad,
// sqrt(2 a E) = 72111 rad/s, so the law's f = 36756 rad/s: saturated, X' = Q16_MAX.
TEST(FwBranchServo, PtosFarBeyondTheLinearZoneStillApproaches) {
    ctl_config_t cfg = default_cfg();
    cfg.profile = SERVO_PROFILE_PTOS;
    servo_params_t p = gains(1000 * kOne, 200 * kOne);
    p.alpha = kOne;
    p.omega = 4 * kOne;
    Joint j(p, cfg);
    ASSERT_TRUE(j.ok);
    ASSERT_EQ(j.s.p_yl, 12500 * kOne);
    // voff = (a / omega) h = 50000 h rad/s, exactly in q16 (a / omega is a whole 50000), beyond
    // Q16_MAX; h = sqrt(1/2) = 46341 / 65536 within an LSB.
    EXPECT_NEAR(j.k.h, 46341, 1);
    EXPECT_EQ(j.s.p_voff, int64_t{50000} * j.k.h);
    EXPECT_GT(j.s.p_voff, int64_t{Q16_MAX});
    servo_out_t o;
    servo_drive_ff(&j.s, &j.k, 13000 * kOne, 0, &o);
    EXPECT_EQ(o.xd, Q16_MAX);
    // V = K2' (X' - C') with K2' = omega / (KM h) = 0.0056569 V per rad/s and X' saturated at
    // 32768 rad/s: 185.36 V, a drive toward the target (the law's unsaturated X' would give VSAT);
    // K2' is truncated to q16 (370 / 65536 here), so within 1 LSB of K2' times 32768: 0.5 V.
    EXPECT_NEAR(o.v / 65536.0, 4.0 / (1000.0 * std::sqrt(0.5)) * 32768.0, 0.5);
}

TEST(FwBranchServo, TheModelVelocitySaturatesAtTheEndsOfQ16) {
    // K = 0 (no velocity feedback, allowed): X'E = X' > 0 whatever C', so V = +VSAT even at
    // C' = Q16_MAX, and C' + KM V tick overflows: it stays Q16_MAX (saturating add, a > 0);
    // likewise -VSAT at C' = Q16_MIN stays Q16_MIN.
    const ctl_config_t cfg = default_cfg();
    const servo_params_t p = gains(cfg.joint[0].km, 150 * kOne, 39322, 10000 * kOne, 0);
    Joint j(p, cfg);
    ASSERT_TRUE(j.ok);
    servo_out_t o;
    servo_reset(&j.s, &j.k, p.km, 0, Q16_MAX);
    servo_drive(&j.s, &j.k, 100 * kOne, &o);
    EXPECT_EQ(o.v, 150 * kOne);
    EXPECT_EQ(j.s.cd, Q16_MAX);
    EXPECT_GT(j.s.c, 0);
    servo_reset(&j.s, &j.k, p.km, 0, Q16_MIN);
    servo_drive(&j.s, &j.k, -100 * kOne, &o);
    EXPECT_EQ(o.v, -150 * kOne);
    EXPECT_EQ(j.s.cd, Q16_MIN);
    EXPECT_LT(j.s.c, 0);
}

TEST(FwBranchServo, TheErrorSaturatesAndItsMagnitudeToo) {
    // E = R - C beyond q16 saturates toward R's side: Q16_MAX - (-1) -> Q16_MAX, Q16_MIN - 1 ->
    // Q16_MIN; |Q16_MIN| is taken as Q16_MAX for the curve: V = -VSAT.
    const ctl_config_t cfg = default_cfg();
    Joint j(cfg.joint[0], cfg);
    servo_out_t o;
    servo_reset(&j.s, &j.k, cfg.joint[0].km, -kOne, 0);
    servo_drive(&j.s, &j.k, Q16_MAX, &o);
    EXPECT_EQ(o.e, Q16_MAX);
    EXPECT_EQ(o.v, 150 * kOne);
    servo_reset(&j.s, &j.k, cfg.joint[0].km, kOne, 0);
    servo_drive(&j.s, &j.k, Q16_MIN, &o);
    EXPECT_EQ(o.e, Q16_MIN);
    EXPECT_EQ(o.v, -150 * kOne);
    EXPECT_LT(o.xd, 0);
}

TEST(FwBranchServo, AdaptationWithAZeroSamplePeriodMakesNoEstimate) {
    // servo_consts_init does not check the tick (ctl_init does: >= 1 us): with tick 0 the
    // sample period N T is 0 and the estimate, which divides by it, is not made.
    ctl_config_t cfg = default_cfg();
    cfg.tick_ns = 0u;
    cfg.adapt_km = 1u;
    Joint j(gains(10 * kOne, kOne), cfg);
    ASSERT_TRUE(j.ok);
    servo_out_t o;
    servo_drive(&j.s, &j.k, 100 * kOne, &o);
    ASSERT_EQ(o.v, kOne);
    servo_sample(&j.s, &j.k, 0, 0);
    servo_sample(&j.s, &j.k, 10 * kOne, 0); // with T = 1 s this would be KS = 20
    EXPECT_EQ(j.s.km, 10 * kOne);
    EXPECT_EQ(j.s.c, 10 * kOne);
    EXPECT_EQ(j.s.n, 2u);
}

TEST(FwBranchServo, SatSideComparesProductsBelow2To64ByTheirLowWords) {
    // KM = 2^-16, VSAT 1, K1 1: A K1 = sqrt(2 * 2^-16) = 0.0055243 -> ak1 = round(sqrt(2^25))
    // = 5793 in Q.20; xe_sat = ceil((2^32 - 2^15) / (10000 * 2^16)) = ceil(6.55) = 7. At rest
    // t1 = 7: toward is certain when ak1^2 |E_raw| 2^34 >= ((2 t1 - 1) 2^28 + ak1)^2 =
    // 3489666721^2 = 1.2178e19; both sides below 2^64 (high words 0, the low words decide):
    // |E| = 22 raw: 5793^2 * 22 * 2^34 = 1.268e19, certain: +VSAT (X' = 0.0055243 sqrt(22 / 2^16)
    // = 6.63 raw, rounded 7 >= xe_sat). |E| = 21: 1.2107e19, not certain, and t2 = -7 < 0:
    // undecided; X' = 6.48 raw -> 6, V = K2 X'E = 10000 * 6 raw = 60000 raw (linear band).
    const ctl_config_t cfg = default_cfg();
    Joint j(gains(1, kOne), cfg);
    ASSERT_TRUE(j.ok);
    ASSERT_EQ(j.s.ak1_q20, 5793);
    ASSERT_EQ(j.k.xe_sat, 7);
    EXPECT_EQ(servo_sat_side(&j.s, &j.k, 22), 1);
    EXPECT_EQ(servo_sat_side(&j.s, &j.k, 21), 0);
    servo_out_t o;
    servo_drive(&j.s, &j.k, 22, &o);
    EXPECT_EQ(o.xd, 7);
    EXPECT_EQ(o.v, kOne);
    servo_reset(&j.s, &j.k, 1, 0, 0);
    servo_drive(&j.s, &j.k, 21, &o);
    EXPECT_EQ(o.xd, 6);
    EXPECT_EQ(o.v, 60000);
}

// servo_sat_side against the law, listing gains on joint 1 (KM 59.29, VSAT 150, K1 0.6, K 1,
// K2 10000: xe_sat = 984 raw, ~0.015 rad/s): +1 = V is +VSAT, -1 = -VSAT, 0 = undecided.
TEST(FwBranchServo, SatSideDecidesTowardAwayOrNothing) {
    const ctl_config_t cfg = default_cfg();
    Joint j(cfg.joint[0], cfg);
    ASSERT_TRUE(j.ok);
    auto side = [&](q16_t e, q16_t cd) {
        j.s.cd = cd;
        return servo_sat_side(&j.s, &j.k, e);
    };
    // E = 0.1 rad at rest: X' = 80 * sqrt(0.1) = 25 rad/s >> 0.015: toward (+VSAT); E < 0: -VSAT.
    EXPECT_EQ(side(kOne / 10, 0), 1);
    EXPECT_EQ(side(-kOne / 10, 0), -1);
    // Moving away from the target at 1 rad/s: t1 = xe_sat + K C' sign(E) = 984 - 65536 <= 0:
    // toward without a product.
    EXPECT_EQ(side(kOne / 10, -kOne), 1);
    EXPECT_EQ(side(-kOne / 10, kOne), -1);
    // Moving toward it at 1000 rad/s, far faster than X' = 25: away (brake).
    EXPECT_EQ(side(kOne / 10, 1000 * kOne), -1);
    EXPECT_EQ(side(-kOne / 10, -1000 * kOne), 1);
    // K C' = 32767.99 rad/s toward it: t1 = 984 + Q16_MAX is beyond any X'; away decides.
    EXPECT_EQ(side(kOne / 10, Q16_MAX), -1);
    // E = 0 at rest: X' = 0, X'E = 0, V = 0 (linear band): undecided (t2 = -984 < 0).
    EXPECT_EQ(side(0, 0), 0);
    // On the curve, C' = X'(E): X'E = 0 and V = 0, the linear band: undecided. X' for E = 6553
    // raw (0.09999 rad) with the quantised gains: A K1 = round(sqrt(2 KM_raw VSAT_raw 2^8)) K1_raw
    // / 2^16 = 83908684 in Q.20 (80.02), sqrt|E| = round(sqrt(6553 * 2^32)), X' = round(A K1
    // sqrt|E| / 2^28) = 1658315 raw (25.304 rad/s; in real numbers 133.37 * 0.6 * sqrt(0.099991)).
    EXPECT_EQ(side(kOne / 10, 1658315), 0);
    servo_out_t o;
    j.s.cd = 1658315;
    servo_drive(&j.s, &j.k, kOne / 10, &o);
    EXPECT_EQ(o.xd, 1658315);
    EXPECT_EQ(o.v, 0);
}

TEST(FwBranchServo, SatSideAwayIsCertainOnlyWhenP2ReachesAK1) {
    // KM 1000, VSAT 200, K1 1: A K1 = sqrt(400000) = 632.5, ak1 = 632.5 * 2^20 > 2^28. With
    // C' = xe_sat = ceil((200 * 2^32 - 2^15) / (10000 * 2^16)) = 1311 raw: t1 = 2622, t2 = 0,
    // P2 = 2^28 < ak1, so "mag <= t2" is not decided from the products (P2 - ak1 < 0). E = 0:
    // mag = 0 < t1, not toward either: undecided (0). E = 2^-16 rad: X' = 632.5 * 2^-8 = 2.47
    // rad/s = 161900 raw >= t1 by far: toward (+1).
    const ctl_config_t cfg = default_cfg();
    Joint j(gains(1000 * kOne, 200 * kOne), cfg);
    ASSERT_TRUE(j.ok);
    ASSERT_EQ(j.k.xe_sat, 1311);
    ASSERT_GT(j.s.ak1_q20, 1 << 28);
    j.s.cd = 1311;
    EXPECT_EQ(servo_sat_side(&j.s, &j.k, 0), 0);
    EXPECT_EQ(servo_sat_side(&j.s, &j.k, 1), 1);
    // V itself, the exact way, for E = 0 and C' = 1311 raw: X' = 0, X'E = -1311 raw, K2 X'E =
    // 10000 * -1311 raw = -200.04 V: -VSAT. The products cannot prove it (P2 < ak1), so
    // servo_drive_v takes the square root: the same V and model state.
    servo_t copy = j.s;
    servo_out_t o;
    servo_drive(&copy, &j.k, 0, &o);
    EXPECT_EQ(o.v, -200 * kOne);
    q16_t e;
    EXPECT_EQ(servo_drive_v(&j.s, &j.k, 0, 0, &e), -200 * kOne);
    EXPECT_EQ(j.s.c, copy.c);
    EXPECT_EQ(j.s.cd, copy.cd);
}

TEST(FwBranchServo, SatSideAwayWithoutProductsWhenKCdSaturatesAndXeSatIsOne) {
    // VSAT 0.25 V, K2 20000: N = 0.25 * 2^32 - 2^15 = 1073709056 <= K2_raw = 1310720000, so
    // xe_sat = 1. E < 0 and K C' = 10 * -3300 rad/s saturates to Q16_MIN: kcs = 2^31,
    // t2 = 2^31 - 1 = Q16_MAX: away certain, V = -sign(E) VSAT = +0.25 V (brake).
    const ctl_config_t cfg = default_cfg();
    Joint j(gains(kOne, kOne / 4, kOne, 20000 * kOne, 10 * kOne), cfg);
    ASSERT_TRUE(j.ok);
    ASSERT_EQ(j.k.xe_sat, 1);
    j.s.cd = -3300 * kOne;
    EXPECT_EQ(servo_sat_side(&j.s, &j.k, -kOne), 1);
    servo_out_t o;
    servo_drive(&j.s, &j.k, -kOne, &o);
    EXPECT_EQ(o.v, kOne / 4);
}

TEST(FwBranchServo, DriveVTakesTheFastPathOnlyWhenTheAdaptationIsNotRunning) {
    const ctl_config_t cfg = default_cfg();
    // No adaptation: E = 1 rad at rest saturates: V = +VSAT without X' (s->xd left as it was,
    // 0 after the reset), C' += dv_sat, the same model state as servo_drive.
    Joint fast(cfg.joint[0], cfg);
    servo_t ref = fast.s;
    servo_out_t o;
    servo_drive(&ref, &fast.k, kOne, &o);
    q16_t e;
    EXPECT_EQ(servo_drive_v(&fast.s, &fast.k, kOne, 0, &e), 150 * kOne);
    EXPECT_EQ(e, kOne);
    EXPECT_EQ(fast.s.cd, fast.s.dv_sat);
    EXPECT_EQ(fast.s.cd, ref.cd);
    EXPECT_EQ(fast.s.c, ref.c);
    EXPECT_EQ(fast.s.xd, 0);
    // -1 rad: -VSAT, C' -= dv_sat.
    servo_reset(&fast.s, &fast.k, cfg.joint[0].km, 0, 0);
    EXPECT_EQ(servo_drive_v(&fast.s, &fast.k, -kOne, 0, &e), -150 * kOne);
    EXPECT_EQ(fast.s.cd, -fast.s.dv_sat);
    // Adaptation running (sw false): always exact, X' written (80 * sqrt(1) = 80.0 rad/s ...).
    ctl_config_t acfg = cfg;
    acfg.adapt_km = 1u;
    Joint adapting(cfg.joint[0], acfg);
    EXPECT_EQ(servo_drive_v(&adapting.s, &adapting.k, kOne, 0, &e), 150 * kOne);
    EXPECT_EQ(adapting.s.xd, o.xd);
    // ... and once it has finished (sw true) the fast path again: X' not written.
    servo_reset(&adapting.s, &adapting.k, cfg.joint[0].km, 0, 0);
    adapting.s.sw = true;
    EXPECT_EQ(servo_drive_v(&adapting.s, &adapting.k, kOne, 0, &e), 150 * kOne);
    EXPECT_EQ(adapting.s.xd, 0);
    // In the linear band (E = 0 at rest) the exact way: V = 0, and X' = 0 written.
    servo_reset(&fast.s, &fast.k, cfg.joint[0].km, 0, 0);
    fast.s.xd = 12345;
    EXPECT_EQ(servo_drive_v(&fast.s, &fast.k, 0, 0, &e), 0);
    EXPECT_EQ(fast.s.xd, 0);
}

TEST(FwBranchServo, DriveVOfPtosIsDriveFf) {
    Ptos p;
    ASSERT_TRUE(p.ok);
    // E = 1 rad, rd = 0.25: X' = 1.25, V = 4 * 1.25 = 5 V (servo_drive_ff's, see above).
    servo_reset(&p.s, &p.k, kOne, 0, 0);
    q16_t e;
    EXPECT_EQ(servo_drive_v(&p.s, &p.k, kOne, kOne / 4, &e), 5 * kOne);
    EXPECT_EQ(e, kOne);
    EXPECT_EQ(p.s.xd, 5 * kOne / 4);
}

// ---------------------------------------------------------------------------------------------
// seq.c
// ---------------------------------------------------------------------------------------------

ctl_config_t seq_cfg(seq_method_t m = SEQ_METHOD_POSITION, seq_excitation_t x = SEQ_EXC_STEP,
                     uint32_t tv = 4u, uint32_t tstep = 8u) {
    ctl_config_t cfg = default_cfg();
    cfg.method = m;
    cfg.excitation = x;
    cfg.tv_ticks = tv;
    cfg.tstep_ticks = tstep;
    return cfg;
}

struct Seq {
    seq_t s{};
    Wp ref{};
    seq_events_t ev{};
    explicit Seq(const ctl_config_t &cfg, const Wp &initial = Wp{}) {
        seq_init(&s, &cfg, initial.data());
    }
    seq_status_t push(const Wp &w) { return seq_push(&s, w.data()); }
    seq_status_t push_km(const Wp &w, const Wp &km) { return seq_push_km(&s, w.data(), km.data()); }
    seq_status_t push_timed(const Wp &w, uint32_t ticks) {
        return seq_push_timed(&s, w.data(), nullptr, ticks);
    }
    void step(q16_t err) {
        const Wp e{err, err, err};
        seq_step(&s, e.data(), ref.data(), &ev);
    }
    void near() { step(0); }
    void far() { step(Q16_MAX); }
};

Wp wp(q16_t a, q16_t b = 0, q16_t c = 0) {
    return Wp{a, b, c};
}

TEST(FwBranchSeq, InitHoldsTheInitialReference) {
    Seq q(seq_cfg(), wp(kOne, 2 * kOne, 3 * kOne));
    EXPECT_EQ(q.s.state, SEQ_IDLE);
    EXPECT_EQ(q.s.active, SEQ_NONE);
    q.near();
    EXPECT_EQ(q.ref, wp(kOne, 2 * kOne, 3 * kOne)); // IDLE: no step, the initial reference
    EXPECT_EQ(q.ev.done_count, 0u);
}

TEST(FwBranchSeq, PushChecksStateCapacityTicksAndRanges) {
    Seq q(seq_cfg());
    const q16_t lim = q.s.pos_limit;
    EXPECT_EQ(q.push_timed(wp(kOne), SEQ_MAX_WAYPOINT_TICKS), SEQ_OK); // the longest allowed
    // Each range check on its own is a final WAYPOINT_RANGE fault: a fresh sequencer each.
    const struct {
        const char *what;
        Wp w;
        bool with_km;
        Wp km;
        uint32_t ticks;
    } bad[] = {
        {"above pos_limit", wp(0, lim + 1), false, Wp{}, 0u},
        {"below -pos_limit", wp(0, 0, -lim - 1), false, Wp{}, 0u},
        {"KM < 0", wp(kOne), true, wp(0, -1), 0u},
        {"KM > 1000", wp(kOne), true, wp(0, 0, 1000 * kOne + 1), 0u},
        {"ticks > max", wp(kOne), false, Wp{}, SEQ_MAX_WAYPOINT_TICKS + 1u},
    };
    for (const auto &b : bad) {
        Seq f(seq_cfg());
        const seq_status_t st =
            seq_push_timed(&f.s, b.w.data(), b.with_km ? b.km.data() : nullptr, b.ticks);
        EXPECT_EQ(st, SEQ_ERR_RANGE) << b.what;
        EXPECT_EQ(f.s.state, SEQ_FAULT) << b.what;
        EXPECT_EQ(f.s.fault, SEQ_FAULT_WAYPOINT_RANGE) << b.what;
        EXPECT_EQ(f.s.count, 0u) << b.what;
        // A final fault refuses every later push.
        EXPECT_EQ(f.push(wp(kOne)), SEQ_ERR_STATE) << b.what;
    }
    // The limits themselves and KM 0 and 1000 are accepted.
    EXPECT_EQ(q.push_km(wp(lim, -lim), wp(0, 1000 * kOne)), SEQ_OK);
    EXPECT_EQ(q.s.count, 2u);
    // After end of path: refused, no fault.
    seq_end_of_path(&q.s);
    EXPECT_EQ(q.push(wp(kOne)), SEQ_ERR_STATE);
    EXPECT_EQ(q.s.state, SEQ_IDLE);
}

TEST(FwBranchSeq, AFullFifoIsAnOverflowFaultAlsoDuringAPause) {
    Seq q(seq_cfg());
    for (uint32_t i = 0; i < SEQ_FIFO_LEN; i++) {
        ASSERT_EQ(q.push(wp(static_cast<q16_t>(i + 1u))), SEQ_OK) << i;
    }
    EXPECT_EQ(seq_free(&q.s), 0u);
    Seq paused = q;
    EXPECT_EQ(q.push(wp(kOne)), SEQ_ERR_FULL);
    EXPECT_EQ(q.s.state, SEQ_FAULT);
    EXPECT_EQ(q.s.fault, SEQ_FAULT_FIFO_OVERFLOW);
    EXPECT_EQ(q.s.before_fault, SEQ_IDLE);
    // Paused (EXTERNAL): the overflow replaces the pause's fault and RESUME cannot clear it.
    seq_set_fault(&paused.s, SEQ_FAULT_EXTERNAL);
    EXPECT_EQ(paused.push(wp(kOne)), SEQ_ERR_FULL);
    EXPECT_EQ(paused.s.fault, SEQ_FAULT_FIFO_OVERFLOW);
    EXPECT_FALSE(seq_resume(&paused.s));
    EXPECT_EQ(paused.s.state, SEQ_FAULT);
}

TEST(FwBranchSeq, PausedAcceptsPushesAndAFinalFaultDoesNot) {
    Seq q(seq_cfg());
    seq_start(&q.s);
    seq_set_fault(&q.s, SEQ_FAULT_EXTERNAL);
    EXPECT_EQ(q.push(wp(kOne)), SEQ_OK); // a pause keeps taking waypoints
    // A range fault during the pause is final (replaces EXTERNAL, state stays FAULT).
    EXPECT_EQ(q.push(wp(Q16_MAX)), SEQ_ERR_RANGE);
    EXPECT_EQ(q.s.fault, SEQ_FAULT_WAYPOINT_RANGE);
    EXPECT_EQ(q.push(wp(kOne)), SEQ_ERR_STATE);
    EXPECT_FALSE(seq_resume(&q.s));
    // A second fault does not overwrite the first.
    seq_set_fault(&q.s, SEQ_FAULT_SENSOR_RANGE);
    EXPECT_EQ(q.s.fault, SEQ_FAULT_WAYPOINT_RANGE);
}

TEST(FwBranchSeq, StartOnlyFromIdleAndResumeOnlyFromAnExternalFault) {
    Seq q(seq_cfg());
    EXPECT_FALSE(seq_resume(&q.s)); // not faulted
    seq_start(&q.s);
    EXPECT_EQ(q.s.state, SEQ_RUNNING);
    seq_set_fault(&q.s, SEQ_FAULT_EXTERNAL);
    seq_start(&q.s); // not IDLE: nothing
    EXPECT_EQ(q.s.state, SEQ_FAULT);
    EXPECT_TRUE(seq_resume(&q.s));
    EXPECT_EQ(q.s.state, SEQ_RUNNING);
    EXPECT_EQ(q.s.fault, SEQ_FAULT_NONE);
    // FAULT stops the sequencer: no step, the reference held.
    seq_set_fault(&q.s, SEQ_FAULT_SENSOR_RANGE);
    ASSERT_EQ(q.push(wp(kOne)), SEQ_ERR_STATE);
    q.near();
    EXPECT_EQ(q.ref, Wp{});
    EXPECT_EQ(q.s.active, SEQ_NONE);
}

TEST(FwBranchSeq, PositionStepWaitsForEveryJointWithinValmin) {
    Seq q(seq_cfg());
    ASSERT_EQ(q.push(wp(kOne, -kOne)), SEQ_OK);
    seq_start(&q.s);
    q.far(); // takes waypoint 0 (STEP: the reference is there at once)
    EXPECT_EQ(q.s.active, 0u);
    EXPECT_EQ(q.ref, wp(kOne, -kOne));
    EXPECT_EQ(q.ev.done_count, 0u);
    // Joint 2 still too far: not done.
    const Wp e{0, 0, q.s.valmin};
    seq_step(&q.s, e.data(), q.ref.data(), &q.ev);
    EXPECT_EQ(q.ev.done_count, 0u);
    EXPECT_FALSE(q.ev.underrun);
    // All within VALMIN: done; the FIFO is empty, not end of path: an underrun, still RUNNING.
    q.near();
    EXPECT_EQ(q.ev.done_count, 1u);
    EXPECT_EQ(q.ev.done_first, 0u);
    EXPECT_TRUE(q.ev.underrun);
    EXPECT_EQ(q.s.underruns, 1u);
    EXPECT_EQ(q.s.state, SEQ_RUNNING);
    // End of path while waiting: DONE at the next step.
    seq_end_of_path(&q.s);
    q.near();
    EXPECT_EQ(q.s.state, SEQ_DONE);
    EXPECT_FALSE(q.ev.underrun);
    EXPECT_EQ(q.push(wp(0)), SEQ_ERR_STATE); // DONE refuses pushes
    q.far();
    EXPECT_EQ(q.ref, wp(kOne, -kOne)); // DONE holds the last waypoint
}

TEST(FwBranchSeq, RepeatsAreDoneAtOnceAndReportedInOrder) {
    Seq q(seq_cfg());
    ASSERT_EQ(q.push(wp(kOne)), SEQ_OK);
    ASSERT_EQ(q.push(wp(kOne)), SEQ_OK);    // a repeat of waypoint 0
    ASSERT_EQ(q.push(wp(kOne, 1)), SEQ_OK); // differs in joint 1 only
    ASSERT_EQ(q.push(wp(kOne, 1)), SEQ_OK); // a repeat
    seq_end_of_path(&q.s);
    seq_start(&q.s);
    q.far();
    EXPECT_EQ(q.s.active, 0u);
    q.near(); // 0 done, 1 (repeat) done at once, 2 applied
    EXPECT_EQ(q.ev.done_first, 0u);
    EXPECT_EQ(q.ev.done_count, 2u);
    EXPECT_EQ(q.s.active, 2u);
    EXPECT_EQ(q.ref, wp(kOne, 1));
    q.near(); // 2 done, 3 (repeat) done, FIFO empty at end of path: DONE
    EXPECT_EQ(q.ev.done_first, 2u);
    EXPECT_EQ(q.ev.done_count, 2u);
    EXPECT_EQ(q.s.state, SEQ_DONE);
}

TEST(FwBranchSeq, TheFifoWrapsAround) {
    // Push 64 and take 63 (63 done waypoints): head is 63, so the next pushes wrap the tail
    // (63 + 1 -> 0) and then the head (63 + 1 -> 0); every waypoint comes out in order.
    Seq q(seq_cfg());
    for (uint32_t i = 0; i < SEQ_FIFO_LEN; i++) {
        ASSERT_EQ(q.push(wp(static_cast<q16_t>(i + 1u))), SEQ_OK);
    }
    seq_start(&q.s);
    q.far();
    for (uint32_t i = 1; i < SEQ_FIFO_LEN; i++) {
        q.near();
        ASSERT_EQ(q.s.active, i);
        ASSERT_EQ(q.ref[0], static_cast<q16_t>(i + 1u));
    }
    EXPECT_EQ(q.s.head, 0u);             // took entry 63: head wrapped to 0
    ASSERT_EQ(q.push(wp(1000)), SEQ_OK); // tail = head + count = 0
    ASSERT_EQ(q.push(wp(2000)), SEQ_OK);
    q.near();
    EXPECT_EQ(q.s.active, SEQ_FIFO_LEN);
    EXPECT_EQ(q.ref[0], 1000);
    q.near();
    EXPECT_EQ(q.ref[0], 2000);
    // Head 2: the 63rd push goes to 2 + 62 = 64, past the end: entry 0.
    for (uint32_t i = 0; i < SEQ_FIFO_LEN - 1u; i++) {
        ASSERT_EQ(q.push(wp(static_cast<q16_t>(3000 + i))), SEQ_OK);
    }
    EXPECT_EQ(q.s.head, 2u);
    q.near();
    EXPECT_EQ(q.ref[0], 3000);
}

TEST(FwBranchSeq, RampMovesByWholeLsbsAndRemainders) {
    // RAMP over tv = 4 ticks from 0 to 10 LSB: 10 = 2 * 4 + 2: +2 each tick and the remainder
    // 2/4 once every other tick: 2, 5, 7, 10. Then to 0 on joint 0 (-10 = -2 * 4 - 2):
    // 8, 5, 3, 0; joint 1 from 0 to 8 exactly (no remainder): 2, 4, 6, 8.
    Seq q(seq_cfg(SEQ_METHOD_POSITION, SEQ_EXC_RAMP, 4u));
    ASSERT_EQ(q.push(wp(10, 0)), SEQ_OK);
    ASSERT_EQ(q.push(wp(0, 8)), SEQ_OK);
    seq_start(&q.s);
    const q16_t up[4] = {2, 5, 7, 10};
    for (int t = 0; t < 4; t++) {
        q.near(); // |E| small but the ramp is not finished: not done
        EXPECT_EQ(q.ref[0], up[t]) << t;
        EXPECT_EQ(q.ev.done_count, 0u) << t;
        EXPECT_EQ(q.s.ramp[0].vel, 0) << t; // no rate without feed_rate (thesis profile)
    }
    const q16_t down[4] = {8, 5, 3, 0};
    const q16_t up8[4] = {2, 4, 6, 8};
    for (int t = 0; t < 4; t++) {
        q.near();
        EXPECT_EQ(q.ref[0], down[t]) << t;
        EXPECT_EQ(q.ref[1], up8[t]) << t;
    }
    EXPECT_EQ(q.ev.done_count, 0u);
    q.near();
    EXPECT_EQ(q.ev.done_count, 1u); // the ramp is over and |E| < VALMIN
}

TEST(FwBranchSeq, PtosFeedsTheRampRateForward) {
    // feed_rate (PTOS): rate = delta / (n tick) = 1 rad / (4 * 50 us) = 5000 rad/s, while the
    // ramp moves; 0 after it. A STEP (n = 1) has no rate.
    ctl_config_t cfg = seq_cfg(SEQ_METHOD_POSITION, SEQ_EXC_RAMP, 4u);
    cfg.profile = SERVO_PROFILE_PTOS;
    Seq q(cfg);
    ASSERT_EQ(q.push(wp(kOne)), SEQ_OK);
    seq_start(&q.s);
    for (int t = 0; t < 4; t++) {
        q.far();
        EXPECT_EQ(q.s.ramp[0].vel, 5000 * kOne) << t;
        EXPECT_EQ(q.s.ramp[1].vel, 0) << t; // joint 1 does not move: rate 0
    }
    q.far();
    EXPECT_EQ(q.s.ramp[0].vel, 0);
    cfg.excitation = SEQ_EXC_STEP;
    Seq st(cfg);
    ASSERT_EQ(st.push(wp(kOne)), SEQ_OK);
    seq_start(&st.s);
    st.far();
    EXPECT_EQ(st.s.ramp[0].vel, 0);
    EXPECT_EQ(st.ref[0], kOne);
}

TEST(FwBranchSeq, VelocityMethodAdvancesEveryTstepTicks) {
    Seq q(seq_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_STEP, 4u, 3u));
    ASSERT_EQ(q.push(wp(kOne)), SEQ_OK);
    ASSERT_EQ(q.push(wp(2 * kOne)), SEQ_OK);
    seq_start(&q.s);
    q.far(); // applied, elapsed 1
    q.far(); // 2
    q.far(); // 3
    EXPECT_EQ(q.ev.done_count, 0u);
    q.far(); // elapsed 3 >= tstep: done whatever |E|, the next applied
    EXPECT_EQ(q.ev.done_count, 1u);
    EXPECT_EQ(q.ref[0], 2 * kOne);
}

TEST(FwBranchSeq, TimedWaypointsScaleTheirRampAndTheirTime) {
    // tv 4, tstep 8. ticks 16: tstep 16, ramp 4 * 16 / 8 = 8 ticks. ticks 1: ramp 4 / 8 = 0 ->
    // at least 1 (a step). STEP excitation: n = 1 whatever the ticks.
    Seq q(seq_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_RAMP, 4u, 8u));
    ASSERT_EQ(q.push_timed(wp(8 * kOne), 16u), SEQ_OK);
    ASSERT_EQ(q.push_timed(wp(0), 1u), SEQ_OK);
    seq_start(&q.s);
    q.far();
    EXPECT_EQ(q.s.ramp[0].n, 8u);
    EXPECT_EQ(q.s.active_tstep, 16u);
    EXPECT_EQ(q.ref[0], kOne); // 8 rad over 8 ticks: 1 rad a tick
    for (int t = 0; t < 16; t++) {
        q.far();
    }
    EXPECT_EQ(q.s.active, 1u);
    EXPECT_EQ(q.s.ramp[0].n, 1u);
    EXPECT_EQ(q.s.active_tstep, 1u);
    EXPECT_EQ(q.ref[0], 0);
    // The longest ramp: tv = 2^31 - 1, tstep 1, ticks 2^24: tv * ticks / tstep > 2^31 - 1 is
    // clamped to 2^31 - 1 ticks.
    Seq longest(seq_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_RAMP, 0x7FFFFFFFu, 1u));
    ASSERT_EQ(longest.push_timed(wp(kOne), SEQ_MAX_WAYPOINT_TICKS), SEQ_OK);
    seq_start(&longest.s);
    longest.far();
    EXPECT_EQ(longest.s.ramp[0].n, 0x7FFFFFFFu);
    // STEP: timed, but n stays 1.
    Seq step(seq_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_STEP, 4u, 8u));
    ASSERT_EQ(step.push_timed(wp(kOne), 16u), SEQ_OK);
    seq_start(&step.s);
    step.far();
    EXPECT_EQ(step.s.ramp[0].n, 1u);
    EXPECT_EQ(step.s.active_tstep, 16u);
}

TEST(FwBranchSeq, DoneFinishesARampAVelocityWaypointLeftRising) {
    // Velocity method, tstep 1 < tv 4: the waypoint is done before its ramp has risen; DONE
    // goes on ramping to it: 0.25, then (DONE) 0.5, 0.75, 1, and holds 1.
    Seq q(seq_cfg(SEQ_METHOD_VELOCITY, SEQ_EXC_RAMP, 4u, 1u));
    ASSERT_EQ(q.push(wp(kOne)), SEQ_OK);
    seq_end_of_path(&q.s);
    seq_start(&q.s);
    q.far();
    EXPECT_EQ(q.ref[0], kOne / 4);
    q.far();
    EXPECT_EQ(q.s.state, SEQ_DONE);
    EXPECT_EQ(q.ref[0], kOne / 2);
    q.far();
    q.far();
    EXPECT_EQ(q.ref[0], kOne);
    q.far();
    EXPECT_EQ(q.ref[0], kOne);
}

TEST(FwBranchSeq, AScheduledKmIsFlaggedOnlyWhenNonZero) {
    Seq q(seq_cfg());
    ASSERT_EQ(q.push_km(wp(kOne), Wp{}), SEQ_OK);                // all 0: keep
    ASSERT_EQ(q.push_km(wp(2 * kOne), wp(0, 5 * kOne)), SEQ_OK); // joint 1: KM 5
    seq_start(&q.s);
    q.far();
    EXPECT_FALSE(q.s.km_new);
    q.near();
    EXPECT_TRUE(q.s.km_new);
    EXPECT_EQ(q.s.target_km[1], 5 * kOne);
    EXPECT_EQ(q.s.target_km[0], 0);
}

// ---------------------------------------------------------------------------------------------
// ctl.c
// ---------------------------------------------------------------------------------------------

TEST(FwBranchCtl, InitRejectsEachBadSetting) {
    const struct {
        const char *what;
        void (*mutate)(ctl_config_t &);
        ctl_status_t st;
    } cases[] = {
        {"version", [](ctl_config_t &c) { c.version = 2u; }, CTL_ERR_VERSION},
        {"0 joints", [](ctl_config_t &c) { c.num_joints = 0u; }, CTL_ERR_JOINTS},
        {"4 joints", [](ctl_config_t &c) { c.num_joints = CTL_MAX_JOINTS + 1u; }, CTL_ERR_JOINTS},
        {"tick < 1 us", [](ctl_config_t &c) { c.tick_ns = 999u; }, CTL_ERR_TICK},
        {"tick > 1 ms", [](ctl_config_t &c) { c.tick_ns = 1000001u; }, CTL_ERR_TICK},
        {"divider 0", [](ctl_config_t &c) { c.sample_divider = 0u; }, CTL_ERR_TICK},
        {"divider > 10000", [](ctl_config_t &c) { c.sample_divider = 10001u; }, CTL_ERR_TICK},
        {"T > 1 s",
         [](ctl_config_t &c) {
             c.tick_ns = 1000000u;
             c.sample_divider = 1001u;
         },
         CTL_ERR_TICK},
        {"method", [](ctl_config_t &c) { c.method = 2u; }, CTL_ERR_SEQ},
        {"excitation", [](ctl_config_t &c) { c.excitation = 2u; }, CTL_ERR_SEQ},
        {"tv 0", [](ctl_config_t &c) { c.tv_ticks = 0u; }, CTL_ERR_SEQ},
        {"tv >= 2^31", [](ctl_config_t &c) { c.tv_ticks = 0x80000000u; }, CTL_ERR_SEQ},
        {"tstep 0", [](ctl_config_t &c) { c.tstep_ticks = 0u; }, CTL_ERR_SEQ},
        {"valmin 0", [](ctl_config_t &c) { c.valmin = 0; }, CTL_ERR_SEQ},
        {"pos_limit 0", [](ctl_config_t &c) { c.pos_limit = 0; }, CTL_ERR_SEQ},
        {"pos_limit > 16000", [](ctl_config_t &c) { c.pos_limit = 16000 * Q16_ONE + 1; },
         CTL_ERR_SEQ},
        {"joint 2 gain", [](ctl_config_t &c) { c.joint[2].km = 0; }, CTL_ERR_GAIN},
    };
    const Wp zero{};
    for (const auto &c : cases) {
        ctl_config_t cfg = default_cfg();
        c.mutate(cfg);
        ctl_t ctl;
        EXPECT_EQ(ctl_init(&ctl, &cfg, zero.data()), c.st) << c.what;
        EXPECT_EQ(ctl.seq.state, SEQ_FAULT) << c.what;
        EXPECT_EQ(ctl.seq.fault, SEQ_FAULT_BAD_CONFIG) << c.what;
        EXPECT_EQ(ctl.cfg.num_joints, 0u) << c.what;
    }
    // The largest T, 1 s exactly, is accepted.
    ctl_config_t cfg = default_cfg();
    cfg.tick_ns = 1000000u;
    cfg.sample_divider = 1000u;
    ctl_t ctl;
    EXPECT_EQ(ctl_init(&ctl, &cfg, zero.data()), CTL_OK);
}

TEST(FwBranchCtl, InitRejectsAnInitialPositionBeyondTheLimit) {
    const ctl_config_t cfg = default_cfg();
    ctl_t ctl;
    Wp above{0, cfg.pos_limit + 1, 0};
    EXPECT_EQ(ctl_init(&ctl, &cfg, above.data()), CTL_ERR_SEQ);
    Wp below{0, 0, -cfg.pos_limit - 1};
    EXPECT_EQ(ctl_init(&ctl, &cfg, below.data()), CTL_ERR_SEQ);
    Wp edge{cfg.pos_limit, -cfg.pos_limit, 0};
    EXPECT_EQ(ctl_init(&ctl, &cfg, edge.data()), CTL_OK);
    EXPECT_EQ(ctl.servo[0].c, cfg.pos_limit);
    EXPECT_EQ(ctl.seq.state, SEQ_IDLE);
}

struct Ctl {
    ctl_t c{};
    ctl_input_t in{};
    ctl_output_t out{};
    explicit Ctl(const ctl_config_t &cfg) {
        const Wp zero{};
        EXPECT_EQ(ctl_init(&c, &cfg, zero.data()), CTL_OK);
    }
    void tick() { ctl_tick(&c, &in, &out); }
};

TEST(FwBranchCtl, ASensorBeyondTheLimitFaultsAndDrivesNothing) {
    const ctl_config_t cfg = default_cfg();
    for (const q16_t pos : {cfg.pos_limit + 1, -cfg.pos_limit - 1, Q16_MIN, Q16_MAX}) {
        Ctl t(cfg);
        ASSERT_EQ(ctl_push_waypoint(&t.c, wp(kOne).data()), SEQ_OK);
        ctl_start(&t.c);
        t.tick();
        ASSERT_EQ(t.out.volt[0], 150 * kOne); // driving toward 1 rad
        t.in.pos[1] = pos;
        t.in.vel[1] = 7;
        t.tick();
        EXPECT_EQ(t.out.state, static_cast<uint32_t>(SEQ_FAULT)) << pos;
        EXPECT_EQ(t.out.fault, static_cast<uint32_t>(SEQ_FAULT_SENSOR_RANGE)) << pos;
        for (uint32_t j = 0; j < CTL_MAX_JOINTS; j++) {
            EXPECT_EQ(t.out.volt[j], 0) << j;
            EXPECT_EQ(t.out.err[j], 0) << j;
            EXPECT_EQ(t.out.model_pos[j], t.in.pos[j]) << j; // the model follows the sensors
        }
        EXPECT_EQ(t.c.servo[1].cd, 7);
        EXPECT_EQ(t.out.ref[0], kOne);
    }
    // The limits themselves are in range.
    Ctl t(cfg);
    ctl_start(&t.c);
    t.in.pos[0] = cfg.pos_limit;
    t.in.pos[1] = -cfg.pos_limit;
    t.tick();
    EXPECT_EQ(t.out.state, static_cast<uint32_t>(SEQ_RUNNING));
}

TEST(FwBranchCtl, ResumeAfterAnExternalFaultDrivesAgain) {
    Ctl t(default_cfg());
    ASSERT_EQ(ctl_push_waypoint_km(&t.c, wp(kOne).data(), nullptr), SEQ_OK);
    ctl_start(&t.c);
    ctl_fault(&t.c, SEQ_FAULT_EXTERNAL);
    t.tick();
    EXPECT_EQ(t.out.volt[0], 0);
    EXPECT_EQ(t.out.state, static_cast<uint32_t>(SEQ_FAULT));
    EXPECT_TRUE(ctl_resume(&t.c));
    EXPECT_EQ(ctl_fifo_free(&t.c), SEQ_FIFO_LEN - 1u);
    t.tick();
    EXPECT_EQ(t.out.volt[0], 150 * kOne);
    EXPECT_EQ(t.out.wp_index, 0u);
    EXPECT_FALSE(ctl_resume(&t.c)); // nothing to resume
}

TEST(FwBranchCtl, AScheduledKmReachesTheServoOfItsJointOnly) {
    Ctl t(default_cfg());
    const Wp km{0, 40 * kOne, 0};
    ASSERT_EQ(ctl_push_waypoint_timed(&t.c, wp(kOne).data(), km.data(), 0u), SEQ_OK);
    ctl_end_of_path(&t.c);
    ctl_start(&t.c);
    const q16_t km0 = t.c.servo[0].km;
    t.tick();
    EXPECT_EQ(t.c.servo[1].km, 40 * kOne);
    EXPECT_EQ(t.c.servo[0].km, km0);
    EXPECT_FALSE(t.c.seq.km_new);
}

TEST(FwBranchCtl, FewerJointsZeroTheRestOfTheOutputs) {
    ctl_config_t cfg = default_cfg();
    cfg.num_joints = 1u;
    Ctl t(cfg);
    ASSERT_EQ(ctl_push_waypoint(&t.c, wp(kOne, 99, 99).data()), SEQ_OK);
    ctl_start(&t.c);
    t.in.pos[1] = Q16_MAX; // not a joint in use: not checked
    t.tick();
    EXPECT_EQ(t.out.state, static_cast<uint32_t>(SEQ_RUNNING));
    EXPECT_EQ(t.out.volt[0], 150 * kOne);
    for (uint32_t j = 1; j < CTL_MAX_JOINTS; j++) {
        EXPECT_EQ(t.out.volt[j], 0) << j;
        EXPECT_EQ(t.out.ref[j], 0) << j;
        EXPECT_EQ(t.out.model_pos[j], 0) << j;
        EXPECT_EQ(t.out.err[j], 0) << j;
    }
}

TEST(FwBranchCtl, TheSamplePhaseRestartsWhenTheTickCounterWraps) {
    // phase == tick % sample_divider (5), and 0 again when tick wraps at 2^32. From tick
    // 2^32 - 2 (phase (2^32 - 2) % 5 = 4): tick 2^32 - 1 has phase 0 (a sample), and tick 0,
    // after the wrap, has phase 0 again (a sample), then 1.
    Ctl t(default_cfg());
    ctl_start(&t.c);
    t.c.tick = UINT32_MAX - 1u;
    t.c.phase = 4u;
    t.tick();
    EXPECT_EQ(t.out.tick, UINT32_MAX - 1u);
    EXPECT_EQ(t.c.phase, 0u);
    t.tick();
    EXPECT_EQ(t.out.tick, UINT32_MAX);
    EXPECT_EQ(t.c.tick, 0u);
    EXPECT_EQ(t.c.phase, 0u);
    t.tick();
    EXPECT_EQ(t.out.tick, 0u);
    EXPECT_EQ(t.c.phase, 1u);
}

} // namespace
