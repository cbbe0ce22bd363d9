// `pfr run`: one path through the servo, in SIL (in-process) or HIL (pfr-plant + pfr-mcu over LCM),
// leaving run.lcmlog, trace.csv and summary.json (and the report) in the output directory.
// SPDX-License-Identifier: MIT
#include "command.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <thread>

#include "pfr/run/args.hpp"
#include "pfr/run/eventlog.hpp"
#include "pfr/run/finish.hpp"
#include "pfr/run/outputs.hpp"
#include "pfr/run/process.hpp"
#include "pfr/run/sil.hpp"

namespace {
using pfr::cli::BadInput;

struct Args {
    pfr::run::RunArgs run;
    std::string mode = "sil";
    bool quiet = false;
    bool no_report = false;
    bool check = false;
    bool json = false;
    double tolerance_mil = pfr::run::kDefaultToleranceMil;
    std::vector<std::string> see_also;
};

// "%.3g", or "?" for a null (not computable) summary value.
std::string mil3(const nlohmann::json &v) {
    if (!v.is_number()) {
        return "?";
    }
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v.get<double>());
    return b;
}

// SIL: the session in this process, logging to OUT/run.lcmlog.
pfr::run::RunMeta run_sil(const pfr::run::RunArgs &a, const pfr::run::RunSpec &spec) {
    return pfr::run::run_sil_logged(a, spec, a.out);
}

// HIL: pfr-mcu and pfr-plant as two processes (in a private network namespace unless --lcm-url).
// PIL: the same with pfr-pil, the bridge to the Cortex-M3 image under QEMU, as the MCU.
pfr::run::RunMeta run_hil(const pfr::run::RunArgs &a, bool quiet) {
    const bool pil = a.log_mode == "pil";
    if (a.lcm_url.empty()) {
        pfr::run::enter_private_netns();
    }
    const std::string dir = pfr::run::self_dir();
    std::remove((a.out + "/plant.json").c_str());
    const std::string pil_stats = a.out + "/pil.json";
    std::remove(pil_stats.c_str());
    // The MCU this run starts is this run's, on a private namespace or a real network alike: it
    // ends with pfr run (issue 16: with --lcm-url it was left running, parent 1).
    std::vector<std::string> mcu_args{"--exit-with-parent"};
    if (!a.lcm_url.empty()) {
        mcu_args.insert(mcu_args.end(), {"--lcm-url", a.lcm_url});
    }
    if (pil) {
        mcu_args.insert(mcu_args.end(), {"--stats", pil_stats}); // both ends' counters
    } else if (quiet) {
        mcu_args.push_back("--quiet");
    }
    if (a.drop > 0 || a.dup > 0) {
        char b[64];
        std::snprintf(b, sizeof(b), "%.17g", a.drop);
        mcu_args.insert(mcu_args.end(), {"--drop", b});
        std::snprintf(b, sizeof(b), "%.17g", a.dup);
        mcu_args.insert(mcu_args.end(), {"--dup", b, "--seed", std::to_string(a.seed + 1)});
    }
    pfr::run::Child mcu(dir + (pil ? "/pfr-pil" : "/pfr-mcu"), mcu_args);
    auto plant_args = pfr::run::plant_node_argv(a);
    if (quiet) { // -q: the children say nothing either (their errors still reach stderr)
        plant_args.erase(std::remove(plant_args.begin(), plant_args.end(), "--progress"),
                         plant_args.end());
    }
    pfr::run::Child plant(dir + "/pfr-plant", plant_args);
    pfr::run::forward_stop_to(plant.pid()); // kill -INT of pfr run alone stops the plant too
    const int rc = plant.wait();
    pfr::run::forward_stop_to(0);
    mcu.terminate();
    nlohmann::json pj;
    std::ifstream f(a.out + "/plant.json");
    if (f) {
        pj = nlohmann::json::parse(f, nullptr, false);
    }
    if (!pj.is_object()) {
        throw std::runtime_error("pfr-plant exited with status " + std::to_string(rc) +
                                 " without a result");
    }
    const uint64_t hash = std::stoull(pj.value("command_hash", std::string("0x0")), nullptr, 16);
    pfr::run::RunMeta meta{a.log_mode,
                           pj.value("outcome", std::string("?")),
                           pj.value("message", std::string()),
                           pj.value("wall_time_s", 0.0),
                           hash,
                           nullptr};
    if (pil) {
        meta.bridge = pfr::run::read_bridge_stats(pil_stats); // written when pfr-pil ended
    }
    meta.link = nlohmann::json::object();
    for (const char *k : {"rerequests", "missed_deadlines", "dropped", "duplicated", "rejected",
                          "stale_commands", "chunk_retransmits"}) {
        if (pj.contains(k)) {
            meta.link[k] = pj[k];
        }
    }
    return meta;
}

