// `pfr report LOG --out DIR`: the figures, CSVs and index.html of a run, from its log alone.
// SPDX-License-Identifier: MIT
#include "command.hpp"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <vector>

#include "pfr/report/figures.hpp"
#include "pfr/run/eventlog.hpp"
#include "pfr/run/finish.hpp"
#include "pfr/run/outputs.hpp"

namespace {
struct Args {
    std::vector<std::string> logs;
    std::string out;
    double tolerance_mil = pfr::run::kDefaultToleranceMil;
};

// Reads one run's log: a run directory stands for its run.lcmlog (or, if the run was killed
// before closing it, run.lcmlog.part). `path` is updated to the file read. Bad input: BadInput.
pfr::run::LogContents read_one(std::string &path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        const auto dir = std::filesystem::path(path);
        const bool whole = std::filesystem::exists(dir / "run.lcmlog", ec) ||
                           !std::filesystem::exists(dir / "run.lcmlog.part", ec);
        path = (dir / (whole ? "run.lcmlog" : "run.lcmlog.part")).string();
    }
    pfr::run::LogContents log;
    try {
        log = pfr::run::read_log(path);
    } catch (const pfr::run::LogError &e) {
        throw pfr::cli::BadInput(e.what());
    }
    if (log.trace.samples.empty()) {
        throw pfr::cli::BadInput(path + ": no ticks in the log (truncated?)");
    }
    // One pass for the summary's path distance and the path error figure.
    log.trace.path_distance_in = pfr::report::tip_path_distances(log.trace);
    if (log.skipped_events > 0) { // a damaged log: say what the report leaves out
        std::cerr << "pfr report: warning: " << log.skipped_events
                  << " damaged event(s) skipped (the first: " << log.first_skipped << ")\n";
    }
    return log;
}

std::string dir_of(const std::string &log) {
    const auto slash = log.rfind('/');
    return slash == std::string::npos ? std::string(".") : log.substr(0, slash);
}

// The summary pfr run would have written, from the log alone.
nlohmann::json summary_of(const pfr::run::LogContents &log, const std::string &path,
                          double tolerance_mil) {
    pfr::run::RunMeta meta;
    meta.mode = log.info.mode;
    meta.outcome = log.final_state == "done" ? "done" : log.final_state;
    if (log.have_end) { // the run's own word (since run_info_t version 3)
        meta.outcome = log.end.outcome;
        meta.message = log.end.message;
    }
    meta.tolerance_mil = tolerance_mil;
    if (!log.complete) {
        meta.outcome = "interrupted";
        meta.message = "the log was never closed (" + path +
                       "): the run was killed or is still going; this is what it holds";
    }
    if (meta.mode == "pil") { // the bridge's counters, if pfr run left them beside the log
        meta.bridge = pfr::run::read_bridge_stats(dir_of(path) + "/pil.json");
    }
    return pfr::run::make_summary(log, meta);
}

int compare(const Args &a, const std::vector<pfr::run::LogContents> &logs,
            const std::vector<std::string> &paths) {
    const std::string out = a.out.empty() ? "out/compare" : a.out;
    try {
        pfr::run::prepare_output_dir(out);
    } catch (const std::invalid_argument &e) {
        throw pfr::cli::BadInput(e.what());
    }
    std::vector<nlohmann::json> summaries;
    std::vector<std::string> labels, dirs;
    for (std::size_t i = 0; i < logs.size(); i++) {
        summaries.push_back(summary_of(logs[i], paths[i], a.tolerance_mil));
        dirs.push_back(dir_of(paths[i]));
        // The run's directory and mode: "sil-circle (sil)"; numbered if two would look alike.
        std::string label =
            std::filesystem::path(dirs.back()).filename().string() + " (" + logs[i].info.mode + ")";
        if (std::find(labels.begin(), labels.end(), label) != labels.end()) {
            label += " #" + std::to_string(i + 1);
        }
        labels.push_back(label);
    }
    const auto files =
        pfr::run::render_comparison(logs, summaries, labels, dirs, out, a.tolerance_mil);
    std::cout << "pfr report: " << logs.size() << " runs compared, " << files.size() << " files in "
              << out << "\n";
    return pfr::cli::kOk;
}

const bool registered = pfr::cli::add_command("report", [](CLI::App &app) {
    auto a = std::make_shared<Args>();
    auto *sub = app.add_subcommand(
        "report", "Render a run's report (PNG figures, CSV of the plotted series, index.html "
                  "with the run's summary) from its LCM log");
    sub->add_option("LOG", a->logs,
                    "run.lcmlog of a pfr run (or run.lcmlog.part of one that was killed: reported "
                    "as interrupted), or the run's directory; two or more: the runs compared on "
                    "one page (overlaid tip paths and distances, a table of their summaries)")
        ->required();
    sub->add_option("--out", a->out,
                    "output directory (default: the log's directory; comparing runs: "
                    "out/compare)");
    sub->add_option("--tolerance", a->tolerance_mil,
                    "the verdict's tolerance on the path error at waypoint advances, per axis, "
                    "mil (the thesis' 0.001 in); also the path error figure's guides")
        ->capture_default_str();
    sub->footer("Exit status: 0 the report was written (whatever the verdict); 1 an error; 2 bad "
                "input (options, a missing, truncated or foreign log).");
    return [a]() -> int {
        try {
            pfr::run::check_tolerance_mil(a->tolerance_mil);
        } catch (const std::invalid_argument &e) {
            throw pfr::cli::BadInput(e.what());
        }
        std::vector<pfr::run::LogContents> logs;
        std::vector<std::string> paths;
        for (const auto &given : a->logs) {
            std::string path = given;
            logs.push_back(read_one(path));
            paths.push_back(path);
        }
        if (logs.size() > 1) {
            return compare(*a, logs, paths);
        }
        const pfr::run::LogContents &log = logs[0];
        const std::string log_dir = dir_of(paths[0]);
        const std::string out = a->out.empty() ? log_dir : a->out;
        try {
            pfr::run::prepare_output_dir(out);
        } catch (const std::invalid_argument &e) {
            throw pfr::cli::BadInput(e.what());
        }
        const auto summary = summary_of(log, paths[0], a->tolerance_mil);
        const auto files = pfr::run::render_report(log, summary, out, {}, log_dir);
        std::cout << "pfr report: " << files.size() << " files in " << out << ", verdict "
                  << summary["verdict"].value("result", std::string("?")) << " at "
                  << a->tolerance_mil << " mil\n";
        return pfr::cli::kOk;
    };
});
} // namespace
