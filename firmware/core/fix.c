/* Fixed-point arithmetic: the out-of-line operations of fix.h (division, square roots, muldiv). */
/* SPDX-License-Identifier: MIT */
#include "fix.h"

q16_t q16_div_sat(q16_t a, q16_t b) {
    if (b == 0) {
        return (a > 0) ? Q16_MAX : (a < 0 ? Q16_MIN : 0);
    }
    /* |a| * 2^16 < 2^47 and |b| >= 1: the quotient is < 2^47, no 64-bit overflow. */
    const bool neg = (a < 0) != (b < 0);
    const uint64_t ua = (a < 0) ? (uint64_t)(-(int64_t)a) : (uint64_t)a;
    const uint64_t ub = (b < 0) ? (uint64_t)(-(int64_t)b) : (uint64_t)b;
    const uint64_t num = ua << 16;
    uint64_t q = num / ub;
    const uint64_t r = num % ub;
    if (2u * r >= ub) { /* round half away from zero */
        q++;
    }
    const int64_t sq = neg ? -(int64_t)q : (int64_t)q;
    return q16_sat64(sq);
}

uint32_t fix_isqrt64(uint64_t v) {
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

q16_t q16_sqrt(q16_t a) {
    if (a <= 0) {
        return 0;
    }
    /* sqrt(raw/2^16) * 2^16 = sqrt(raw * 2^16). Round to nearest: r = floor(sqrt(x)); take r+1
     * when x > r^2 + r, i.e. sqrt(x) > r + 1/2 (x is an integer, so x == r^2 + r + 1/4 cannot
     * happen and there are no ties). */
    const uint64_t x = (uint64_t)a << 16;
    uint64_t r = fix_isqrt64(x);
    if (x > r * r + r) {
        r++;
    }
    return (q16_t)r; /* sqrt(2^47) < 2^24: in range */
}

uint64_t fix_muldiv_u64(uint64_t a, uint32_t b, uint32_t c) {
    if (c == 0u) {
        return UINT64_MAX;
    }
    /* 96-bit product as three 32-bit digits d2:d1:d0. */
    const uint64_t lo = (a & 0xFFFFFFFFu) * b;
    const uint64_t hi = (a >> 32) * b + (lo >> 32);
    const uint32_t d[3] = {(uint32_t)(hi >> 32), (uint32_t)hi, (uint32_t)lo};
    /* Schoolbook long division by a one-digit divisor: each partial (r<<32|digit) < c*2^32. */
    uint64_t r = 0;
    uint32_t q[3];
    for (int i = 0; i < 3; i++) {
        const uint64_t cur = (r << 32) | d[i];
        q[i] = (uint32_t)(cur / c);
        r = cur % c;
    }
    if (q[0] != 0u) {
        return UINT64_MAX;
    }
    return ((uint64_t)q[1] << 32) | q[2];
}
