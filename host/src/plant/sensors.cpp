// Plant sensors: encoder and tach readings in the firmware's Q15.16, with quantization and noise.
// SPDX-License-Identifier: MIT
#include "pfr/plant/sensors.hpp"

#include <cmath>

namespace pfr::plant {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

// Uniform in (0, 1] and [0, 1) from the top 53 bits of one mt19937_64 draw.
double uniform_open0(std::mt19937_64 &rng) {
    return static_cast<double>((rng() >> 11) + 1u) * 0x1.0p-53;
}
double uniform_closed0(std::mt19937_64 &rng) {
    return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

} // namespace

Sensors read(const CartesianModel &model, const CartesianState &state, const SensorOptions &opt,
             std::mt19937_64 &rng) {
    (void)model;
    return read(state, opt, rng);
}

Sensors read(const CartesianState &state, const SensorOptions &opt, std::mt19937_64 &rng) {
    const bool noisy = opt.encoder_noise_rad > 0.0 || opt.tach_noise_rad_s > 0.0;
    if (!noisy && opt.encoder_counts_per_rev == 0 && !(opt.tach_resolution_rad_s > 0.0)) {
        return read(state); // ideal sensors: the same readings, without the per-joint tests
    }
    const double count_rad = opt.encoder_counts_per_rev > 0
                                 ? kTwoPi / static_cast<double>(opt.encoder_counts_per_rev)
                                 : 0.0;
    Sensors out;
    for (int j = 0; j < kNumJoints; ++j) {
        double pos = state.theta(j);
        double vel = state.omega(j);
        if (noisy) {
            // Box-Muller: one pair per joint, always both draws, so the stream does not depend on
            // which of the two noises is on.
            const double radius = std::sqrt(-2.0 * std::log(uniform_open0(rng)));
            const double angle = kTwoPi * uniform_closed0(rng);
            pos += opt.encoder_noise_rad * radius * std::cos(angle);
            vel += opt.tach_noise_rad_s * radius * std::sin(angle);
        }
        if (count_rad > 0.0) {
            pos = std::floor(pos / count_rad) * count_rad;
        }
        if (opt.tach_resolution_rad_s > 0.0) {
            vel = std::round(vel / opt.tach_resolution_rad_s) * opt.tach_resolution_rad_s;
        }
        out.encoder_rad[static_cast<size_t>(j)] = fixq::from_double(pos);
        out.tach_rad_s[static_cast<size_t>(j)] = fixq::from_double(vel);
    }
    return out;
}

Sensors read(const CartesianState &state) {
    Sensors out;
    for (int j = 0; j < kNumJoints; ++j) {
        out.encoder_rad[static_cast<size_t>(j)] = fixq::from_double(state.theta(j));
        out.tach_rad_s[static_cast<size_t>(j)] = fixq::from_double(state.omega(j));
    }
    return out;
}

} // namespace pfr::plant
