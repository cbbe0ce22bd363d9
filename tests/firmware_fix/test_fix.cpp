// Tests of the Q15.16 fixed-point library firmware/core/fix.h: exact references, edges, UBSan.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <utility>

extern "C" {
#include "fix.h"
}

namespace {

__extension__ typedef __int128 i128;
__extension__ typedef unsigned __int128 u128;
using ld = long double;

// The references compute in long double. With a significand of at least 64 bits every operand,
// product and shifted operand below is an exact integer in it, so each reference rounds once (one
// division or one sqrtl) before std::round; each reference says why that rounding can never land
// on or cross a rounding tie, which makes the reference the exact rounded value.
static_assert(std::numeric_limits<ld>::digits >= 64, "the references need a 64-bit significand");

// Every op of fix.h is exact by its contract, and the sweeps found each one exact: results must
// equal the correctly rounded reference. STYLE.md asks for 1 LSB; 0 is the stronger bound.
constexpr i128 kExact = 0;

// Cases per regime of a sweep; each op runs at least three regimes, so >= 3e5 cases per op.
constexpr int kN = 100000;

constexpr uint64_t kDefaultSeed = 0x7066725f666978u; // "pfr_fix"

// The seed of every sweep: kDefaultSeed, or PFR_FIX_SEED=<n> to reproduce or explore.
uint64_t seed() {
    static const uint64_t s = [] {
        const char *e = std::getenv("PFR_FIX_SEED");
        return e != nullptr ? static_cast<uint64_t>(std::strtoull(e, nullptr, 0)) : kDefaultSeed;
    }();
    return s;
}

template <class T> ld L(T v) {
    return static_cast<ld>(v);
}

std::string str(i128 v) {
    if (v >= INT64_MIN && v <= INT64_MAX) {
        return std::to_string(static_cast<int64_t>(v));
    }
    const bool neg = v < 0;
    u128 m = neg ? static_cast<u128>(-(v + 1)) + 1u : static_cast<u128>(v);
    std::string s;
    while (m != 0u) {
        s.insert(s.begin(), static_cast<char>('0' + static_cast<int>(m % 10u)));
        m /= 10u;
    }
    return neg ? "-" + s : s;
}

// Draws from std::mt19937_64 only through fixed bit manipulations (no std distributions, whose
// output differs between standard libraries), so a seed reproduces the same cases everywhere.
class Rng {
  public:
    Rng() : gen_(seed()) {
        ::testing::Test::RecordProperty("seed", std::to_string(seed()));
        std::cout << "[   seed   ] " << seed() << " (mt19937_64; PFR_FIX_SEED=<n> overrides)\n";
    }
    uint64_t u64() { return gen_(); }
    int32_t i32() { return static_cast<int32_t>(static_cast<uint32_t>(gen_() >> 32)); }
    bool coin() { return (gen_() >> 63) != 0u; }
    // Uniform in [0, n), n >= 1 (modulo: slightly biased for n near 2^63, harmless here).
    uint64_t below(uint64_t n) { return gen_() % n; }
    // Uniform in [lo, hi] for a small span.
    int64_t range(int64_t lo, int64_t hi) {
        return lo + static_cast<int64_t>(below(static_cast<uint64_t>(hi - lo) + 1u));
    }
    // Log-uniform: bit length uniform in [lo, hi] (<= 64), then uniform with that bit length.
    uint64_t ulog(unsigned lo, unsigned hi) {
        const unsigned len = lo + static_cast<unsigned>(below(hi - lo + 1u));
        if (len == 0u) {
            return 0u;
        }
        return (gen_() >> (64u - len)) | (uint64_t{1} << (len - 1u));
    }
    // Log-uniform magnitude below 2^hi (hi <= 63) with a random sign.
    int64_t slog(unsigned lo, unsigned hi) {
        const auto m = static_cast<int64_t>(ulog(lo, hi));
        return coin() ? -m : m;
    }
    int32_t slog32(unsigned lo, unsigned hi) { return static_cast<int32_t>(slog(lo, hi)); }
    // Odd, log-uniform magnitude below 2^hi (hi in [1, 63]), random sign.
    int64_t sodd(unsigned hi) {
        const auto m = static_cast<int64_t>(ulog(1u, hi) | 1u);
        return coin() ? -m : m;
    }

  private:
    std::mt19937_64 gen_;
};

int32_t clamp32(int64_t v) {
    return static_cast<int32_t>(std::clamp<int64_t>(v, INT32_MIN, INT32_MAX));
}

// Tallies one op's random sweep against its reference; reports the first few misses in full.
class Sweep {
  public:
    Sweep(std::string op, i128 tol) : op_(std::move(op)), tol_(tol) {}
    Sweep(const Sweep &) = delete;
    Sweep &operator=(const Sweep &) = delete;
    ~Sweep() {
        EXPECT_GE(cases_, 3u * kN) << op_;
        EXPECT_EQ(bad_, 0u) << op_ << ": " << bad_ << " of " << cases_
                            << " cases off the reference, seed " << seed();
        ::testing::Test::RecordProperty(op_ + "_cases", std::to_string(cases_));
        ::testing::Test::RecordProperty(op_ + "_max_err_lsb", str(max_err_));
        std::cout << "[  sweep   ] " << op_ << ": " << cases_ << " cases, max |error| "
                  << str(max_err_) << " LSB\n";
    }
    void regime(const char *name) { regime_ = name; }
    template <class Inputs> void check(i128 got, i128 want, const Inputs &inputs) {
        ++cases_;
        const i128 err = got > want ? got - want : want - got;
        max_err_ = std::max(max_err_, err);
        if (err > tol_ && ++bad_ <= 10u) {
            ADD_FAILURE() << op_ << "(" << inputs() << ") = " << str(got) << ", want " << str(want)
                          << " [" << regime_ << ", seed " << seed() << "]";
        }
    }
    // A property that must hold, counted like a reference miss.
    template <class Inputs> void expect(bool ok, const char *what, const Inputs &inputs) {
        ++cases_;
        if (!ok && ++bad_ <= 10u) {
            ADD_FAILURE() << op_ << "(" << inputs() << "): " << what << " [" << regime_ << ", seed "
                          << seed() << "]";
        }
    }

