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

/* Seeds for fix_isqrt64_fast: W[i] = round(2^33.5 / sqrt(i + 32.5)) ~ 2^46 / sqrt(a) for the 96
 * buckets a >> 25 = i + 32 of a normalised a in [2^30, 2^32); all in (2^30, 2^31]. Regenerate with
 *   python3 -c "import math; print([round(2**33.5 / math.sqrt(i + 32.5)) for i in range(96)])" */
static const uint32_t isqrt_seed[96] = {
    2130900515u, 2098855072u, 2068213208u, 2038875364u, 2010751598u, 1983760420u, 1957827796u,
    1932886296u, 1908874354u, 1885735628u, 1863418444u, 1841875310u, 1821062491u, 1800939636u,
    1781469447u, 1762617387u, 1744351429u, 1726641819u, 1709460876u, 1692782810u, 1676583559u,
    1660840642u, 1645533028u, 1630641020u, 1616146146u, 1602031062u, 1588279468u, 1574876026u,
    1561806289u, 1549056637u, 1536614214u, 1524466875u, 1512603139u, 1501012140u, 1489683584u,
    1478607716u, 1467775280u, 1457177486u, 1446805984u, 1436652834u, 1426710480u, 1416971728u,
    1407429723u, 1398077927u, 1388910104u, 1379920300u, 1371102827u, 1362452250u, 1353963368u,
    1345631207u, 1337451002u, 1329418191u, 1321528399u, 1313777432u, 1306161267u, 1298676040u,
    1291318043u, 1284083712u, 1276969620u, 1269972473u, 1263089103u, 1256316458u, 1249651603u,
    1243091706u, 1236634043u, 1230275986u, 1224014999u, 1217848637u, 1211774541u, 1205790433u,
    1199894112u, 1194083452u, 1188356400u, 1182710970u, 1177145240u, 1171657354u, 1166245512u,
    1160907976u, 1155643060u, 1150449133u, 1145324612u, 1140267967u, 1135277711u, 1130352405u,
    1125490652u, 1120691096u, 1115952423u, 1111273357u, 1106652658u, 1102089122u, 1097581581u,
    1093128899u, 1088729972u, 1084383727u, 1080089122u, 1075845140u,
};

static inline uint64_t mul_u32(uint32_t a, uint32_t b) {
    return (uint64_t)a * b; /* one UMULL on Cortex-M3 */
}

uint32_t fix_isqrt64_fast(uint64_t v) {
    if (v == 0u) {
        return 0u;
    }
    /* Normalise: m = v * 4^k in [2^62, 2^64); floor(sqrt(v)) = floor(sqrt(m)) >> k. */
    const unsigned sh = (unsigned)__builtin_clzll(v) & ~1u;
    const uint64_t m = v << sh;
    const uint32_t a = (uint32_t)(m >> 32); /* [2^30, 2^32) */
    /* w ~ 2^46 / sqrt(a) in (2^30, 2^31]: table seed (rel. error < 2^-7), then two Newton steps
     * w' = w * (3 - a*w^2/2^92) / 2 (rel. error < 2^-13, then < 2^-26; measured). Every product
     * is 32x32 -> 64 bits: w^2 < 2^62 + 2^32, a * (w^2 >> 31) < 2^63, t ~ 2^30 < 3 * 2^30, and
     * w * (3*2^30 - t) < 2^63. */
    uint32_t w = isqrt_seed[(a >> 25) - 32u];
    for (int i = 0; i < 2; i++) {
        const uint32_t t = (uint32_t)(mul_u32(a, (uint32_t)(mul_u32(w, w) >> 31)) >> 31);
        w = (uint32_t)(mul_u32(w, (3u << 30) - t) >> 31);
    }
    /* r0 = a*w / 2^30 ~ sqrt(a) * 2^16 ~ sqrt(m), within ~30 of it; minus 64 puts it below
     * sqrt(m) (r0 >= 2^31 - 2^8 > 64: no wrap). One correction with the reciprocal,
     * r = r0 + round((m - r0^2) / (2 sqrt(m))), where 1/(2 sqrt(m)) ~ w / 2^63 and
     * m - r0^2 < 2^41, leaves r within 1 of floor(sqrt(m)) (measured); the two compares finish
     * it. Anything else would fail the exact check below and take the digit recurrence. */
    uint64_t r = (mul_u32(a, w) >> 30) - 64u;
    const uint64_t d = m - r * r;
    r += (mul_u32((uint32_t)(d >> 16), w) + ((uint64_t)1 << 46)) >> 47;
    if (r > 0xFFFFFFFEu) {
        r = 0xFFFFFFFEu; /* keeps (r + 1)^2 below 2^64 */
    }
    r -= (r * r > m) ? 1u : 0u;
    r += ((r + 1u) * (r + 1u) <= m) ? 1u : 0u;
    /* Branch coverage (make coverage): r * r > m and (r + 1)^2 <= m are true for no input tried, so
     * this defensive fallback is excluded from the count. GCOVR_EXCL_BR_START */
    if (r * r > m || (r < 0xFFFFFFFFu && (r + 1u) * (r + 1u) <= m)) {
        /* Not reached for any input tried (every |E| << 32 of servo_drive, every normalised top
         * word with low word 0 and 2^32 - 1, 2e8 random): here so the result is always exact. */
        return fix_isqrt64(v);
    }
    /* GCOVR_EXCL_BR_STOP */
    return (uint32_t)(r >> (sh >> 1));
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
