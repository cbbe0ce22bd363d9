// `pfr report LOG --out DIR`: the figures, CSVs and index.html of a run, from its log alone.
// SPDX-License-Identifier: MIT
#include "command.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <sys/stat.h>

#include "pfr/run/eventlog.hpp"
#include "pfr/run/finish.hpp"
#include "pfr/run/outputs.hpp"

namespace {
struct Args {
    std::string log;
    std::string out;
    double tolerance_mil = pfr::run::kDefaultToleranceMil;
};

const bool registered = pfr::cli::add_command("report", [](CLI::App &app) {
    auto a = std::make_shared<Args>();
    auto *sub = app.add_subcommand(
        "report", "Render a run's report (PNG figures, CSV of the plotted series, index.html "
                  "with the run's summary) from its LCM log");
    sub->add_option("LOG", a->log,
                    "run.lcmlog of a pfr run (or run.lcmlog.part of one that was killed: reported "
                    "as interrupted), or the run's directory")
        ->required();
    sub->add_option("--out", a->out, "output directory (default: the log's directory)");
    sub->add_option("--tolerance", a->tolerance_mil,
                    "the verdict's tolerance on the path error at waypoint advances, per axis, "
                    "mil (the thesis' 0.001 in); also the path error figure's guides")
        ->capture_default_str();
    sub->footer("Exit status: 0 the report was written (whatever the verdict); 1 an error; 2 bad "
                "input (options, a missing, truncated or foreign log).");
    return [a] {
        try {
            pfr::run::check_tolerance_mil(a->tolerance_mil);
        } catch (const std::invalid_argument &e) {
            throw pfr::cli::BadInput(e.what());
        }
        {
            std::error_code ec; // a run directory stands for its run.lcmlog
            if (std::filesystem::is_directory(a->log, ec)) {
                const auto dir = std::filesystem::path(a->log);
                // A run killed before it closed its log left only run.lcmlog.part.
                const bool whole = std::filesystem::exists(dir / "run.lcmlog", ec) ||
                                   !std::filesystem::exists(dir / "run.lcmlog.part", ec);
                a->log = (dir / (whole ? "run.lcmlog" : "run.lcmlog.part")).string();
            }
        }
        pfr::run::LogContents log;
        try {
            log = pfr::run::read_log(a->log);
        } catch (const pfr::run::LogError &e) {
            throw pfr::cli::BadInput(e.what());
        }
        if (log.trace.samples.empty()) {
            throw pfr::cli::BadInput(a->log + ": no ticks in the log (truncated?)");
        }
        std::string out = a->out;
        if (out.empty()) {
            const auto slash = a->log.rfind('/');
            out = slash == std::string::npos ? "." : a->log.substr(0, slash);
        }
        try {
            pfr::run::prepare_output_dir(out);
        } catch (const std::invalid_argument &e) {
            throw pfr::cli::BadInput(e.what());
        }
        pfr::run::RunMeta meta;
        meta.mode = log.info.mode;
        meta.outcome = log.final_state == "done" ? "done" : log.final_state;
        if (!log.complete) {
            meta.outcome = "interrupted";
            meta.message = "the log was never closed (" + a->log +
                           "): the run was killed or is still going; this is what it holds";
        }
        meta.tolerance_mil = a->tolerance_mil;
        const auto slash = a->log.rfind('/');
        const std::string log_dir =
            slash == std::string::npos ? std::string(".") : a->log.substr(0, slash);
        if (meta.mode == "pil") { // the bridge's counters, if pfr run left them beside the log
            meta.bridge = pfr::run::read_bridge_stats(log_dir + "/pil.json");
        }
        const auto summary = pfr::run::make_summary(log, meta);
        const auto files = pfr::run::render_report(log, summary, out, {}, log_dir);
        std::cout << "pfr report: " << files.size() << " files in " << out << ", verdict "
                  << summary["verdict"].value("result", std::string("?")) << " at "
                  << a->tolerance_mil << " mil\n";
        return pfr::cli::kOk;
    };
});
} // namespace