const bool registered = pfr::cli::add_command("run", [](CLI::App &app) {
    auto a = std::make_shared<Args>();
    auto *sub = app.add_subcommand(
        "run", "Run a path through the servo: SIL (firmware in this process) or HIL (pfr-plant "
               "and pfr-mcu over LCM, in a private network namespace unless --lcm-url). Writes "
               "OUT/run.lcmlog, OUT/trace.csv, OUT/summary.json (with the verdict against "
               "--tolerance) and the report; OUT must be new, empty or a previous run's (whose "
               "files are removed first).");
    sub->footer("Exit status: 0 the run completed (with --check: and its verdict is pass); 1 it "
                "did not complete (outcome not done) or an error; 2 bad input (options, path, "
                "robot, OUT not a pfr run's directory); 3 --check and the verdict is fail; 130 "
                "interrupted (SIGINT or SIGTERM: the run stops between ticks, its log is closed "
                "and its summary written with outcome interrupted; a second signal ends it at "
                "once).");
    pfr::run::add_run_options(sub, a->run);
    sub->add_option("--mode", a->mode,
                    "sil, hil, or pil (the Cortex-M3 image under QEMU through pfr-pil; needs "
                    "make firmware)")
        ->check(CLI::IsMember({"sil", "hil", "pil"}))
        ->capture_default_str();
    pfr::run::add_hil_options(sub, a->run);
    sub->add_flag("-q,--quiet", a->quiet,
                  "no summary line on stdout, no progress from the plant and MCU nodes");
    sub->add_flag("--json", a->json,
                  "print summary.json on stdout instead of the summary and verdict lines");
    sub->add_flag("--no-report", a->no_report, "skip the figures (PNG) and index.html");
    sub->add_option("--tolerance", a->tolerance_mil,
                    "the verdict's tolerance on the path error at waypoint advances, per axis, "
                    "mil (the thesis' 0.001 in)")
        ->capture_default_str();
    sub->add_flag("--check", a->check,
                  "exit 3 when the verdict is fail (for CI): the path error at an advance above "
                  "--tolerance, or a waypoint not done once in order");
    sub->add_option("--see-also", a->see_also,
                    "TEXT=HREF: a link in index.html's See also list (e.g. another run's "
                    "report); repeatable");
    return [a, sub] {
        pfr::run::Links links;
        for (const auto &s : a->see_also) {
            const size_t eq = s.find('=');
            if (eq == std::string::npos || eq == 0 || eq + 1 == s.size()) {
                throw BadInput("--see-also: must be TEXT=HREF, not \"" + s + "\"");
            }
            links.emplace_back(s.substr(0, eq), s.substr(eq + 1));
        }
        if (a->run.command_line.empty()) {
            a->run.command_line = pfr::run::invocation(); // provenance, in the log
        }
        pfr::run::RunSpec spec;
        try {
            pfr::run::check_tolerance_mil(a->tolerance_mil);
            spec = pfr::run::make_spec(a->run);
            (void)pfr::run::make_hil_options(a->run);
            if (a->mode == "pil" && (a->run.drop > 0 || a->run.dup > 0)) {
                throw std::invalid_argument("--drop/--dup: HIL only (pfr-pil has --corrupt)");
            }
        } catch (const std::invalid_argument &e) {
            throw BadInput(e.what());
        }
        try {
            // A --no-report rerun must not leave the previous run's report beside its summary.
            pfr::run::prepare_run_dir(a->run.out);
        } catch (const std::invalid_argument &e) {
            throw BadInput(e.what());
        }
        for (const auto &w : pfr::run::ineffective_options(a->run, a->mode)) {
            std::cerr << "pfr run: warning: " << w << "\n";
        }
        if (a->mode != "sil") {
            a->run.log_mode = a->mode; // hil or pil: the plant node records it
        }
        // QEMU on a loaded host can stall for a good part of a second (seen once in an
        // articulated circle, 0.51 s with nothing from the board, while builds ran on both
        // cores): give a PIL board 5 s of re-requests before declaring it lost, unless asked.
        if (a->mode == "pil" && sub->get_option("--max-rerequests")->count() == 0) {
            a->run.max_rerequests = 500;
        }
        pfr::run::install_stop_handlers();
        auto meta = a->mode == "sil" ? run_sil(a->run, spec) : run_hil(a->run, a->quiet);
        meta.tolerance_mil = a->tolerance_mil;
        auto fo = pfr::run::finish_options(a->run, !a->no_report);
        fo.links = links;
        const auto done = pfr::run::finish_run(a->run.out, meta, fo);
        const auto &log = done.log;
        const auto &summary = done.summary;
        if (a->json) {
            std::cout << summary.dump(2) << "\n";
        } else if (!a->quiet) {
            const auto &pe = summary["peak_path_error_in"];
            const double tc = summary["completion_time_s"].get<double>();
            char completion[64];
            if (tc >= 0) {
                std::snprintf(completion, sizeof completion, "completion %.4f s", tc);
            } else {
                std::snprintf(completion, sizeof completion, "not completed");
            }
            std::printf("%s %s: %s, %zu points, %llu ticks, %s, peak path error "
                        "[%.3f %.3f %.3f] mil, distance to path peak %s rms %s mil, rt x%.3g, "
                        "hash %s -> %s\n",
                        meta.mode.c_str(), a->run.path.c_str(), meta.outcome.c_str(),
                        spec.waypoints_in.size(), static_cast<unsigned long long>(log.ticks),
                        completion, pe[0].get<double>() * 1e3, pe[1].get<double>() * 1e3,
                        pe[2].get<double>() * 1e3, mil3(summary["peak_path_distance_mil"]).c_str(),
                        mil3(summary["rms_path_distance_mil"]).c_str(),
                        summary["real_time_factor"].get<double>(),
                        summary["command_hash"].get<std::string>().c_str(), a->run.out.c_str());
        }
        const auto &verdict = summary["verdict"];
        const bool pass = verdict["result"] == "pass";
        if (!a->json && (!a->quiet || (a->check && !pass))) {
            std::printf("verdict %s at %s mil\n", pass ? "PASS" : "FAIL",
                        mil3(summary["tolerance_mil"]).c_str());
            for (const auto &r : verdict["reasons"]) {
                std::printf("  fail: %s\n", r.get<std::string>().c_str());
            }
            for (const auto &w : verdict["warnings"]) {
                std::printf("  note: %s\n", w.get<std::string>().c_str());
            }
        }
        if (meta.outcome == "interrupted" || pfr::run::stop_requested()) {
            std::cerr << "pfr run: interrupted: " << log.ticks << " ticks in " << a->run.out
                      << "/run.lcmlog, summary written (exit " << pfr::cli::kInterrupted << ")\n";
            return pfr::cli::kInterrupted;
        }
        if (meta.outcome != "done") {
            std::cerr << "pfr run: " << meta.outcome << ": " << meta.message << "\n";
            return pfr::cli::kFailed;
        }
        if (a->check && !pass) {
            std::cerr << "pfr run: --check: verdict fail (exit " << pfr::cli::kCheckFailed << ")\n";
            return pfr::cli::kCheckFailed;
        }
        return pfr::cli::kOk;
    };
});
} // namespace
