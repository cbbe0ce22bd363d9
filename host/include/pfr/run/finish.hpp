// Turning a run log into what a person reads: summary.json, trace.csv and the report (PNG + HTML).
// SPDX-License-Identifier: MIT
#pragma once

#include <nlohmann/json.hpp>
#include <string>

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
Finished finish_run(const std::string &dir, const RunMeta &meta, bool report,
                    const Links &links = {});

// Renders the figures, CSVs and index.html of a run log into out_dir: the verdict and headline
// figures of `summary` first, the tip's tolerance guides at summary's tolerance_mil, links to the
// raw files found in run_dir (the log's directory; empty: out_dir). Throws LogError for a bad
// log (missing, empty, truncated, foreign) and std::runtime_error for an unwritable out_dir.
// Returns the files written.
std::vector<std::string> render_report(const LogContents &log, const nlohmann::json &summary,
                                       const std::string &out_dir, const Links &links = {},
                                       const std::string &run_dir = "");

} // namespace pfr::run
