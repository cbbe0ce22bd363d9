// Turning a run log into what a person reads: summary.json, trace.csv and the report (PNG + HTML).
// SPDX-License-Identifier: MIT
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "pfr/run/args.hpp"
#include "pfr/run/outputs.hpp"

namespace pfr::run {

// Everything a run leaves besides its log, from DIR/run.lcmlog: DIR/trace.csv, DIR/summary.json
// and, if `report`, the figures and index.html. Returns the log and the summary.
struct Finished {
    LogContents log;
    nlohmann::json summary;
};
// `links`: (text, href) pairs listed in index.html ("See also"), e.g. a related run's report.
using Links = std::vector<std::pair<std::string, std::string>>;
struct FinishOptions {
    bool report = true;              // the figures and index.html
    std::string trace = "decimated"; // trace.csv: decimated, full or none (RunArgs::trace)
    bool keep_log = true;            // false (--log none): DIR/run.lcmlog removed once read
    Links links;
};
Finished finish_run(const std::string &dir, const RunMeta &meta, const FinishOptions &o);
// The options of `pfr run` that finish_run takes (--trace, --log none).
FinishOptions finish_options(const RunArgs &a, bool report);
// A SIL run of `spec` as `pfr run --mode sil` makes it: its messages logged to DIR/run.lcmlog at
// a's --log level (log_run), no trace kept in memory (finish_run makes the outputs from the log).
// Returns what finish_run takes of the run (mode sil, outcome, message, wall time, hash).
RunMeta run_sil_logged(const RunArgs &a, RunSpec spec, const std::string &dir);

// Renders the figures, CSVs and index.html of a run log into out_dir: the verdict and headline
// figures of `summary` first, the tip's tolerance guides at summary's tolerance_mil, links to the
// raw files found in run_dir (the log's directory; empty: out_dir). Throws LogError for a bad
// log (missing, empty, truncated, foreign) and std::runtime_error for an unwritable out_dir.
// Returns the files written.
std::vector<std::string> render_report(const LogContents &log, const nlohmann::json &summary,
                                       const std::string &out_dir, const Links &links = {},
                                       const std::string &run_dir = "");

// `pfr report A B ...`: several runs on one page in out_dir: compare_plane_{xy,xz,yz}.png and
// compare_distance.png (each with its CSV; pfr::report::compare_*_figure) and index.html with a
// table of their summaries (verdict, errors in mil, completion, ticks, command hash) linking each
// run's own report when its directory has one. labels[i] names run i; run_dirs[i] is where its
// log is. Returns the files written; throws std::runtime_error for an unwritable out_dir.
std::vector<std::string> render_comparison(const std::vector<LogContents> &logs,
                                           const std::vector<nlohmann::json> &summaries,
                                           const std::vector<std::string> &labels,
                                           const std::vector<std::string> &run_dirs,
                                           const std::string &out_dir, double tolerance_mil);

} // namespace pfr::run
