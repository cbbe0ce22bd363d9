// pfr-bench-lcm: raw LCM ping-pong rate between two processes (the floor for HIL lock-step).
// SPDX-License-Identifier: MIT
#include "pfr/common/version.hpp"
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "pfr/run/process.hpp"

namespace {
struct Echo {
    lcm::LCM *lc;
    void on(const lcm::ReceiveBuffer *rb, const std::string &) {
        lc->publish("PFR_BENCH_PONG", rb->data, rb->data_size);
    }
};
struct Count {
    long n = 0;
    void on(const lcm::ReceiveBuffer *, const std::string &) { n++; }
};
} // namespace

int main(int argc, char **argv) {
    if (pfr::print_version_if_asked(argc, argv, "pfr-bench-lcm")) {
        return 0;
    }
    if (argc >= 2 && std::strcmp(argv[1], "--pong") == 0) {
        lcm::LCM lc;
        Echo e{&lc};
        lc.subscribe("PFR_BENCH_PING", &Echo::on, &e);
        while (lc.handle() == 0) {
        }
        return 0;
    }
    if (argc >= 2) {
        std::printf("Usage: pfr-bench-lcm\nStarts a pong process, then ping-pongs 20000 messages "
                    "of 64 bytes one at a time over LCM and prints JSON "
                    "{\"lcm_round_trips_per_s\": N}. Run it inside tools/netns-run.\n");
        return std::strcmp(argv[1], "--help") == 0 ? 0 : 2;
    }
    pfr::run::Child pong(pfr::run::self_dir() + "/pfr-bench-lcm", {"--pong"});
    lcm::LCM lc;
    Count c;
    lc.subscribe("PFR_BENCH_PONG", &Count::on, &c);
    std::vector<uint8_t> msg(64, 0x5a);
    // Wait for the pong process to answer.
    for (int i = 0; i < 500 && c.n == 0; i++) {
        lc.publish("PFR_BENCH_PING", msg.data(), static_cast<unsigned>(msg.size()));
        lc.handleTimeout(10);
    }
    if (c.n == 0) {
        std::fprintf(stderr, "pfr-bench-lcm: no pong\n");
        return 1;
    }
    while (lc.handleTimeout(50) > 0) {
    }
    const long n = 20000;
    long lost = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (long i = 0; i < n; i++) {
        const long before = c.n;
        lc.publish("PFR_BENCH_PING", msg.data(), static_cast<unsigned>(msg.size()));
        while (c.n == before) {
            if (lc.handleTimeout(100) <= 0) {
                lost++;
                break;
            }
        }
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("{\"lcm_round_trips_per_s\": %.1f, \"lcm_lost\": %ld}\n", n / s, lost);
    return 0;
}