  private:
    std::string op_;
    i128 tol_;
    const char *regime_ = "";
    uint64_t cases_ = 0;
    uint64_t bad_ = 0;
    i128 max_err_ = 0;
};

template <class A, class B> std::string args(A a, B b) {
    return str(a) + ", " + str(b);
}

// ---- references ----------------------------------------------------------------------------

// Round to nearest, ties away from zero (std::round, as fix.h specifies), then saturate to q16.
q16_t ref_round_sat(ld x) {
    const ld r = std::round(x);
    if (r > L(INT32_MAX)) {
        return INT32_MAX;
    }
    if (r < L(INT32_MIN)) {
        return INT32_MIN;
    }
    return static_cast<q16_t>(r);
}

// |a*b| <= 2^62 and the scaling by 2^-16 are exact: no rounding before std::round.
q16_t ref_mul(q16_t a, q16_t b) {
    return ref_round_sat(L(a) * L(b) / 65536.0L);
}

// N = a*2^16 is exact (|N| <= 2^47). A quotient N/b that is not a tie is at least 1/(2|b|) from
// one; its ulp is <= 2^-63 * 2^47/|b| = 2^-16/|b|, far less, so the division cannot reach a tie.
q16_t ref_div(q16_t a, q16_t b) {
    if (b == 0) {
        return a > 0 ? INT32_MAX : (a < 0 ? INT32_MIN : 0);
    }
    return ref_round_sat(L(a) * 65536.0L / L(b));
}

q16_t ref_add(q16_t a, q16_t b) {
    return ref_round_sat(L(a) + L(b));
}
q16_t ref_sub(q16_t a, q16_t b) {
    return ref_round_sat(L(a) - L(b));
}
q16_t ref_abs(q16_t a) {
    return ref_round_sat(std::fabs(L(a)));
}
q16_t ref_from_int(int32_t i) {
    return ref_round_sat(L(i) * 65536.0L);
}
q16_t ref_sat64(int64_t v) {
    return ref_round_sat(L(v));
}

// v and v * 2^-s are exact; |result| <= 2^62.
int64_t ref_rshift_round(int64_t v, unsigned s) {
    return static_cast<int64_t>(std::round(std::ldexp(L(v), -static_cast<int>(s))));
}

// |a*c| < 2^62 (the caller contract) is exact, and so is the scaling by 2^-32.
q16_t ref_mul_q32(q16_t a, q32_t c) {
    return ref_round_sat(L(a) * L(c) / 4294967296.0L);
}

// x = a*2^16 < 2^47 is exact. x is an integer, so sqrt(x) is at least 0.25/(2 sqrt(x)+1) >= 2^-27
// from any k + 1/2; sqrtl is correctly rounded with ulp <= 2^24 * 2^-63, so it cannot reach a tie.
q16_t ref_sqrt(q16_t a) {
    if (a <= 0) {
        return 0;
    }
    return ref_round_sat(std::sqrt(L(a) * 65536.0L));
}

// Same argument as ref_div (n*2^16 < 2^47 exact, one division).
q16_t ref_ratio(int32_t n, int32_t d) {
    return ref_round_sat(L(n) * 65536.0L / L(d));
}

// fix_isqrt64 and fix_muldiv_u64 have integer contracts, checked in 128-bit integers: a long
// double floor(sqrtl(v)) is wrong for v = r^2 - 1 near 2^64 (sqrt(v) is within 2^-33 of r).
bool isqrt_ok(uint64_t v, uint32_t r) {
    const u128 r0 = r;
    const u128 r1 = r0 + 1u;
    return r0 * r0 <= v && v < r1 * r1;
}

u128 ref_muldiv(uint64_t a, uint32_t b, uint32_t c) {
    const u128 q = static_cast<u128>(a) * b / c;
    return std::min<u128>(q, UINT64_MAX);
}

// q16_sqrt's own contract, in integers: r minimises |r - sqrt(x)| (x = a*2^16) iff
// (r - 1/2)^2 <= x <= (r + 1/2)^2, i.e. (2r - 1)^2 <= 4x <= (2r + 1)^2.
bool sqrt_nearest(q16_t a, q16_t r) {
    if (a <= 0) {
        return r == 0;
    }
    const u128 x4 = static_cast<u128>(static_cast<uint64_t>(a)) << 18;
    const u128 lo = static_cast<u128>(2 * static_cast<int64_t>(r) - 1);
    const u128 hi = static_cast<u128>(2 * static_cast<int64_t>(r) + 1);
    return r >= 1 && lo * lo <= x4 && x4 <= hi * hi;
}

// ---- q16_mul_sat ----------------------------------------------------------------------------

TEST(Q16MulSat, RandomSweep) {
    Rng rng;
    Sweep sw("q16_mul_sat", kExact);
    const auto run = [&](q16_t a, q16_t b) {
        sw.check(q16_mul_sat(a, b), ref_mul(a, b), [&] { return args(a, b); });
    };
    sw.regime("uniform int32"); // mostly saturating
    for (int i = 0; i < kN; ++i) {
        run(rng.i32(), rng.i32());
    }
    sw.regime("log-uniform"); // every operand magnitude, so every result scale
    for (int i = 0; i < kN; ++i) {
        run(rng.slog32(0, 31), rng.slog32(0, 31));
    }
    sw.regime("near zero"); // results within 16 LSB of 0
    for (int i = 0; i < kN; ++i) {
        run(rng.slog32(0, 10), rng.slog32(0, 10));
    }
    sw.regime("near saturation"); // exact product within ~64 LSB of +-2^31 LSB
    for (int i = 0; i < kN; ++i) {
        const q16_t a = rng.slog32(17, 31);
        const int64_t lim = rng.coin() ? (int64_t{1} << 31) : -(int64_t{1} << 31);
        const int64_t target = (lim + rng.range(-64, 64)) * 65536 + rng.range(-65536, 65536);
        run(a, clamp32(target / a));
    }
    sw.regime("ties"); // a*b = (2k+1) * 2^15: exact value k + 1/2 LSB, both signs
    for (int i = 0; i < kN; ++i) {
        const auto j = static_cast<unsigned>(rng.below(16));
        const auto a = static_cast<q16_t>(rng.sodd(31u - j) * (int64_t{1} << j));
        const auto b = static_cast<q16_t>(rng.sodd(16u + j) * (int64_t{1} << (15u - j)));
        run(a, b);
    }
}

struct Row2 {
    q16_t a, b, want;
};

TEST(Q16MulSat, EdgeTable) {
    const Row2 rows[] = {
        {0, 0, 0},
        {0, INT32_MIN, 0},
        {INT32_MAX, 0, 0},
        {Q16_ONE, Q16_ONE, Q16_ONE},
        {Q16_ONE, -Q16_ONE, -Q16_ONE},
        {-Q16_ONE, -Q16_ONE, Q16_ONE},
        {INT32_MIN, Q16_ONE, INT32_MIN},
        {INT32_MAX, Q16_ONE, INT32_MAX},
        {INT32_MIN, -Q16_ONE, INT32_MAX}, // +2^31 LSB saturates
        {INT32_MAX, -Q16_ONE, -INT32_MAX},
        {INT32_MIN, INT32_MIN, INT32_MAX},
        {INT32_MAX, INT32_MAX, INT32_MAX},
        {INT32_MIN, INT32_MAX, INT32_MIN},
        {INT32_MAX, INT32_MIN, INT32_MIN},
        {INT32_MIN, 1, -32768}, // 1 LSB times the largest inputs
        {INT32_MIN, -1, 32768},
        {INT32_MAX, 1, 32768}, // 32767.99998 LSB
        {INT32_MAX, -1, -32768},
        {1, Q16_ONE, 1},
        {-1, Q16_ONE, -1},
        {1, 1, 0}, // 2^-16 LSB
        {-1, 1, 0},
        {1, 32767, 0}, // just below 1/2 LSB
        {-1, 32767, 0},
        {1, 32768, 1}, // ties: +-1/2, +-3/2, +-5/2 LSB round away from zero (not to even)
        {-1, 32768, -1},
        {1, -32768, -1},
        {-1, -32768, 1},
        {3, 32768, 2},
        {-3, 32768, -2},
        {5, 32768, 3},
        {5, -32768, -3},
        {1, 32769, 1},
        {-1, 32769, -1},
        {1 << 23, 1 << 24, INT32_MAX},    // 128 * 256 = 32768: saturates
        {1 << 23, -(1 << 24), INT32_MIN}, // -32768: exactly representable, no saturation
        {181 * Q16_ONE, 181 * Q16_ONE, 32761 * Q16_ONE},
        // (2^31 - 1/2) LSB: rounds up to 2^31, saturates; negative: exactly INT32_MIN.
        {2147450880, 65537, INT32_MAX},
        {-2147450880, 65537, INT32_MIN},
    };
    for (const Row2 &r : rows) {
        EXPECT_EQ(q16_mul_sat(r.a, r.b), r.want) << "a=" << r.a << " b=" << r.b;
        EXPECT_EQ(q16_mul_sat(r.b, r.a), r.want) << "commuted a=" << r.a << " b=" << r.b;
        EXPECT_EQ(ref_mul(r.a, r.b), r.want) << "reference a=" << r.a << " b=" << r.b;
    }
}

// ---- q16_div_sat ----------------------------------------------------------------------------

TEST(Q16DivSat, RandomSweep) {
    Rng rng;
    Sweep sw("q16_div_sat", kExact);
    const auto run = [&](q16_t a, q16_t b) {
        sw.check(q16_div_sat(a, b), ref_div(a, b), [&] { return args(a, b); });
    };
    sw.regime("uniform int32");
    for (int i = 0; i < kN; ++i) {
        run(rng.i32(), rng.i32());
    }
    sw.regime("log-uniform");
    for (int i = 0; i < kN; ++i) {
        run(rng.slog32(0, 31), rng.slog32(0, 31));
    }
    sw.regime("near zero"); // small dividend, large divisor: results of a few LSB
    for (int i = 0; i < kN; ++i) {
        run(rng.slog32(0, 12), rng.slog32(24, 31));
    }
    sw.regime("near saturation"); // quotient within ~64 LSB of +-2^31 LSB
    for (int i = 0; i < kN; ++i) {
        const q16_t a = rng.slog32(16, 31);
        const int64_t lim = rng.coin() ? (int64_t{1} << 31) : -(int64_t{1} << 31);
        const int64_t b = (int64_t{a} * 65536) / (lim + rng.range(-64, 64));
        run(a, clamp32(b == 0 ? 1 : b));
    }
    sw.regime("ties"); // a*2^16/b = k + 1/2: b = 2^e w, a = q w 2^(e-17), w and q odd
    for (int i = 0; i < kN; ++i) {
        const auto e = static_cast<unsigned>(17 + rng.below(14)); // 17..30
        const int64_t w = rng.sodd(31u - e);
        const auto wbits =
            static_cast<unsigned>(64 - __builtin_clzll(static_cast<uint64_t>(w < 0 ? -w : w)));
        const int64_t q = rng.sodd(std::max(1u, 31u - wbits - (e - 17u)));
        run(static_cast<q16_t>(q * (w < 0 ? -w : w) * (int64_t{1} << (e - 17u))),
            static_cast<q16_t>(w * (int64_t{1} << e)));
    }
    sw.regime("divide by zero");
    for (int i = 0; i < kN; ++i) {
        run(rng.coin() ? rng.i32() : rng.slog32(0, 8), 0);
    }
}

TEST(Q16DivSat, EdgeTable) {
    const Row2 rows[] = {
        {0, 0, 0}, // documented: 0/0 = 0
        {1, 0, Q16_MAX},
        {-1, 0, Q16_MIN},
        {INT32_MAX, 0, Q16_MAX},
        {INT32_MIN, 0, Q16_MIN},
        {0, 1, 0},
        {0, -1, 0},
        {0, INT32_MIN, 0},
        {Q16_ONE, Q16_ONE, Q16_ONE},
        {-Q16_ONE, Q16_ONE, -Q16_ONE},
        {Q16_ONE, -Q16_ONE, -Q16_ONE},
        {INT32_MIN, Q16_ONE, INT32_MIN},
        {INT32_MIN, -Q16_ONE, INT32_MAX}, // +32768 saturates
        {INT32_MAX, -Q16_ONE, -INT32_MAX},
        {INT32_MIN, INT32_MIN, Q16_ONE},
        {INT32_MAX, INT32_MAX, Q16_ONE},
        {INT32_MIN, INT32_MAX, -Q16_ONE}, // -65536.00003 LSB
        {INT32_MAX, INT32_MIN, -Q16_ONE}, // -65535.99997 LSB
        {1, 1, Q16_ONE},
        {1, -1, -Q16_ONE},
        {INT32_MIN, 1, INT32_MIN}, // by 1 LSB: saturate
        {INT32_MIN, -1, INT32_MAX},
        {INT32_MAX, 1, INT32_MAX},
        {INT32_MAX, -1, INT32_MIN},
        {1, INT32_MAX, 0}, // 3.05e-5 LSB
        {1, INT32_MIN, 0},
        {-1, INT32_MIN, 0},
        {1, 2 * Q16_ONE, 1}, // ties: +-1/2, +-3/2, 5/2 LSB away from zero
        {-1, 2 * Q16_ONE, -1},
        {1, -2 * Q16_ONE, -1},
        {-1, -2 * Q16_ONE, 1},
        {3, 2 * Q16_ONE, 2},
        {-3, 2 * Q16_ONE, -2},
        {5, 2 * Q16_ONE, 3},
        {1, 2 * Q16_ONE + 1, 0}, // just below a tie
        {-1, 2 * Q16_ONE + 1, 0},
        {1, 2 * Q16_ONE - 1, 1},           // just above
        {Q16_ONE, 3 * Q16_ONE, 21845},     // 21845.33
        {2 * Q16_ONE, 3 * Q16_ONE, 43691}, // 43690.67
        {-2 * Q16_ONE, 3 * Q16_ONE, -43691},
        {1 << 30, 1 << 15, INT32_MAX},    // 16384 / 0.5 = 32768: saturates
        {-(1 << 30), 1 << 15, INT32_MIN}, // -32768 exactly
        {-(1 << 30), -(1 << 15), INT32_MAX},
    };
    for (const Row2 &r : rows) {
        EXPECT_EQ(q16_div_sat(r.a, r.b), r.want) << "a=" << r.a << " b=" << r.b;
        EXPECT_EQ(ref_div(r.a, r.b), r.want) << "reference a=" << r.a << " b=" << r.b;
    }
}

// ---- q16_add_sat, q16_sub_sat (exact integer sums: no rounding, only saturation) -------------

TEST(Q16AddSubSat, RandomSweep) {
    Rng rng;
    Sweep add("q16_add_sat", kExact);
    Sweep sub("q16_sub_sat", kExact);
    const auto run = [&](q16_t a, q16_t b) {
        add.check(q16_add_sat(a, b), ref_add(a, b), [&] { return args(a, b); });
        sub.check(q16_sub_sat(a, b), ref_sub(a, b), [&] { return args(a, b); });
    };
    add.regime("uniform int32");
    sub.regime("uniform int32");
    for (int i = 0; i < kN; ++i) {
        run(rng.i32(), rng.i32());
    }
    add.regime("near zero");
    sub.regime("near zero");
    for (int i = 0; i < kN; ++i) {
        run(rng.slog32(0, 12), rng.slog32(0, 12));
    }
    add.regime("near limits");
    sub.regime("near limits");
    for (int i = 0; i < kN; ++i) {
        if (rng.coin()) { // one operand at a limit, the other small
            const q16_t a = rng.coin() ? INT32_MAX - static_cast<q16_t>(rng.below(1024))
                                       : INT32_MIN + static_cast<q16_t>(rng.below(1024));
            run(a, static_cast<q16_t>(rng.range(-2048, 2048)));
        } else { // a sum or difference within 1024 LSB of a limit
            const q16_t a = rng.slog32(0, 31);
            const int64_t lim = rng.coin() ? int64_t{INT32_MAX} : int64_t{INT32_MIN};
            const int64_t b = lim - a + rng.range(-1024, 1024);
            run(a, clamp32(rng.coin() ? b : -b));
        }
    }
}

TEST(Q16AddSubSat, EdgeTable) {
    const Row2 adds[] = {
        {0, 0, 0},
        {1, -1, 0},
        {-1, -1, -2},
        {Q16_ONE, Q16_ONE, 2 * Q16_ONE},
        {INT32_MAX, 1, INT32_MAX},
        {INT32_MIN, -1, INT32_MIN},
        {INT32_MAX, INT32_MAX, INT32_MAX},
        {INT32_MIN, INT32_MIN, INT32_MIN},
        {INT32_MAX, INT32_MIN, -1},
        {INT32_MAX, -1, INT32_MAX - 1},
        {INT32_MIN, 1, INT32_MIN + 1},
        {INT32_MAX - 1, 1, INT32_MAX},
        {INT32_MAX - 1, 2, INT32_MAX},
        {INT32_MIN + 1, -1, INT32_MIN},
        {INT32_MIN + 1, -2, INT32_MIN},
    };
    for (const Row2 &r : adds) {
        EXPECT_EQ(q16_add_sat(r.a, r.b), r.want) << "a=" << r.a << " b=" << r.b;
        EXPECT_EQ(q16_add_sat(r.b, r.a), r.want) << "commuted a=" << r.a << " b=" << r.b;
        EXPECT_EQ(ref_add(r.a, r.b), r.want) << "reference a=" << r.a << " b=" << r.b;
    }
    const Row2 subs[] = {
        {0, 0, 0},
        {0, 1, -1},
        {1, 1, 0},
        {0, INT32_MIN, INT32_MAX},  // -INT32_MIN saturates
        {-1, INT32_MIN, INT32_MAX}, // exactly INT32_MAX
        {0, INT32_MAX, -INT32_MAX},
        {-1, INT32_MAX, INT32_MIN}, // exactly INT32_MIN
        {-2, INT32_MAX, INT32_MIN},
        {INT32_MAX, -1, INT32_MAX},
        {INT32_MIN, 1, INT32_MIN},
        {INT32_MIN, INT32_MIN, 0},
        {INT32_MAX, INT32_MAX, 0},
        {INT32_MAX, INT32_MIN, INT32_MAX},
        {INT32_MIN, INT32_MAX, INT32_MIN},
    };
    for (const Row2 &r : subs) {
        EXPECT_EQ(q16_sub_sat(r.a, r.b), r.want) << "a=" << r.a << " b=" << r.b;
        EXPECT_EQ(ref_sub(r.a, r.b), r.want) << "reference a=" << r.a << " b=" << r.b;
    }
}

// ---- q16_abs_sat, q16_from_int, q16_sat64 (exact: no rounding) ------------------------------

TEST(Q16AbsSat, RandomSweep) {
    Rng rng;
    Sweep sw("q16_abs_sat", kExact);
    const auto run = [&](q16_t a) { sw.check(q16_abs_sat(a), ref_abs(a), [&] { return str(a); }); };
    sw.regime("uniform int32");
    for (int i = 0; i < kN; ++i) {
        run(rng.i32());
    }
    sw.regime("near zero");
    for (int i = 0; i < kN; ++i) {
        run(rng.slog32(0, 8));
    }
    sw.regime("near limits");
    for (int i = 0; i < kN; ++i) {
        run(rng.coin() ? INT32_MAX - static_cast<q16_t>(rng.below(1024))
                       : INT32_MIN + static_cast<q16_t>(rng.below(1024)));
    }
}

TEST(Q16AbsSat, EdgeTable) {
    const struct {
        q16_t a, want;
    } rows[] = {
        {0, 0},
        {1, 1},
        {-1, 1},
        {Q16_ONE, Q16_ONE},
        {-Q16_ONE, Q16_ONE},
        {INT32_MAX, INT32_MAX},
        {INT32_MIN + 1, INT32_MAX},
        {INT32_MIN, INT32_MAX}, // |INT32_MIN| saturates
    };
    for (const auto &r : rows) {
        EXPECT_EQ(q16_abs_sat(r.a), r.want) << "a=" << r.a;
        EXPECT_EQ(ref_abs(r.a), r.want) << "reference a=" << r.a;
    }
}

TEST(Q16FromInt, RandomSweep) {
    Rng rng;
    Sweep sw("q16_from_int", kExact);
    const auto run = [&](int32_t v) {
        sw.check(q16_from_int(v), ref_from_int(v), [&] { return str(v); });
    };
    sw.regime("uniform int32"); // nearly all saturate
    for (int i = 0; i < kN; ++i) {
        run(rng.i32());
    }
    sw.regime("near zero");
    for (int i = 0; i < kN; ++i) {
        run(rng.slog32(0, 15));
    }
    sw.regime("near limits"); // around +-32768 (q16 range) and around the int32 limits
    for (int i = 0; i < kN; ++i) {
        if (rng.coin()) {
            run(static_cast<int32_t>((rng.coin() ? 32768 : -32768) + rng.range(-1024, 1024)));
        } else {
            run(rng.coin() ? INT32_MAX - static_cast<int32_t>(rng.below(1024))
                           : INT32_MIN + static_cast<int32_t>(rng.below(1024)));
        }
    }
}

TEST(Q16FromInt, EdgeTable) {
    const struct {
        int32_t i;
        q16_t want;
    } rows[] = {
        {0, 0},
        {1, Q16_ONE},
        {-1, -Q16_ONE},
        {32767, 32767 * Q16_ONE},
        {32768, INT32_MAX},  // saturates
        {-32768, INT32_MIN}, // exactly representable
        {-32769, INT32_MIN},
        {INT32_MAX, INT32_MAX},
        {INT32_MIN, INT32_MIN},
    };
    for (const auto &r : rows) {
        EXPECT_EQ(q16_from_int(r.i), r.want) << "i=" << r.i;
        EXPECT_EQ(ref_from_int(r.i), r.want) << "reference i=" << r.i;
    }
}

TEST(Q16Sat64, RandomSweep) {
    Rng rng;
    Sweep sw("q16_sat64", kExact);
    const auto run = [&](int64_t v) {
        sw.check(q16_sat64(v), ref_sat64(v), [&] { return str(v); });
    };
    sw.regime("uniform int64");
    for (int i = 0; i < kN; ++i) {
        run(static_cast<int64_t>(rng.u64()));
    }
    sw.regime("log-uniform");
    for (int i = 0; i < kN; ++i) {
        run(rng.slog(0, 63));
    }
    sw.regime("near the q16 limits");
    for (int i = 0; i < kN; ++i) {
        const int64_t lim = rng.coin() ? int64_t{INT32_MAX} : int64_t{INT32_MIN};
        run(lim + rng.range(-1024, 1024));
    }
    sw.regime("near the int64 limits");
    for (int i = 0; i < kN; ++i) {
        run(rng.coin() ? INT64_MAX - static_cast<int64_t>(rng.below(1024))
                       : INT64_MIN + static_cast<int64_t>(rng.below(1024)));
    }
}

TEST(Q16Sat64, EdgeTable) {
    const struct {
        int64_t v;
        q16_t want;
    } rows[] = {
        {0, 0},
        {1, 1},
        {-1, -1},
        {INT32_MAX, INT32_MAX},
        {int64_t{INT32_MAX} + 1, INT32_MAX},
        {INT32_MIN, INT32_MIN},
        {int64_t{INT32_MIN} - 1, INT32_MIN},
        {int64_t{1} << 32, INT32_MAX},
        {(int64_t{1} << 32) + 5, INT32_MAX}, // clamps, never wraps to 5
        {-(int64_t{1} << 32), INT32_MIN},
        {INT64_MAX, INT32_MAX},
        {INT64_MIN, INT32_MIN},
    };
    for (const auto &r : rows) {
        EXPECT_EQ(q16_sat64(r.v), r.want) << "v=" << r.v;
        EXPECT_EQ(ref_sat64(r.v), r.want) << "reference v=" << r.v;
    }
}

// ---- fix_rshift_round -----------------------------------------------------------------------

// The documented domain: s in [1, 62], |v| < 2^63 - 2^(s-1).
uint64_t rshift_bound(unsigned s) {
    return (uint64_t{1} << 63) - (uint64_t{1} << (s - 1u));
}

TEST(FixRshiftRound, RandomSweep) {
    Rng rng;
    Sweep sw("fix_rshift_round", kExact);
    const auto run = [&](int64_t v, unsigned s) {
        sw.check(fix_rshift_round(v, s), ref_rshift_round(v, s), [&] { return args(v, s); });
    };
    const auto shift = [&] { return static_cast<unsigned>(1 + rng.below(62)); };
    const auto sign = [&](uint64_t m) {
        return rng.coin() ? -static_cast<int64_t>(m) : static_cast<int64_t>(m);
    };
    sw.regime("uniform over the domain");
    for (int i = 0; i < kN; ++i) {
        const unsigned s = shift();
        run(sign(rng.below(rshift_bound(s))), s);
    }
    sw.regime("log-uniform");
    for (int i = 0; i < kN; ++i) {
        const unsigned s = shift();
        run(sign(std::min(rng.ulog(0, 63), rshift_bound(s) - 1u)), s);
    }
    sw.regime("near zero"); // |v| around 2^s: results 0, +-1, +-2
    for (int i = 0; i < kN; ++i) {
        const unsigned s = shift();
        run(sign(rng.ulog(0, std::min(s + 2u, 62u))), s);
    }
    sw.regime("largest inputs");
    for (int i = 0; i < kN; ++i) {
        const unsigned s = shift();
        run(sign(rshift_bound(s) - 1u - rng.below(1024)), s);
    }
    sw.regime("ties"); // v = (2k+1) 2^(s-1), both signs
    for (int i = 0; i < kN; ++i) {
        const unsigned s = shift();
        const uint64_t m = rng.below((uint64_t{1} << (63u - s)) - 1u);
        run(sign((2u * m + 1u) << (s - 1u)), s);
    }
}

TEST(FixRshiftRound, EdgeTable) {
    const int64_t two62 = int64_t{1} << 62;
    const int64_t two61 = int64_t{1} << 61;
    const struct {
        int64_t v;
        unsigned s;
        int64_t want;
    } rows[] = {
        {0, 1, 0},
        {0, 62, 0},
        {1, 1, 1}, // 1/2: away from zero
        {-1, 1, -1},
        {2, 1, 1},
        {3, 1, 2}, // 3/2
        {-3, 1, -2},
        {5, 1, 3}, // 5/2: away from zero, not to even
        {-5, 1, -3},
        {1, 2, 0}, // 1/4
        {-1, 2, 0},
        {2, 2, 1}, // 1/2
        {-2, 2, -1},
        {3, 2, 1},
        {-3, 2, -1},
        {6, 2, 2}, // 3/2
        {-6, 2, -2},
        {32767, 16, 0},
        {-32767, 16, 0},
        {32768, 16, 1},
        {-32768, 16, -1},
        {98304, 16, 2}, // 3/2
        {-98304, 16, -2},
        {two61 - 1, 62, 0},
        {two61, 62, 1},
        {-two61, 62, -1},
        {two62, 62, 1},
        {-two62, 62, -1},
        // The largest |v| of the domain, 2^63 - 2^(s-1) - 1.
        {INT64_MAX - 1, 1, two62 - 1},
        {-(INT64_MAX - 1), 1, -(two62 - 1)},
        {INT64_MAX - (int64_t{1} << 15), 16, (int64_t{1} << 47) - 1},
        {-(INT64_MAX - (int64_t{1} << 15)), 16, -((int64_t{1} << 47) - 1)},
        {INT64_MAX - two61, 62, 1},
        {-(INT64_MAX - two61), 62, -1},
    };
    for (const auto &r : rows) {
        ASSERT_LT(static_cast<uint64_t>(r.v < 0 ? -r.v : r.v), rshift_bound(r.s));
        EXPECT_EQ(fix_rshift_round(r.v, r.s), r.want) << "v=" << r.v << " s=" << r.s;
        EXPECT_EQ(ref_rshift_round(r.v, r.s), r.want) << "reference v=" << r.v << " s=" << r.s;
    }
}

// ---- q16_mul_q32 ----------------------------------------------------------------------------

// Bit length of |a|: |a| < 2^bits.
unsigned bits32(q16_t a) {
    const uint64_t m = a < 0 ? static_cast<uint64_t>(-int64_t{a}) : static_cast<uint64_t>(a);
    return m == 0u ? 0u : static_cast<unsigned>(64 - __builtin_clzll(m));
}

// Within the contract |a*c| < 2^62 the result is below 2^30 in magnitude, so q16_mul_q32 never
// saturates there; the sweeps stay inside the contract (outside it the 64-bit product overflows).
TEST(Q16MulQ32, RandomSweep) {
    Rng rng;
    Sweep sw("q16_mul_q32", kExact);
    const auto run = [&](q16_t a, q32_t c) {
        ASSERT_LT(std::abs(L(a) * L(c)), std::ldexp(1.0L, 62)) << args(a, c);
        sw.check(q16_mul_q32(a, c), ref_mul_q32(a, c), [&] { return args(a, c); });
    };
    sw.regime("uniform a, c up to the contract");
    for (int i = 0; i < kN; ++i) {
        const q16_t a = rng.i32();
        run(a, rng.slog(0, 62u - bits32(a)));
    }
    sw.regime("log-uniform");
    for (int i = 0; i < kN; ++i) {
        const q16_t a = rng.slog32(0, 31);
        run(a, rng.slog(0, 62u - bits32(a)));
    }
    sw.regime("near zero"); // |a*c| < 2^36: results within 16 LSB of 0
    for (int i = 0; i < kN; ++i) {
        const q16_t a = rng.slog32(0, 31);
        run(a, rng.slog(0, 36u - std::min(36u, bits32(a))));
    }
    sw.regime("per-tick constants"); // c = T or KM*T: 2^-20 .. 2^-4 (about 1 us .. 60 ms)
    for (int i = 0; i < kN; ++i) {
        run(rng.i32(), rng.slog(12, 28));
    }
    sw.regime("ties"); // a*c = (2k+1) 2^31: a = odd 2^j, c = odd 2^(31-j)
    for (int i = 0; i < kN; ++i) {
        const auto j = static_cast<unsigned>(rng.below(31));
        const auto a = static_cast<q16_t>(rng.sodd(31u - j) * (int64_t{1} << j));
        run(a, rng.sodd(std::max(1u, 31u - bits32(a) + j)) * (int64_t{1} << (31u - j)));
    }
}

TEST(Q16MulQ32, EdgeTable) {
    const int64_t two31 = int64_t{1} << 31;
    const struct {
        q16_t a;
        q32_t c;
        q16_t want;
    } rows[] = {
        {0, 0, 0},
        {INT32_MIN, 0, 0},
        {Q16_ONE, Q32_ONE, Q16_ONE},
        {-Q16_ONE, Q32_ONE, -Q16_ONE},
        {Q16_ONE, -Q32_ONE, -Q16_ONE},
        {INT32_MAX, Q32_ONE / 2, 1073741824}, // (2^31 - 1)/2 = 2^30 - 1/2: tie, away from zero
        {INT32_MIN + 1, Q32_ONE / 2, -1073741824},
        {1, two31, 1}, // 1/2 LSB
        {-1, two31, -1},
        {1, -two31, -1},
        {-1, -two31, 1},
        {1, two31 - 1, 0},
        {-1, two31 - 1, 0},
        {3, two31, 2}, // 3/2
        {5, two31, 3}, // 5/2: away from zero
        {-5, two31, -3},
        {Q16_ONE, 1, 0}, // 2^-16 LSB
        {Q16_ONE, 1 << 16, 1},
        // The largest inputs of the contract |a*c| < 2^62.
        {INT32_MIN, two31 - 1, -1073741824}, // -2^30 + 1/2: tie
        {INT32_MIN, -(two31 - 1), 1073741824},
        {INT32_MAX, two31 - 1, 1073741823}, // 2^30 - 1 + 2^-32
        {INT32_MIN, two31 / 2, -(1 << 29)},
    };
    for (const auto &r : rows) {
        EXPECT_EQ(q16_mul_q32(r.a, r.c), r.want) << "a=" << r.a << " c=" << r.c;
        EXPECT_EQ(ref_mul_q32(r.a, r.c), r.want) << "reference a=" << r.a << " c=" << r.c;
    }
}

// ---- q16_sqrt (exact: correctly rounded, and there are no ties) -----------------------------

TEST(Q16Sqrt, RandomSweep) {
    Rng rng;
    Sweep sw("q16_sqrt", kExact);
    Sweep nearest("q16_sqrt_nearest", kExact); // the same cases, against the integer criterion
    const auto run = [&](q16_t a) {
        const q16_t r = q16_sqrt(a);
        sw.check(r, ref_sqrt(a), [&] { return str(a); });
        nearest.expect(sqrt_nearest(a, r), "result does not minimise |r - sqrt(a)|",
                       [&] { return str(a) + " -> " + str(r); });
    };
    const auto regime = [&](const char *name) {
        sw.regime(name);
        nearest.regime(name);
    };
    regime("uniform int32"); // half negative: 0
    for (int i = 0; i < kN; ++i) {
        run(rng.i32());
    }
    regime("uniform positive");
    for (int i = 0; i < kN; ++i) {
        run(rng.i32() & INT32_MAX);
    }
    regime("near zero");
    for (int i = 0; i < kN; ++i) {
        run(static_cast<q16_t>(rng.ulog(0, 12)));
    }
    regime("largest inputs");
    for (int i = 0; i < kN; ++i) {
        run(INT32_MAX - static_cast<q16_t>(rng.below(1u << 20)));
    }
    regime("near rounding boundaries"); // a*2^16 next to r^2 + r, where r and r+1 swap
    for (int i = 0; i < kN; ++i) {
        const uint64_t r = 1u + rng.below(11863283u);
        run(clamp32(
            std::max<int64_t>(1, static_cast<int64_t>((r * r + r) >> 16) + rng.range(-1, 1))));
    }
    regime("near perfect squares"); // a = t^2 -> exactly 256 t
    for (int i = 0; i < kN; ++i) {
        const int64_t t = 1 + static_cast<int64_t>(rng.below(46340));
        run(clamp32(t * t + rng.range(-1, 1)));
    }
}

TEST(Q16Sqrt, EdgeTable) {
    const struct {
        q16_t a, want;
    } rows[] = {
        {0, 0},
        {-1, 0}, // negative input: 0
        {-Q16_ONE, 0},
        {INT32_MIN, 0},
        {1, 256}, // sqrt(2^-16) = 2^-8
        {2, 362}, // 362.04
        {3, 443}, // 443.41
        {Q16_ONE / 4, Q16_ONE / 2},
        {Q16_ONE, Q16_ONE},
        {2 * Q16_ONE, 92682}, // sqrt(2) = 92681.90 LSB
        {4 * Q16_ONE, 2 * Q16_ONE},
        {1 << 30, 128 * Q16_ONE},
        {65535, 65535},   // x = r^2 + r exactly (r = 65535): sqrt = r + 0.4999981, rounds down
        {262142, 131071}, // likewise r = 131071
        {65536 - 2, 65535},
        {INT32_MAX, 11863283}, // 11863283.20: the largest result
    };
    for (const auto &r : rows) {
        EXPECT_EQ(q16_sqrt(r.a), r.want) << "a=" << r.a;
        EXPECT_EQ(ref_sqrt(r.a), r.want) << "reference a=" << r.a;
        EXPECT_TRUE(sqrt_nearest(r.a, r.want)) << "a=" << r.a;
    }
}

// ---- fix_isqrt64 (exact floor) --------------------------------------------------------------

TEST(FixIsqrt64, RandomSweep) {
    Rng rng;
    Sweep sw("fix_isqrt64", kExact);
    const auto run = [&](uint64_t v) {
        const uint32_t r = fix_isqrt64(v);
        sw.expect(isqrt_ok(v, r), "not r^2 <= v < (r+1)^2",
                  [&] { return str(v) + " -> " + str(r); });
    };
    sw.regime("uniform uint64");
    for (int i = 0; i < kN; ++i) {
        run(rng.u64());
    }
    sw.regime("log-uniform");
    for (int i = 0; i < kN; ++i) {
        run(rng.ulog(0, 64));
    }
    sw.regime("near perfect squares"); // r^2 - 2 .. r^2 + 2, clamped to uint64
    for (int i = 0; i < kN; ++i) {
        const u128 r = rng.ulog(0, 32);
        const i128 v = static_cast<i128>(r * r) + rng.range(-2, 2);
        run(static_cast<uint64_t>(std::clamp<i128>(v, 0, static_cast<i128>(UINT64_MAX))));
    }
    sw.regime("largest inputs");
    for (int i = 0; i < kN; ++i) {
        run(UINT64_MAX - rng.below(uint64_t{1} << 34)); // spans (2^32 - 1)^2
    }
}

TEST(FixIsqrt64, EdgeTable) {
    const uint64_t m32 = UINT32_MAX;
    const struct {
        uint64_t v;
        uint32_t want;
    } rows[] = {
        {0, 0},
        {1, 1},
        {2, 1},
        {3, 1},
        {4, 2},
        {8, 2},
        {9, 3},
        {(uint64_t{1} << 32) - 1, 65535},
        {uint64_t{1} << 32, 65536},
        {uint64_t{1} << 62, 1u << 31},
        {uint64_t{1} << 63, 3037000499u}, // sqrt(2^63) = 3037000499.98
        {m32 * m32 - 1, UINT32_MAX - 1},
        {m32 * m32, UINT32_MAX},
        {UINT64_MAX, UINT32_MAX},
    };
    for (const auto &r : rows) {
        EXPECT_EQ(fix_isqrt64(r.v), r.want) << "v=" << r.v;
        EXPECT_TRUE(isqrt_ok(r.v, r.want)) << "v=" << r.v;
    }
}

// ---- fix_muldiv_u64 (exact floor, saturating) -----------------------------------------------

TEST(FixMuldivU64, RandomSweep) {
    Rng rng;
    Sweep sw("fix_muldiv_u64", kExact);
    const auto run = [&](uint64_t a, uint32_t b, uint32_t c) {
        sw.check(fix_muldiv_u64(a, b, c), static_cast<i128>(ref_muldiv(a, b, c)),
                 [&] { return str(a) + ", " + str(b) + ", " + str(c); });
    };
    const auto nonzero32 = [&](unsigned lo) { return static_cast<uint32_t>(rng.ulog(lo, 32)); };
    sw.regime("uniform");
    for (int i = 0; i < kN; ++i) {
        const auto b = static_cast<uint32_t>(rng.u64());
        run(rng.u64(), b, std::max(1u, static_cast<uint32_t>(rng.u64())));
    }
    sw.regime("log-uniform");
    for (int i = 0; i < kN; ++i) {
        run(rng.ulog(0, 64), static_cast<uint32_t>(rng.ulog(0, 32)), nonzero32(1));
    }
    sw.regime("near zero"); // quotients 0 .. a few
    for (int i = 0; i < kN; ++i) {
        const uint32_t c = nonzero32(20);
        run(rng.ulog(0, 12), static_cast<uint32_t>(rng.ulog(0, 12)), c);
    }
    sw.regime("near saturation"); // exact quotient within ~2^10 of 2^64
    for (int i = 0; i < kN; ++i) {
        const uint32_t b = nonzero32(1);
        const uint32_t c = nonzero32(1);
        const i128 target = (i128{1} << 64) + rng.range(-1024, 1024);
        const u128 a = static_cast<u128>(target) * c / b;
        run(static_cast<uint64_t>(std::min<u128>(a, UINT64_MAX)), b, c);
    }
}

TEST(FixMuldivU64, EdgeTable) {
    const struct {
        uint64_t a;
        uint32_t b, c;
        uint64_t want;
    } rows[] = {
        {0, 0, 1, 0},
        {0, UINT32_MAX, 1, 0},
        {1, 1, 1, 1},
        {10, 1, 3, 3}, // floor, not rounded
        {2, 1, 3, 0},
        {UINT64_MAX, 1, 1, UINT64_MAX},
        {UINT64_MAX, 3, 3, UINT64_MAX}, // fits exactly: not a saturation
        {UINT64_MAX, UINT32_MAX, UINT32_MAX, UINT64_MAX},
        {UINT64_MAX, 1, 2, (uint64_t{1} << 63) - 1},
        {UINT64_MAX, UINT32_MAX - 1, UINT32_MAX, 0xFFFFFFFEFFFFFFFEu},
        {(uint64_t{1} << 63) - 1, 2, 1, UINT64_MAX - 1},
        {uint64_t{1} << 63, 2, 1, UINT64_MAX}, // 2^64: saturates
        {UINT64_MAX, 2, 1, UINT64_MAX},
        {UINT64_MAX, UINT32_MAX, 1, UINT64_MAX},
        {UINT64_MAX, 2, 2, UINT64_MAX},
        {UINT64_MAX, 1, UINT32_MAX, (uint64_t{1} << 32) + 1},
        {UINT64_MAX, 0, 1, 0},
    };
    for (const auto &r : rows) {
        EXPECT_EQ(fix_muldiv_u64(r.a, r.b, r.c), r.want)
            << "a=" << r.a << " b=" << r.b << " c=" << r.c;
        EXPECT_EQ(static_cast<uint64_t>(ref_muldiv(r.a, r.b, r.c)), r.want)
            << "reference a=" << r.a << " b=" << r.b << " c=" << r.c;
    }
}

// ---- Q16_RATIO ------------------------------------------------------------------------------

// A constant expression, rounded like everything else.
static_assert(Q16_RATIO(1, 1) == Q16_ONE, "");
static_assert(Q16_RATIO(5929, 100) == 3885629, "59.29 = 3885629.44 LSB");
static_assert(Q16_RATIO(1, 3) == 21845, "21845.33");
static_assert(Q16_RATIO(2, 3) == 43691, "43690.67");
static_assert(Q16_RATIO(1, 131072) == 1, "1/2 LSB: tie, away from zero");
static_assert(Q16_RATIO(3, 131072) == 2, "3/2 LSB");
static_assert(Q16_RATIO(1, 131073) == 0, "just below 1/2 LSB");
static_assert(Q16_RATIO(0, 7) == 0, "");
static_assert(Q16_RATIO(32767, 1) == 32767 * Q16_ONE, "");
static_assert(Q16_RATIO(INT32_MAX, 65536) == INT32_MAX, "the largest");

TEST(Q16Ratio, EdgeTable) {
    // The static_asserts above, again at run time against the reference, plus the widest inputs.
    const Row2 rows[] = {
        {1, 1, Q16_ONE},
        {5929, 100, 3885629},
        {1, 3, 21845},
        {2, 3, 43691},
        {1, 131072, 1}, // 1/2 LSB: tie, away from zero
        {3, 131072, 2},
        {5, 131072, 3}, // 5/2: away from zero, not to even
        {1, 131073, 0},
        {0, 7, 0},
        {0, INT32_MAX, 0},
        {1, INT32_MAX, 0},
        {32767, 1, 32767 * Q16_ONE},
        {INT32_MAX, 65536, INT32_MAX},
        {INT32_MAX, INT32_MAX, Q16_ONE},
        {INT32_MAX - 1, INT32_MAX, Q16_ONE}, // 65535.99997
    };
    for (const Row2 &r : rows) {
        EXPECT_EQ(Q16_RATIO(r.a, r.b), r.want) << "n=" << r.a << " d=" << r.b;
        EXPECT_EQ(ref_ratio(r.a, r.b), r.want) << "reference n=" << r.a << " d=" << r.b;
    }
}

// The documented domain: positive n/d, and the rounded result must fit a q16.
TEST(Q16Ratio, RandomSweep) {
    Rng rng;
    Sweep sw("Q16_RATIO", kExact);
    const auto run = [&](int32_t n, int32_t d) {
        sw.check(Q16_RATIO(n, d), ref_ratio(n, d), [&] { return args(n, d); });
    };
    // n <= 32767 d keeps n/d below the q16 limit.
    const auto fit = [](int64_t n, int64_t d) {
        return static_cast<int32_t>(std::min({n, int64_t{32767} * d, int64_t{INT32_MAX}}));
    };
    sw.regime("uniform");
    for (int i = 0; i < kN; ++i) {
        const auto d = static_cast<int32_t>(1 + rng.below(INT32_MAX));
        run(fit(static_cast<int64_t>(rng.below(uint64_t{INT32_MAX} + 1u)), d), d);
    }
    sw.regime("log-uniform");
    for (int i = 0; i < kN; ++i) {
        const auto d = static_cast<int32_t>(rng.ulog(1, 31));
        run(fit(static_cast<int64_t>(rng.ulog(0, 31)), d), d);
    }
    sw.regime("near zero"); // n/d of a few LSB
    for (int i = 0; i < kN; ++i) {
        run(static_cast<int32_t>(rng.ulog(0, 8)), static_cast<int32_t>(rng.ulog(20, 31)));
    }
    sw.regime("near the limit"); // n/d just below 32768
    for (int i = 0; i < kN; ++i) {
        const auto d = static_cast<int32_t>(rng.ulog(1, 16)); // 32768 d < 2^31
        run(static_cast<int32_t>(int64_t{32767} * d +
                                 static_cast<int64_t>(rng.below(static_cast<uint64_t>(d)))),
            d);
    }
    sw.regime("ties"); // n 2^16 / d = k + 1/2: d = 2^e w, n = q w 2^(e-17), w and q odd
    for (int i = 0; i < kN; ++i) {
        const auto e = static_cast<unsigned>(17 + rng.below(14)); // 17..30
        const auto w = static_cast<uint64_t>(rng.ulog(1, 31u - e) | 1u);
        const auto wbits = static_cast<unsigned>(64 - __builtin_clzll(w));
        const auto q = rng.ulog(1, std::max(1u, 31u - wbits - (e - 17u))) | 1u;
        run(static_cast<int32_t>(q * w << (e - 17u)), static_cast<int32_t>(w << e));
    }
}

} // namespace
