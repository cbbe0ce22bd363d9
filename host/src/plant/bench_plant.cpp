// pfr-bench-plant: cost of one 3-axis plant tick (RK4 step; step + sensor read), JSON on stdout.
// SPDX-License-Identifier: MIT
#include "pfr/common/version.hpp"
#include "pfr/plant/cartesian.hpp"
#include "pfr/plant/sensors.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <random>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

// Bang-bang voltages like the servo's (+-VSAT = 150 V), flipping every 200 ticks (10 ms) so the
// state stays bounded and the branch-free step sees realistic values.
Eigen::Vector3d volts_at(uint64_t tick) {
    const double v = ((tick / 200u) % 2u == 0u) ? 150.0 : -150.0;
    return Eigen::Vector3d(v, -v, v);
}

struct Result {
    double seconds;
    int64_t checksum; // keeps the optimizer honest
};

Result run(uint64_t ticks, bool with_read) {
    const pfr::plant::CartesianModel model;
    pfr::plant::CartesianState state;
    const pfr::plant::SensorOptions sopt; // defaults: what the SIL uses
    std::mt19937_64 rng(1);
    int64_t sum = 0;
    const auto t0 = Clock::now();
    for (uint64_t k = 0; k < ticks; ++k) {
        const double t = static_cast<double>(k) * pfr::plant::kDefaultTickS;
        if (with_read) {
            const pfr::plant::Sensors s = pfr::plant::read(model, state, sopt, rng);
            sum += s.encoder_rad[0] ^ s.tach_rad_s[2];
        }
        (void)pfr::plant::step(model, state, volts_at(k), pfr::plant::kDefaultTickS, t);
    }
    const auto t1 = Clock::now();
    sum += static_cast<int64_t>(state.theta.sum());
    return {std::chrono::duration<double>(t1 - t0).count(), sum};
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

} // namespace

int main(int argc, char **argv) {
    if (pfr::print_version_if_asked(argc, argv, "pfr-bench-plant")) {
        return 0;
    }
    // Optional argument: ticks per batch (default 400000 = 20 s simulated); 5 batches each.
    const bool help =
        argc > 1 && (std::strcmp(argv[1], "-h") == 0 || std::strcmp(argv[1], "--help") == 0);
    const uint64_t ticks = argc > 1 && !help ? std::strtoull(argv[1], nullptr, 10) : 400000u;
    if (help || ticks == 0 || argc > 2) {
        std::fprintf(help ? stdout : stderr,
                     "usage: pfr-bench-plant [ticks per batch > 0]\nTimes the cartesian plant's "
                     "step (and step + sensor read) at the 50 us tick, 5 batches (default 400000 "
                     "ticks each); prints JSON with plant_steps_per_s.\n");
        return help ? 0 : 2;
    }
    constexpr int kBatches = 5;
    (void)run(ticks / 10 + 1, true); // warm-up
    std::vector<double> step_s, read_s;
    int64_t checksum = 0;
    for (int b = 0; b < kBatches; ++b) {
        const Result a = run(ticks, false);
        const Result c = run(ticks, true);
        step_s.push_back(a.seconds);
        read_s.push_back(c.seconds);
        checksum += a.checksum + c.checksum;
    }
    // Median of the batches is the headline (robust to other load on the machine); best is the
    // code's own cost.
    const double n = static_cast<double>(ticks);
    const double med = median(step_s);
    const double best = *std::min_element(step_s.begin(), step_s.end());
    std::printf("{\"plant_steps_per_s\": %.0f, \"plant_steps_per_s_best\": %.0f, "
                "\"step_ns\": %.1f, \"step_read_ns\": %.1f, \"plant_real_time_factor\": %.0f, "
                "\"ticks\": %llu, \"batches\": %d, \"tick_s\": %g, \"substeps\": 1, "
                "\"checksum\": %lld}\n",
                n / med, n / best, 1e9 * med / n, 1e9 * median(read_s) / n,
                n * pfr::plant::kDefaultTickS / med, static_cast<unsigned long long>(ticks),
                kBatches, pfr::plant::kDefaultTickS, static_cast<long long>(checksum));
    return 0;
}
