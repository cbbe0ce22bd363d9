/* Fixed-point arithmetic for the firmware core: Q15.16 (q16_t) and helpers, integer only. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_FIX_H
#define PFR_FIX_H

#include <stdbool.h>
#include <stdint.h>

/*
 * Formats (one typedef, one prefix each; see STYLE.md):
 *   q16_t  Q15.16 in int32_t: value = raw / 2^16. Range [-32768, 32768 - 2^-16], LSB 1.53e-5.
 *          Used for every physical quantity on the API: positions (rad), velocities (rad/s),
 *          voltages (V), gains (K, K1, K2, KM).
 *   q32_t  Q31.32 in int64_t: value = raw / 2^32. For per-tick constants that are much smaller than
 *          one LSB of q16 (tick length T in s, KM*T); only ever multiplied by a q16, see
 * q16_mul_q32.
 *
 * Rounding: every operation rounds to nearest, ties away from zero, unless its name says
 * otherwise. Saturating variants clamp to [Q16_MIN, Q16_MAX]; the plain ones are only used where a
 * comment shows the result is in range. No value is reserved as an error sentinel.
 */
typedef int32_t q16_t;
typedef int64_t q32_t;

#define Q16_ONE ((q16_t)0x00010000)
#define Q16_MAX ((q16_t)INT32_MAX)
#define Q16_MIN ((q16_t)INT32_MIN)
#define Q16_FRAC_BITS 16
#define Q32_ONE ((q32_t)1 << 32)

/* Compile-time q16 of the positive ratio n/d, rounded (e.g. Q16_RATIO(5929, 100) = 59.29). */
#define Q16_RATIO(n, d) ((q16_t)((((int64_t)(n)*65536) + ((d) / 2)) / (d)))

/* Clamp a 64-bit intermediate into q16 range. */
static inline q16_t q16_sat64(int64_t v) {
    if (v > (int64_t)Q16_MAX) {
        return Q16_MAX;
    }
    if (v < (int64_t)Q16_MIN) {
        return Q16_MIN;
    }
    return (q16_t)v;
}

/* Arithmetic shift right by s with rounding to nearest, ties away from zero. s in [1, 62].
 * |v| must be below 2^63 - 2^(s-1), which every caller's bound guarantees. */
static inline int64_t fix_rshift_round(int64_t v, unsigned s) {
    const int64_t half = (int64_t)1 << (s - 1u);
    if (v >= 0) {
        return (v + half) >> s;
    }
    return -((-v + half) >> s);
}

static inline q16_t q16_from_int(int32_t i) {
    return q16_sat64((int64_t)i * Q16_ONE);
}

/* a + b and a - b, saturated: the same values as q16_sat64 of the exact 64-bit sum, computed in
 * 32 bits (on the Cortex-M3 an ADDS/SUBS and an overflow test instead of 64-bit compares). On
 * overflow the exact result lies beyond the range on a's side: a + b overflows only when a and b
 * share a sign, a - b only when they differ, so the sign of a picks Q16_MAX or Q16_MIN. */
static inline q16_t q16_add_sat(q16_t a, q16_t b) {
    int32_t r;
    if (__builtin_add_overflow(a, b, &r)) {
        return (a < 0) ? Q16_MIN : Q16_MAX;
    }
    return r;
}
static inline q16_t q16_sub_sat(q16_t a, q16_t b) {
    int32_t r;
    if (__builtin_sub_overflow(a, b, &r)) {
        return (a < 0) ? Q16_MIN : Q16_MAX;
    }
    return r;
}

static inline q16_t q16_abs_sat(q16_t a) {
    return (a == Q16_MIN) ? Q16_MAX : (a < 0 ? -a : a);
}

/* a*b, rounded, saturated. The 64-bit product of two int32 cannot overflow. */
static inline q16_t q16_mul_sat(q16_t a, q16_t b) {
    return q16_sat64(fix_rshift_round((int64_t)a * (int64_t)b, 16u));
}

/* a/b, rounded, saturated; b == 0 gives Q16_MAX or Q16_MIN by the sign of a (0/0 gives 0). */
q16_t q16_div_sat(q16_t a, q16_t b);

/* a (q16) times c (q32), rounded to q16, saturated. The 64-bit product must not overflow: each
 * caller shows |a| * |c| < 2^62 for its quantities (host-side conversions live in
 * host/include/pfr/common/fixq.hpp, never here: the core has no floating point). */
