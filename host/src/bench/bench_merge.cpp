// pfr-bench-merge: merges the benchmarks' JSON objects into one (build/bench.json): the headline
// figures at the top level, each benchmark's full output under its name; adds the HIL lock-step
// tick rate from a HIL run's summary.json and its ratio to the raw LCM ping-pong rate, and from a
// PIL run's the PIL tick rate and the Cortex-M3 cost of ctl_tick (QEMU instructions per tick).
// SPDX-License-Identifier: MIT
#include "pfr/common/version.hpp"
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

int main(int argc, char **argv) {
    if (pfr::print_version_if_asked(argc, argv, "pfr-bench-merge")) {
        return 0;
    }
    nlohmann::json out = nlohmann::json::object();
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::printf("Usage: pfr-bench-merge NAME=FILE.json... [--hil-summary SUMMARY.json] "
                        "[--pil-summary SUMMARY.json]\n");
            return 0;
        }
        const bool hil = a == "--hil-summary";
        const bool pil = a == "--pil-summary";
        if ((hil || pil) && ++i >= argc) {
            std::cerr << "pfr-bench-merge: " << a << " needs a file\n";
            return 2;
        }
        std::string name, file = argv[i];
        if (!hil && !pil) {
            const auto eq = file.find('=');
            if (eq == std::string::npos) {
                std::cerr << "pfr-bench-merge: expected NAME=FILE, got " << file << "\n";
                return 2;
            }
            name = file.substr(0, eq);
            file = file.substr(eq + 1);
        }
        std::ifstream f(file);
        const auto j = nlohmann::json::parse(f, nullptr, false);
        if (!j.is_object()) {
            std::cerr << "pfr-bench-merge: " << file << ": not a JSON object\n";
            return 2;
        }
        if (hil) {
            const double wall = j.value("wall_time_s", 0.0);
            const double ticks = j.value("ticks", 0.0);
            out["hil_ticks_per_s"] = wall > 0 ? ticks / wall : 0.0;
            out["hil_ticks"] = ticks;
            out["hil_command_hash"] = j.value("command_hash", std::string());
        } else if (pil) {
            const double wall = j.value("wall_time_s", 0.0);
            const double ticks = j.value("ticks", 0.0);
            out["pil_ticks_per_s"] = wall > 0 ? ticks / wall : 0.0;
            out["pil_ticks"] = ticks;
            out["pil_command_hash"] = j.value("command_hash", std::string());
            const auto c = j.value("mcu_cycles_per_tick", nlohmann::json::object());
            out["pil_cycles_per_tick_max"] = c.value("max", 0.0);
            out["pil_cycles_per_tick_mean"] = c.value("mean", 0.0);
            out["pil_cycles_counted_as"] = c.value("counted_as", std::string("(not measured)"));
            // The same counts under issue 15's names: QEMU -icount counts guest instructions.
            out["ctl_tick_instructions_m3_max"] = out["pil_cycles_per_tick_max"];
            out["ctl_tick_instructions_m3_mean"] = out["pil_cycles_per_tick_mean"];
        } else {
            out["details"][name] = j;
            for (const char *k :
                 {"sil_real_time_factor", "sil_core_real_time_factor", "artic_sil_real_time_factor",
                  "ctl_tick_ns", "plant_steps_per_s", "path_points_per_s", "report_s",
                  "lcm_round_trips_per_s", "sweep_runs_per_s", "sweep_speedup_jobs2",
                  "ctl_tick_instructions_x86", "plant_step_instructions_x86",
                  "sil_core_instructions_per_tick", "sil_instructions_per_tick"}) {
                if (j.contains(k)) {
                    out[k] = j[k];
                }
            }
        }
    }
    if (out.contains("hil_ticks_per_s") && out.contains("lcm_round_trips_per_s")) {
        out["hil_vs_lcm"] =
            out["hil_ticks_per_s"].get<double>() / out["lcm_round_trips_per_s"].get<double>();
    }
    std::cout << out.dump(2) << "\n";
    return 0;
}
