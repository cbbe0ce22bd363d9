/* Built-in self-check shared by every port: fixed-point spot checks and a closed-loop command hash.
 */
/* SPDX-License-Identifier: MIT */
#include "selftest.h"

#include "ctl.h"
#include "fix.h"

typedef struct {
    q16_t a, b, want;
} fix_case_t;

uint32_t selftest_fix(void) {
    uint32_t bad = 0;
    /* Branch coverage (make coverage): each "!= want ? 1 : 0" below is the self-check's failure
     * path, taken only when the fixed-point code itself is wrong (a miscompile, a broken port):
     * no test reaches it with fix.c as it is, so these are not counted. GCOVR_EXCL_BR_START */
    /* Products and quotients worked out by hand: raw = value * 65536. */
    static const fix_case_t mul[] = {
        {3 * Q16_ONE, 2 * Q16_ONE, 6 * Q16_ONE},   /* 3 * 2 = 6 */
        {Q16_ONE / 2, -Q16_ONE / 2, -Q16_ONE / 4}, /* 0.5 * -0.5 = -0.25 */
        {1, Q16_ONE / 2, 1},                       /* 2^-16 * 0.5 = 2^-17: tie, away from 0 */
        {-1, Q16_ONE / 2, -1},                     /* -2^-17: tie, away from 0 */
        {30000 * Q16_ONE, 2 * Q16_ONE, Q16_MAX},   /* 60000 saturates */
    };
    for (uint32_t i = 0; i < sizeof(mul) / sizeof(mul[0]); i++) {
        bad += (q16_mul_sat(mul[i].a, mul[i].b) != mul[i].want) ? 1u : 0u;
    }
    static const fix_case_t div[] = {
        {6 * Q16_ONE, 2 * Q16_ONE, 3 * Q16_ONE}, /* 6 / 2 = 3 */
        {Q16_ONE, 3 * Q16_ONE, 21845},           /* 1/3 = 21845.33 LSB -> 21845 */
        {2 * Q16_ONE, 3 * Q16_ONE, 43691},       /* 2/3 = 43690.67 LSB -> 43691 */
        {-Q16_ONE, 0, Q16_MIN},                  /* x/0 saturates by the sign of x */
    };
    for (uint32_t i = 0; i < sizeof(div) / sizeof(div[0]); i++) {
        bad += (q16_div_sat(div[i].a, div[i].b) != div[i].want) ? 1u : 0u;
    }
    /* sqrt(4) = 2; sqrt(2) = 1.41421356 * 65536 = 92681.9 -> 92682; sqrt(2^-16) = 2^-8 = 256. */
    bad += (q16_sqrt(4 * Q16_ONE) != 2 * Q16_ONE) ? 1u : 0u;
    bad += (q16_sqrt(2 * Q16_ONE) != 92682) ? 1u : 0u;
    bad += (q16_sqrt(1) != 256) ? 1u : 0u;
    bad += (q16_sqrt(-5) != 0) ? 1u : 0u;
    /* floor(sqrt(2^64 - 1)) = 2^32 - 1; 10^6 * 10^6 / 7 = 142857142857.14 -> 142857142857. */
    bad += (fix_isqrt64(UINT64_MAX) != UINT32_MAX) ? 1u : 0u;
    bad += (fix_muldiv_u64(1000000u, 1000000u, 7u) != 142857142857u) ? 1u : 0u;
    /* GCOVR_EXCL_BR_STOP */
    return bad;
}

/* FNV-1a, 32-bit, over the little-endian bytes of each value. */
static uint32_t fnv1a_q16(uint32_t h, q16_t v) {
    const uint32_t u = (uint32_t)v;
    for (unsigned s = 0; s < 32u; s += 8u) {
        h ^= (u >> s) & 0xFFu;
        h *= 16777619u;
    }
    return h;
}

uint32_t selftest_ctl_hash(uint32_t *ticks_run) {
    static ctl_t c; /* static: too large for a small MCU stack */
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    const q16_t zero[CTL_MAX_JOINTS] = {0};
    /* The defaults are valid: never true (a guard; make coverage does not count it). */
    if (ctl_init(&c, &cfg, zero) != CTL_OK) { /* GCOVR_EXCL_BR_LINE */
        *ticks_run = 0;
        return 0;
    }
    /* Waypoints in motor rad, including a repeat (done at once) and a reversal. */
    static const q16_t wps[][3] = {
        {Q16_RATIO(2, 10), Q16_RATIO(1, 10), -Q16_RATIO(1, 10)},
        {Q16_RATIO(5, 10), Q16_RATIO(3, 10), 0},
        {Q16_RATIO(5, 10), Q16_RATIO(3, 10), 0},
        {-Q16_RATIO(2, 10), 0, Q16_RATIO(1, 10)},
    };
    for (uint32_t i = 0; i < sizeof(wps) / sizeof(wps[0]); i++) {
        (void)ctl_push_waypoint(&c, wps[i]);
    }
    ctl_end_of_path(&c);
    ctl_start(&c);

    /* Integer plant: a double integrator with 90 % of the model's gain, so the resync matters.
     * vel += V * (0.9*KM*tick); pos += (vel0 + vel1) * tick/2. */
    q32_t plant_kt[CTL_MAX_JOINTS];
    for (uint32_t j = 0; j < cfg.num_joints; j++) {
        plant_kt[j] = (c.servo[j].kmt * 9) / 10;
    }
    ctl_input_t in = {{0}, {0}};
    ctl_output_t out;
    uint32_t h = 2166136261u;
    uint32_t t = 0;
    /* The scenario is DONE after 1028 ticks: the loop always ends at the break below, never at
     * the 40000-tick cap, and the result is always h (make coverage counts neither). */
    for (; t < 40000u; t++) { /* GCOVR_EXCL_BR_LINE */
        ctl_tick(&c, &in, &out);
        for (uint32_t j = 0; j < cfg.num_joints; j++) {
            h = fnv1a_q16(h, out.volt[j]);
            const q16_t v1 = q16_add_sat(in.vel[j], q16_mul_q32(out.volt[j], plant_kt[j]));
            const int64_t dp = ((int64_t)in.vel[j] + v1) * c.k[j].half_t;
            in.pos[j] = q16_sat64((int64_t)in.pos[j] + fix_rshift_round(dp, 32u));
            in.vel[j] = v1;
        }
        if (out.state != (uint32_t)SEQ_RUNNING) {
            t++;
            break;
        }
    }
    *ticks_run = t;
    return (out.state == (uint32_t)SEQ_DONE) ? h : 0u; /* GCOVR_EXCL_BR_LINE (above) */
}
