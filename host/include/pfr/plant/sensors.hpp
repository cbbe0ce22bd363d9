// Plant sensors as the MCU reads them: encoder and tach, motor rad, Q15.16, quantized/noisy.
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "pfr/common/fixq.hpp"
#include "pfr/plant/cartesian.hpp"

namespace pfr::plant {

// Everything off by default: the reading is then the exact state rounded to the nearest q16.
struct SensorOptions {
    // Encoder counts per motor revolution (after any quadrature multiplication); 0 = ideal.
    // A count is floor(theta / (2 pi / N)): the reading is the lower edge of the current count,
    // as an incremental encoder zeroed on an edge reports it (error in [0, 2 pi / N)).
    uint32_t encoder_counts_per_rev = 0;
    // Tach resolution, rad/s (e.g. one ADC LSB); 0 = ideal. Mid-tread: rounds to nearest.
    double tach_resolution_rad_s = 0.0;
    // Gaussian noise standard deviations, added before quantization; 0 = none.
    double encoder_noise_rad = 0.0;
    double tach_noise_rad_s = 0.0;
};

// One reading, per joint X, Y, Z: the firmware's ctl_input_t pos / vel.
struct Sensors {
    std::array<q16_t, kNumJoints> encoder_rad{}; // motor position, rad, Q15.16 (saturating)
    std::array<q16_t, kNumJoints> tach_rad_s{};  // motor velocity, rad/s, Q15.16 (saturating)
};

// Reads the sensors. When either noise is on, draws exactly 2 * kNumJoints numbers from `rng`
// (one Box-Muller pair per joint: encoder, tach) and none otherwise, so a run is deterministic for
// a given seed. Box-Muller is written out here rather than std::normal_distribution, whose output
// differs between standard libraries; mt19937_64 itself is fully specified by the standard.
Sensors read(const CartesianModel &model, const CartesianState &state, const SensorOptions &opt,
             std::mt19937_64 &rng);

// The same for any robot: the encoders and tachs sit on the motor shafts of every joint.
Sensors read(const CartesianState &state, const SensorOptions &opt, std::mt19937_64 &rng);

// Ideal reading (no quantization, no noise, no rng), any robot; and the cartesian arm's.
Sensors read(const CartesianState &state);
inline Sensors read(const CartesianModel &model, const CartesianState &state) {
    (void)model;
    return read(state);
}

} // namespace pfr::plant
