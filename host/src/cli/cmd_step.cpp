// `pfr step` and `pfr sweep steps`: single-axis step responses and the Table 4.2 grid, via SIL.
// SPDX-License-Identifier: MIT
#include "command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "pfr/run/steps.hpp"

namespace {
using pfr::cli::BadInput;

const char *axis_name(int a) {
    return a == 0 ? "x" : (a == 1 ? "y" : "z");
}

struct StepArgs {
    std::string axis = "x";
    double size = 0.1;
    std::string excitation = "step";
    double tv = 0.0075;
    double tick = 50e-6;
    int divider = 5;
    bool json = false;
    bool adapt = false;
};

const bool registered_step = pfr::cli::add_command("step", [](CLI::App &app) {
    auto a = std::make_shared<StepArgs>();
    auto *sub = app.add_subcommand(
        "step", "One step from rest on one axis through SIL: completion time (first tick with "
                "|E| < VALMIN on that joint), overshoot, final error");
    sub->add_option("--axis", a->axis, "axis: x, y or z")
        ->required()
        ->check(CLI::IsMember({"x", "y", "z"}));
    sub->add_option("--size", a->size, "step size, inches (tip); negative steps allowed")
        ->required();
    sub->add_option("--excitation", a->excitation, "step or ramp")
        ->check(CLI::IsMember({"step", "ramp"}));
    sub->add_option("--tv", a->tv, "RAMP rise time TV, s")->capture_default_str();
    sub->add_option("--tick", a->tick, "servo tick, s (ROBSIM1 5e-5, ROBSIM2 1e-5, ROBSIM3 2.5e-6)")
        ->capture_default_str();
    sub->add_option("--sample-divider", a->divider, "model resync every N ticks")
        ->capture_default_str();
    sub->add_flag("--json", a->json, "print JSON instead of text");
    sub->add_flag("--adapt-km", a->adapt, "the listing's KM adaptation (off by default)");
    return [a] {
        pfr::run::RunOptions o;
        o.excitation =
            a->excitation == "ramp" ? pfr::run::Excitation::kRamp : pfr::run::Excitation::kStep;
        o.tv_s = a->tv;
        o.tick_s = a->tick;
        o.sample_divider = a->divider;
        o.adapt_km = a->adapt;
        const int axis = a->axis == "x" ? 0 : (a->axis == "y" ? 1 : 2);
        pfr::run::StepResult r;
        try {
            pfr::run::validate(o);
            r = pfr::run::run_step(axis, a->size, o);
        } catch (const std::invalid_argument &e) {
            throw BadInput(e.what());
        }
        if (a->json) {
            nlohmann::json j = {{"axis", axis_name(axis)},
                                {"size_in", r.size_in},
                                {"time_s", r.time_s},
                                {"overshoot_in", r.overshoot_in},
                                {"final_error_in", r.final_error_in},
                                {"completed", r.completed}};
            std::cout << j.dump(2) << "\n";
        } else {
            char completion[64];
            if (r.time_s >= 0) {
                std::snprintf(completion, sizeof completion, "completion %.2f ms", r.time_s * 1e3);
            } else {
                std::snprintf(completion, sizeof completion, "no completion");
            }
            std::printf(
                "axis %s, step %.4g in (%s): %s, overshoot %.4f in, final error %.5f in%s\n",
                axis_name(axis), r.size_in, a->excitation.c_str(), completion, r.overshoot_in,
                r.final_error_in, r.completed ? "" : "  (NOT COMPLETED)");
        }
        if (!r.completed) {
            std::cerr << "pfr step: " << r.message << "\n";
            return pfr::cli::kFailed;
        }
        return pfr::cli::kOk;
    };
});

const bool registered_sweep = pfr::cli::add_command("sweep", [](CLI::App &app) {
    auto json = std::make_shared<bool>(false);
    auto threads = std::make_shared<unsigned>(0);
    auto *sub = app.add_subcommand("sweep", "Parameter sweeps through SIL");
    sub->require_subcommand(1);
    auto *steps = sub->add_subcommand(
        "steps", "The whole Table 4.2 grid (ROBSIM1/2/3/2N step sizes on X, Y, Z) beside the "
                 "thesis' times");
    steps->add_flag("--json", *json,
                    "print a JSON list of {program, axis, size, time_s, thesis_s}");
    steps->add_option("--threads", *threads, "worker threads (0 = one per core)");
    return [json, threads] {
        const auto rows = pfr::run::sweep_table_4_2(*threads, true);
        if (*json) {
            nlohmann::json out = nlohmann::json::array();
            for (const auto &e : rows) {
                out.push_back({{"program", e.program},
                               {"axis", axis_name(e.axis)},
                               {"size", e.size_in},
                               {"time_s", e.time_s},
                               {"thesis_s", e.thesis_s}});
            }
            std::cout << out.dump(2) << "\n";
            return pfr::cli::kOk;
        }
        std::printf("%-9s %6s %4s %9s %9s %8s\n", "program", "size", "axis", "ours_ms", "thesis_ms",
                    "dev_%");
        std::vector<double> dev1;
        for (const auto &e : rows) {
            std::printf("%-9s %6.3f %4s %9.2f %9.2f %+8.1f\n", e.program.c_str(), e.size_in,
                        axis_name(e.axis), e.time_s * 1e3, e.thesis_s * 1e3, e.deviation_pct());
            if (e.program == "ROBSIM1") {
                dev1.push_back(std::fabs(e.deviation_pct()));
            }
        }
        std::sort(dev1.begin(), dev1.end());
        if (!dev1.empty()) {
            const double med = (dev1[(dev1.size() - 1) / 2] + dev1[dev1.size() / 2]) / 2.0;
            std::printf("ROBSIM1: median |deviation| %.1f %%, largest %.1f %% (%zu values)\n", med,
                        dev1.back(), dev1.size());
        }
        return pfr::cli::kOk;
    };
});
} // namespace