static inline q16_t q16_mul_q32(q16_t a, q32_t c) {
    return q16_sat64(fix_rshift_round((int64_t)a * c, 32u));
}

/* Square root of a non-negative q16, rounded to nearest q16 (exact: the result r minimises
 * |r - sqrt(a)| over all q16). Negative input gives 0. */
q16_t q16_sqrt(q16_t a);

/* floor(sqrt(v)) for a 64-bit unsigned integer, exact. */
uint32_t fix_isqrt64(uint64_t v);

/* The same function (bit-identical for every v), multiply-only: a table seed and Newton steps on
 * 1/sqrt, ~12 multiplies instead of 32 data-dependent iterations; about 6x faster on the host.
 * Its result is checked exactly (r^2 <= v < (r+1)^2) and falls back to fix_isqrt64 otherwise. */
uint32_t fix_isqrt64_fast(uint64_t v);

/* floor(a*b/c) for unsigned a (64-bit), b and c (32-bit, c != 0), with an exact 96-bit
 * intermediate; saturates to UINT64_MAX when the quotient does not fit. */
uint64_t fix_muldiv_u64(uint64_t a, uint32_t b, uint32_t c);

/* Unsigned 128-bit integers for exact comparisons of products (servo_sat_side). Two
 * implementations of the same values: portable C, where every product is 32x32 -> 64 bits (one
 * UMULL on the Cortex-M3, which has no __int128), and the compiler's unsigned __int128 where it has
 * one (x86-64: one 64x64 -> 128 MUL). PFR_FIX_PORTABLE_U128 forces the portable one: the firmware
 * tests' private copy of the core (tests/firmware, pfr_fwt_core_ubsan) is built with it, so the
 * host runs the target's arithmetic too, and sat_decision_test checks it against __int128. */
#if defined(__SIZEOF_INT128__) && !defined(PFR_FIX_PORTABLE_U128)
__extension__ typedef unsigned __int128 fix_u128_t;

static inline fix_u128_t fix_mul_u64_u32(uint64_t a, uint32_t b) {
    return (fix_u128_t)a * b;
}
static inline fix_u128_t fix_sqr_u64(uint64_t a) {
    return (fix_u128_t)a * a;
}
static inline fix_u128_t fix_u128_shl(fix_u128_t a, unsigned s) {
    return a << s;
}
static inline bool fix_u128_lt(fix_u128_t a, fix_u128_t b) {
    return a < b;
}
#else
/* value = hi*2^64 + lo. */
typedef struct {
    uint64_t hi, lo;
} fix_u128_t;

/* a*b, exact (< 2^96). */
static inline fix_u128_t fix_mul_u64_u32(uint64_t a, uint32_t b) {
    const uint32_t a0 = (uint32_t)a, a1 = (uint32_t)(a >> 32);
    const uint64_t lo = (uint64_t)a0 * b;
    const uint64_t mid = (uint64_t)a1 * b + (lo >> 32); /* <= (2^32-1)^2 + 2^32 - 1 < 2^64 */
    const fix_u128_t r = {mid >> 32, (mid << 32) | (uint32_t)lo};
    return r;
}

/* a^2, exact. */
static inline fix_u128_t fix_sqr_u64(uint64_t a) {
    const uint32_t a0 = (uint32_t)a, a1 = (uint32_t)(a >> 32);
    const uint64_t p01 = (uint64_t)a0 * a1;
    /* a^2 = a1^2 * 2^64 + p01 * 2^33 + a0^2, and p01 * 2^33 = (p01 >> 31) * 2^64 + (p01 << 33). */
    const uint64_t lo = (uint64_t)a0 * a0 + (p01 << 33);
    const uint64_t carry = (lo < (p01 << 33)) ? 1u : 0u;
    const fix_u128_t r = {(uint64_t)a1 * a1 + (p01 >> 31) + carry, lo};
    return r;
}

/* a * 2^s for s in [1, 63]; the caller shows a * 2^s < 2^128. */
static inline fix_u128_t fix_u128_shl(fix_u128_t a, unsigned s) {
    const fix_u128_t r = {(a.hi << s) | (a.lo >> (64u - s)), a.lo << s};
    return r;
}

static inline bool fix_u128_lt(fix_u128_t a, fix_u128_t b) {
    return a.hi < b.hi || (a.hi == b.hi && a.lo < b.lo);
}
#endif

#endif
