// pfr-bench-sil: SIL speed (real-time factor of the circle, no log) and the cost of one ctl_tick.
// SPDX-License-Identifier: MIT
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

#include "pfr/run/args.hpp"
#include "pfr/run/sil.hpp"

extern "C" {
#include "ctl.h"
}

namespace {
using Clock = std::chrono::steady_clock;

// Median of `reps` SIL runs of the circle (position method, STEP), no log, trace kept.
double sil_rtf(int reps, uint64_t *ticks) {
    pfr::run::RunArgs a;
    a.path = "circle";
    const auto spec = pfr::run::make_spec(a);
    std::vector<double> rtf;
    for (int i = 0; i < reps; i++) {
        pfr::run::Session s(spec);
        const auto r = pfr::run::run_sil(s);
        *ticks = r.ticks;
        rtf.push_back(static_cast<double>(r.ticks) * spec.options.tick_s / r.wall_time_s);
    }
    std::sort(rtf.begin(), rtf.end());
    return rtf[rtf.size() / 2];
}

// ns per 3-joint ctl_tick: the controller against a trivial integer plant, moving between two
// waypoints forever (velocity method, so the sequencer keeps advancing).
double ctl_tick_ns(int n) {
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    cfg.method = SEQ_METHOD_VELOCITY;
    static ctl_t c;
    const q16_t zero[3] = {0, 0, 0};
    ctl_init(&c, &cfg, zero);
    ctl_start(&c);
    ctl_input_t in{};
    ctl_output_t out{};
    const q16_t a[3] = {Q16_ONE / 10, Q16_ONE / 20, -Q16_ONE / 10};
    const q16_t b[3] = {0, 0, 0};
    const auto t0 = Clock::now();
    for (int i = 0; i < n; i++) {
        if (ctl_fifo_free(&c) > 0) {
            ctl_push_waypoint(&c, (i / 160) % 2 ? a : b);
        }
        ctl_tick(&c, &in, &out);
        for (int j = 0; j < 3; j++) { // crude plant: follow the model
            in.pos[j] = out.model_pos[j];
        }
    }
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    return dt / n * 1e9;
}
} // namespace

int main(int argc, char **argv) {
    // Defaults are what `make bench` runs; the options exist for profiling one part alone
    // (perf record / valgrind --tool=callgrind on SIL only, or on ctl_tick only).
    int sil_reps = 5;
    int ctl_ticks = 2000000;
    for (int i = 1; i < argc; i++) {
        if (std::strcmp(argv[i], "--sil-reps") == 0 && i + 1 < argc) {
            sil_reps = std::atoi(argv[++i]);
        } else if (std::strcmp(argv[i], "--ctl-ticks") == 0 && i + 1 < argc) {
            ctl_ticks = std::atoi(argv[++i]);
        } else {
            std::printf(
                "Usage: pfr-bench-sil [--sil-reps N] [--ctl-ticks N]\n"
                "Prints JSON: sil_real_time_factor (circle, 50 us tick, no log; median of N "
                "runs, default 5), sil_ns_per_tick, ctl_tick_ns (3 joints; N ticks, default "
                "2000000). N = 0 skips that part.\n");
            return argc == 2 &&
                           (std::strcmp(argv[1], "-h") == 0 || std::strcmp(argv[1], "--help") == 0)
                       ? 0
                       : 2;
        }
    }
    nlohmann::json j = nlohmann::json::object();
    if (sil_reps > 0) {
        uint64_t ticks = 0;
        const double rtf = sil_rtf(sil_reps, &ticks);
        j["sil_real_time_factor"] = rtf;
        j["sil_ns_per_tick"] = 50e-6 / rtf * 1e9;
        j["sil_ticks"] = ticks;
    }
    if (ctl_ticks > 0) {
        j["ctl_tick_ns"] = ctl_tick_ns(ctl_ticks);
    }
    std::printf("%s\n", j.dump().c_str());
    return 0;
}
