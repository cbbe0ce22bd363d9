// fixq::from_double (no libm) against the std::round definition it replaced: identical for every
// input class (ties, saturation edges, NaN, infinities, denormals, random doubles).
// SPDX-License-Identifier: MIT
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <vector>

#include "pfr/common/fixq.hpp"

namespace {

// The previous definition, verbatim.
q16_t ref_from_double(double x) {
    if (std::isnan(x)) {
        return 0;
    }
    const double r = std::round(x * 65536.0);
    if (r >= static_cast<double>(std::numeric_limits<int32_t>::max())) {
        return std::numeric_limits<int32_t>::max();
    }
    if (r <= static_cast<double>(std::numeric_limits<int32_t>::min())) {
        return std::numeric_limits<int32_t>::min();
    }
    return static_cast<q16_t>(r);
}

struct Count {
    long cases = 0;
    long failures = 0;
    void check(double x) {
        cases++;
        const q16_t a = pfr::fixq::from_double(x);
        const q16_t b = ref_from_double(x);
        if (a != b && ++failures <= 10) {
            ADD_FAILURE() << "x=" << x << " (" << std::hexfloat << x << std::defaultfloat
                          << "): new " << a << ", std::round " << b;
        }
    }
};

double from_bits(uint64_t b) {
    double d;
    std::memcpy(&d, &b, sizeof d);
    return d;
}

TEST(PerfFixqIdentity, EdgesTiesAndNeighbours) {
    Count c;
    // GIVEN every tie k + 1/2 (and its two neighbouring doubles) for k across the whole q16 range
    //       ends and around zero, the saturation edges, the specials
    std::vector<double> ys;
    for (int64_t k = -70000; k <= 70000; k++) {
        ys.push_back(static_cast<double>(k) + 0.5);
        ys.push_back(static_cast<double>(k));
    }
    for (int64_t k = -70000; k <= 70000; k++) {
        ys.push_back(2147483647.0 + static_cast<double>(k) / 4.0);
        ys.push_back(-2147483648.0 + static_cast<double>(k) / 4.0);
    }
    for (double y : ys) {
        const double x = y / 65536.0; // exact: a power-of-two scale
        c.check(x);
        c.check(std::nextafter(x, 1e300));
        c.check(std::nextafter(x, -1e300));
    }
    for (double x :
         {0.0, -0.0, 0.49999999999999994 / 65536.0, -0.49999999999999994 / 65536.0,
          std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN(),
          std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max(),
          std::numeric_limits<double>::lowest(), 1e-300, -1e-300, 32767.99999, -32768.0,
          -32768.00001, 32768.0}) {
        c.check(x);
    }
    std::printf("[ identity ] from_double edges: %ld inputs\n", c.cases);
    // THEN every result equals std::round's
    EXPECT_EQ(c.failures, 0);
}

TEST(PerfFixqIdentity, RandomDoubles) {
    Count c;
    std::mt19937_64 rng(0x66697871u);
    std::uniform_real_distribution<double> in_range(-40000.0, 40000.0);
    // GIVEN 4 M doubles in and beyond the q16 range and 4 M arbitrary bit patterns
    for (int i = 0; i < 4000000; i++) {
        c.check(in_range(rng));
        c.check(from_bits(rng()));
    }
    std::printf("[ identity ] from_double random: %ld inputs\n", c.cases);
    // THEN every result equals std::round's
    EXPECT_EQ(c.failures, 0);
}

} // namespace
