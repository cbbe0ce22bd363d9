// Plant sensors: Q15.16 encoder/tach readings, quantization, and seeded, deterministic noise.
// SPDX-License-Identifier: MIT
#include "pfr/plant/sensors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>

namespace pfr::plant {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kLsb = 1.0 / 65536.0;

CartesianState state_of(double th, double w) {
    CartesianState s;
    s.theta << th, -0.5 * th, 2.0 * th;
    s.omega << w, -w, 0.25 * w;
    return s;
}

TEST(PlantSensors, IdealReadingIsStateInQ16) {
    // GIVEN a state and default (ideal) options
    const CartesianModel m;
    const CartesianState s = state_of(1.23456789, -98.7654321);
    std::mt19937_64 rng(42);
    const std::mt19937_64 untouched = rng;
    // WHEN read
    const Sensors r = read(m, s, SensorOptions{}, rng);
    // THEN each value is the nearest Q15.16 of the state, and no random number was drawn
    for (int j = 0; j < kNumJoints; ++j) {
        EXPECT_EQ(r.encoder_rad[j], fixq::from_double(s.theta(j)));
        EXPECT_EQ(r.tach_rad_s[j], fixq::from_double(s.omega(j)));
    }
    EXPECT_TRUE(rng == untouched);
    const Sensors r2 = read(m, s);
    EXPECT_EQ(r2.encoder_rad, r.encoder_rad);
    EXPECT_EQ(r2.tach_rad_s, r.tach_rad_s);
}

TEST(PlantSensors, ReadingsSaturateInQ16) {
    const CartesianModel m;
    const Sensors r = read(m, state_of(1e6, -1e6));
    EXPECT_EQ(r.encoder_rad[0], std::numeric_limits<int32_t>::max());
    EXPECT_EQ(r.tach_rad_s[0], std::numeric_limits<int32_t>::min());
}

TEST(PlantSensors, EncoderCountsAndTachResolution) {
    // GIVEN a 4096-count encoder and a 0.05 rad/s tach; seed for the test angles printed
    const uint64_t seed = 20240501u;
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    std::mt19937_64 gen(seed);
    std::uniform_real_distribution<double> ang(-50.0, 50.0), vel(-1500.0, 1500.0);
    const CartesianModel m;
    SensorOptions so;
    so.encoder_counts_per_rev = 4096;
    so.tach_resolution_rad_s = 0.05;
    const double count = kTwoPi / 4096.0;
    std::mt19937_64 rng(1);
    for (int n = 0; n < 2000; ++n) {
        const CartesianState s = state_of(ang(gen), vel(gen));
        // WHEN read
        const Sensors r = read(m, s, so, rng);
        for (int j = 0; j < kNumJoints; ++j) {
            // THEN the encoder reads the lower edge of its count: 0 <= theta - reading < 1 count
            const double enc = fixq::to_double(r.encoder_rad[j]);
            const double k = std::floor(s.theta(j) / count);
            EXPECT_EQ(r.encoder_rad[j], fixq::from_double(k * count));
            EXPECT_GE(s.theta(j) - enc, -kLsb);
            EXPECT_LT(s.theta(j) - enc, count + kLsb);
            // AND the tach is within half a resolution step (plus half a Q16 LSB)
            const double tach = fixq::to_double(r.tach_rad_s[j]);
            EXPECT_LE(std::abs(tach - s.omega(j)), 0.025 + kLsb);
            EXPECT_EQ(r.tach_rad_s[j], fixq::from_double(std::round(s.omega(j) / 0.05) * 0.05));
        }
    }
}

TEST(PlantSensors, NoiseIsDeterministicForASeed) {
    // GIVEN noise on both sensors and a fixed seed (printed)
    const uint64_t seed = 0x5eed2024u;
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    const CartesianModel m;
    const CartesianState s = state_of(0.75, 12.5);
    SensorOptions so;
    so.encoder_noise_rad = 1e-3;
    so.tach_noise_rad_s = 0.1;
    std::mt19937_64 a(seed), b(seed), c(seed + 1);
    // WHEN two generators with the same seed and one with another read 1000 times
    int differ = 0;
    for (int n = 0; n < 1000; ++n) {
        const Sensors ra = read(m, s, so, a);
        const Sensors rb = read(m, s, so, b);
        const Sensors rc = read(m, s, so, c);
        // THEN the same seed gives the same readings, bit for bit; another seed differs
        ASSERT_EQ(ra.encoder_rad, rb.encoder_rad) << "read " << n;
        ASSERT_EQ(ra.tach_rad_s, rb.tach_rad_s) << "read " << n;
        differ += (ra.encoder_rad != rc.encoder_rad) ? 1 : 0;
    }
    EXPECT_GT(differ, 990);
    // AND each noisy read drew exactly 6 numbers (3 Box-Muller pairs)
    std::mt19937_64 d(seed);
    (void)read(m, s, so, d);
    std::mt19937_64 e(seed);
    e.discard(6);
    EXPECT_TRUE(d == e);
}

TEST(PlantSensors, NoiseHasTheRequestedStatistics) {
    // GIVEN encoder noise 1e-3 rad and tach noise 0.1 rad/s at a state away from zero; seed printed
    const uint64_t seed = 987654321u;
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    const CartesianModel m;
    const CartesianState s = state_of(0.75, 12.5);
    SensorOptions so;
    so.encoder_noise_rad = 1e-3;
    so.tach_noise_rad_s = 0.1;
    std::mt19937_64 rng(seed);
    const int n = 20000;
    double se = 0, se2 = 0, st = 0, st2 = 0, cross = 0;
    // WHEN 20000 readings are taken
    for (int k = 0; k < n; ++k) {
        const Sensors r = read(m, s, so, rng);
        const double de = fixq::to_double(r.encoder_rad[0]) - s.theta(0);
        const double dt = fixq::to_double(r.tach_rad_s[0]) - s.omega(0);
        se += de;
        se2 += de * de;
        st += dt;
        st2 += dt * dt;
        cross += de * dt;
    }
    const double me = se / n, mt = st / n;
    const double sde = std::sqrt(se2 / n - me * me), sdt = std::sqrt(st2 / n - mt * mt);
    const double corr = (cross / n - me * mt) / (sde * sdt);
    std::printf("encoder noise mean %.2e sd %.4e; tach mean %.2e sd %.4e; corr %.3f\n", me, sde, mt,
                sdt, corr);
    // THEN means are ~0 (within 5 standard errors), SDs within 3 % (6 standard errors), and the
    // Box-Muller pair's cos/sin halves are uncorrelated (|r| < 0.04, 5.6 standard errors)
    EXPECT_LT(std::abs(me), 5.0 * 1e-3 / std::sqrt(n));
    EXPECT_LT(std::abs(mt), 5.0 * 0.1 / std::sqrt(n));
    EXPECT_NEAR(sde, 1e-3, 0.03e-3);
    EXPECT_NEAR(sdt, 0.1, 0.003);
    EXPECT_LT(std::abs(corr), 0.04);
}

TEST(PlantSensors, NoiseThenQuantizationStaysOnTheGrid) {
    // GIVEN noise and quantization together (seed printed)
    const uint64_t seed = 31337u;
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    const CartesianModel m;
    const CartesianState s = state_of(3.0, -40.0);
    SensorOptions so;
    so.encoder_counts_per_rev = 2000;
    so.encoder_noise_rad = 0.01;
    so.tach_resolution_rad_s = 0.5;
    so.tach_noise_rad_s = 1.0;
    std::mt19937_64 rng(seed);
    const double count = kTwoPi / 2000.0;
    for (int k = 0; k < 500; ++k) {
        const Sensors r = read(m, s, so, rng);
        // THEN every reading is a whole number of counts / resolution steps (to the Q16 rounding)
        const double ce = fixq::to_double(r.encoder_rad[0]) / count;
        EXPECT_NEAR(ce, std::round(ce), kLsb / count);
        const double ct = fixq::to_double(r.tach_rad_s[0]) / 0.5;
        EXPECT_NEAR(ct, std::round(ct), kLsb / 0.5);
    }
}

} // namespace
} // namespace pfr::plant
