// pfr-test-inject: publishes malformed messages (foreign types, truncated buffers, random bytes) on
// every pfr channel for a while, to prove both nodes count and ignore them. Test-only.
// SPDX-License-Identifier: MIT
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <lcm/lcm-cpp.hpp>
#include <random>
#include <thread>
#include <vector>

#include "pfr/mcu_status_t.hpp"
#include "pfr/sensor_state_t.hpp"
#include "pfr_channels.h"

int main(int argc, char **argv) {
    if (argc != 2 || std::atof(argv[1]) <= 0) {
        std::fprintf(stderr, "Usage: pfr-test-inject SECONDS\n");
        return 2;
    }
    const double secs = std::atof(argv[1]);
    lcm::LCM lc;
    if (!lc.good()) {
        return 1;
    }
    std::mt19937 rng(7);
    const char *channels[] = {PFR_CH_STATE,     PFR_CH_COMMAND, PFR_CH_CONFIG,
                              PFR_CH_WAYPOINTS, PFR_CH_CONTROL, PFR_CH_STATUS};
    // A real message of the wrong type, and the same one cut short.
    pfr::mcu_status_t foreign{};
    foreign.run_id = 1;
    std::vector<uint8_t> wrong(static_cast<size_t>(foreign.getEncodedSize()));
    foreign.encode(wrong.data(), 0, static_cast<int>(wrong.size()));
    pfr::sensor_state_t st{};
    st.run_id = 1;
    st.num_joints = 3;
    std::vector<uint8_t> cut(static_cast<size_t>(st.getEncodedSize()));
    st.encode(cut.data(), 0, static_cast<int>(cut.size()));
    cut.resize(cut.size() / 2);
    const auto t0 = std::chrono::steady_clock::now();
    long sent = 0;
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < secs) {
        for (const char *ch : channels) {
            if (std::string(ch) != PFR_CH_STATUS) {
                lc.publish(ch, wrong.data(), static_cast<unsigned>(wrong.size()));
            }
            lc.publish(ch, cut.data(), static_cast<unsigned>(cut.size()));
            std::vector<uint8_t> junk(rng() % 64);
            for (auto &b : junk) {
                b = static_cast<uint8_t>(rng());
            }
            lc.publish(ch, junk.data(), static_cast<unsigned>(junk.size()));
            sent += 3;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    std::printf("%ld\n", sent);
    return 0;
}
