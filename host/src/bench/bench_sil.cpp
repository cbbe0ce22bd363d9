// pfr-bench-sil: SIL speed (real-time factor of the circle, no log) and the cost of one ctl_tick.
// SPDX-License-Identifier: MIT
#include "pfr/common/version.hpp"
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

#include "pfr/common/fixq.hpp"
#include "pfr/plant/cartesian.hpp"
#include "pfr/plant/sensors.hpp"
#include "pfr/run/args.hpp"
#include "pfr/run/command_hash.hpp"
#include "pfr/run/sil.hpp"

extern "C" {
#include "ctl.h"
}

namespace {
using Clock = std::chrono::steady_clock;

// Median of `reps` SIL runs of the circle (position method, STEP), no log, trace kept, on the
// robot `robot` (articulated: with spherical limiting, as the shipped paths need). `wall_s`: the
// median run's wall time.
double sil_rtf(int reps, uint64_t *ticks, const std::string &robot = "cartesian",
               double *wall_s = nullptr) {
    pfr::run::RunArgs a;
    a.path = "circle";
    a.robot = robot;
    a.sph_limit = robot == "articulated";
    const auto spec = pfr::run::make_spec(a);
    std::vector<std::pair<double, double>> rtf;
    for (int i = 0; i < reps; i++) {
        pfr::run::Session s(spec);
        const auto r = pfr::run::run_sil(s);
        *ticks = r.ticks;
        rtf.emplace_back(static_cast<double>(r.ticks) * spec.options.tick_s / r.wall_time_s,
                         r.wall_time_s);
    }
    std::sort(rtf.begin(), rtf.end());
    if (wall_s != nullptr) {
        *wall_s = rtf[rtf.size() / 2].second;
    }
    return rtf[rtf.size() / 2].first;
}

// The floor of the SIL design: the circle with only what every tick must do — sensors read
// (six double -> q16), ctl_tick, plant step — and the command hash; no app layer, session,
// streamer or trace. Waypoints go into the FIFO directly whenever it has room. The hash equals
// the full SIL's when the loops do the same work (printed beside it).
struct CoreResult {
    double rtf = 0;
    uint64_t ticks = 0;
    uint64_t hash = 0;
};
// The core loop, its own function so that tools/callgrind-counts.py counts its instructions per
// tick (callgrind's inclusive cost of core_ticks) apart from the set-up.
template <class Stepper, class Model, class State, class Sensed, class Waypoints>
[[gnu::noinline]] uint64_t core_ticks(ctl_t &c, const Stepper &stepper, const Model &model,
                                      State &st, Sensed sn, const Waypoints &wps, size_t &next,
                                      double tick_s, uint64_t &hash) {
    ctl_input_t in{};
    ctl_output_t out{};
    uint64_t ticks = 0;
    Eigen::Vector3d v;
    while (c.seq.state == SEQ_RUNNING && ticks < 10000000u) {
        for (int j = 0; j < 3; j++) {
            in.pos[j] = sn.encoder_rad[static_cast<size_t>(j)];
            in.vel[j] = sn.tach_rad_s[static_cast<size_t>(j)];
        }
        ctl_tick(&c, &in, &out);
        hash = pfr::run::command_hash_add(hash, out.volt);
        for (int j = 0; j < 3; j++) {
            v[j] = pfr::fixq::to_double(out.volt[j]);
        }
        stepper.step(st, v, static_cast<double>(ticks) * tick_s);
        sn = pfr::plant::read(model, st);
        ticks++;
        while (next < wps.size() && ctl_fifo_free(&c) > 0) {
            ctl_push_waypoint(&c, wps[next++].data());
        }
        if (next == wps.size()) {
            ctl_end_of_path(&c);
        }
    }
    return ticks;
}

CoreResult sil_core(int reps) {
    pfr::run::RunArgs a;
    a.path = "circle";
    const auto spec = pfr::run::make_spec(a);
    const double ro = spec.options.ro;
    const auto wps = pfr::run::to_joints(spec.waypoints_in, ro);
    const pfr::plant::CartesianModel model(spec.plant);
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    std::vector<double> rtf;
    CoreResult res;
    for (int rep = 0; rep < reps; rep++) {
        pfr::plant::CartesianState st;
        for (int j = 0; j < 3; j++) {
            st.theta[j] = spec.options.start_in[static_cast<size_t>(j)] / ro;
        }
        static ctl_t c;
        const auto sn = pfr::plant::read(model, st);
        ctl_init(&c, &cfg, sn.encoder_rad.data());
        size_t next = 0;
        while (next < wps.size() && ctl_fifo_free(&c) > 0) {
            ctl_push_waypoint(&c, wps[next++].data());
        }
        ctl_start(&c);
        uint64_t hash = pfr::run::kCommandHashInit;
        const auto t0 = Clock::now();
        const pfr::plant::CartesianStepper stepper(model, spec.options.tick_s, 1);
        const uint64_t ticks =
            core_ticks(c, stepper, model, st, sn, wps, next, spec.options.tick_s, hash);
        const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
        rtf.push_back(static_cast<double>(ticks) * spec.options.tick_s / dt);
        res.ticks = ticks;
        res.hash = hash;
    }
    std::sort(rtf.begin(), rtf.end());
    res.rtf = rtf[rtf.size() / 2];
    return res;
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
    if (pfr::print_version_if_asked(argc, argv, "pfr-bench-sil")) {
        return 0;
    }
    // Defaults are what `make bench` runs; the options exist for profiling one part alone
    // (perf record / valgrind --tool=callgrind on SIL only, or on ctl_tick only).
    int sil_reps = 5;
    int ctl_ticks = 2000000;
    int artic_reps = -1; // -1: as --sil-reps
    for (int i = 1; i < argc; i++) {
        if (std::strcmp(argv[i], "--sil-reps") == 0 && i + 1 < argc) {
            sil_reps = std::atoi(argv[++i]);
        } else if (std::strcmp(argv[i], "--artic-reps") == 0 && i + 1 < argc) {
            artic_reps = std::atoi(argv[++i]);
        } else if (std::strcmp(argv[i], "--ctl-ticks") == 0 && i + 1 < argc) {
            ctl_ticks = std::atoi(argv[++i]);
        } else {
            std::printf(
                "Usage: pfr-bench-sil [--sil-reps N] [--artic-reps N] [--ctl-ticks N]\n"
                "Prints JSON: sil_real_time_factor (circle, 50 us tick, no log; median of N "
                "runs, default 5), sil_ns_per_tick, artic_sil_real_time_factor and "
                "artic_sil_wall_s "
                "(the same circle through the articulated arm), sil_core_real_time_factor (the "
                "same circle "
                "with only "
                "sensors, ctl_tick, plant step and hash per tick: the design's floor), "
                "ctl_tick_ns (3 joints; N ticks, default "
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
        const CoreResult core = sil_core(sil_reps);
        j["sil_core_real_time_factor"] = core.rtf;
        j["sil_core_ns_per_tick"] = 50e-6 / core.rtf * 1e9;
        j["sil_core_ticks"] = core.ticks;
        j["sil_core_hash"] = core.hash;
    }
    if (artic_reps < 0) {
        artic_reps = sil_reps;
    }
    if (artic_reps > 0) {
        // The thesis: "twenty to thirty CPU minutes" for a 500-point articulated path (Ch. VII.D).
        uint64_t ticks = 0;
        double wall = 0.0;
        const double artic = sil_rtf(artic_reps, &ticks, "articulated", &wall);
        j["artic_sil_real_time_factor"] = artic;
        j["artic_sil_ns_per_tick"] = 50e-6 / artic * 1e9;
        j["artic_sil_ticks"] = ticks;
        j["artic_sil_wall_s"] = wall;
    }
    if (ctl_ticks > 0) {
        j["ctl_tick_ns"] = ctl_tick_ns(ctl_ticks);
    }
    std::printf("%s\n", j.dump().c_str());
    return 0;
}
