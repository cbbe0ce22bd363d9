// Report rendering from a run log.
// SPDX-License-Identifier: MIT
#include "pfr/run/finish.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "pfr/report/render.hpp"

namespace pfr::run {

namespace {
std::string fmt(const nlohmann::json &v) {
    if (v.is_string()) {
        return v.get<std::string>();
    }
    if (v.is_number_float()) {
        char b[40];
        std::snprintf(b, sizeof(b), "%.6g", v.get<double>());
        return b;
    }
    if (v.is_array()) {
        std::string s = "[";
        for (size_t i = 0; i < v.size(); i++) {
            s += (i ? ", " : "") + fmt(v[i]);
        }
        return s + "]";
    }
    return v.dump();
}

// "%.*g" of a number, "?" for null (a summary value that could not be computed, e.g. NaN).
std::string num(const nlohmann::json &v, int digits) {
    if (!v.is_number()) {
        return "?";
    }
    char b[40];
    std::snprintf(b, sizeof(b), "%.*g", digits, v.get<double>());
    return b;
}

// index.html's opening: the verdict and the figures a person judges the run by, in mil.
void add_headline(pfr::report::Options &o, const nlohmann::json &summary) {
    const auto v = summary.value("verdict", nlohmann::json::object());
    o.verdict = v.value("result", std::string());
    o.verdict_reasons = v.value("reasons", std::vector<std::string>{});
    o.verdict_warnings = v.value("warnings", std::vector<std::string>{});
    auto &h = o.headline;
    h.emplace_back("tolerance", num(summary.value("tolerance_mil", nlohmann::json()), 3) +
                                    " mil per axis at waypoint advances (the thesis' goal: "
                                    "0.001 in = 1 mil)");
    const auto pe = summary.value("peak_path_error_mil", nlohmann::json::array());
    if (pe.size() == 3) {
        h.emplace_back("peak path error at advances (X, Y, Z)",
                       num(pe[0], 3) + ", " + num(pe[1], 3) + ", " + num(pe[2], 3) + " mil");
    }
    h.emplace_back(
        "distance to the desired path, every tick",
        "peak " + num(summary.value("peak_path_distance_mil", nlohmann::json()), 3) + " mil (t = " +
            num(summary.value("peak_path_distance_t_s", nlohmann::json()), 4) + " s), RMS " +
            num(summary.value("rms_path_distance_mil", nlohmann::json()), 3) + " mil");
    h.emplace_back("waypoints done", std::to_string(summary.value("waypoints_done", 0)) + " of " +
                                         std::to_string(summary.value("points", 0)) +
                                         (summary.value("every_waypoint_once_in_order", false)
                                              ? ", each once, in order"
                                              : ", not each once in order"));
    const double tc = summary.value("completion_time_s", -1.0);
    h.emplace_back("completion time", tc >= 0 ? num(tc, 5) + " s" : "not completed");
}

// Links to the run's raw files that exist in run_dir, relative to out_dir (the report may be
// rendered elsewhere: pfr report LOG --out DIR).
void add_files(pfr::report::Options &o, const std::string &run_dir, const std::string &out_dir) {
    namespace fs = std::filesystem;
    const std::pair<const char *, const char *> files[] = {
        {"run.lcmlog", "the LCM event log (lcm-logplayer; pfr report reads it)"},
        {"trace.csv", "every tick: reference, model, tip, velocity, volts, currents, joints"},
        {"summary.json", "the summary as the run wrote it"},
        {"plant.json", "the plant node's result and link counters"},
        {"pil.json", "pfr-pil's counters"}};
    std::error_code ec;
    const fs::path from = fs::weakly_canonical(fs::absolute(out_dir, ec), ec);
    for (const auto &[name, what] : files) {
        const fs::path p = fs::path(run_dir) / name;
        if (!fs::is_regular_file(p, ec)) {
            continue;
        }
        std::error_code rel_ec;
        fs::path href = fs::weakly_canonical(fs::absolute(p, rel_ec), rel_ec);
        if (!rel_ec && !from.empty()) {
            const fs::path rel = href.lexically_relative(from);
            if (!rel.empty()) {
                href = rel;
            }
        }
        o.files.emplace_back(std::string(name) + ": " + what, href.generic_string());
    }
}
} // namespace

Finished finish_run(const std::string &dir, const RunMeta &meta, bool report, const Links &links) {
    Finished f;
    f.log = read_log(dir + "/run.lcmlog");
    f.summary = make_summary(f.log, meta);
    write_trace_csv(dir + "/trace.csv", f.log.trace);
    write_file_atomic(dir + "/summary.json", f.summary.dump(2) + "\n");
    if (report) {
        render_report(f.log, f.summary, dir, links, dir);
    }
    return f;
}

std::vector<std::string> render_report(const LogContents &log, const nlohmann::json &summary,
                                       const std::string &out_dir, const Links &links,
                                       const std::string &run_dir) {
    pfr::report::Options o;
    o.links = links;
    o.title = log.info.path + " (" + log.info.mode + ")";
    const auto &cfg = summary.value("config", nlohmann::json::object());
    if (cfg.value("method", std::string()) == "position") {
        o.tolerance_rad = cfg.value("valmin_rad", 0.0); // the joints' goal
    }
    // The tip's guides are the verdict's tolerance, whatever the robot and method.
    o.tolerance_in = summary.value("tolerance_mil", kDefaultToleranceMil) * 1e-3;
    add_headline(o, summary);
    o.servo = pfr::report::servo_from_options_json(log.info.options_json); // switching curves
    add_files(o, run_dir.empty() ? out_dir : run_dir, out_dir);
    // Provenance first: which build ran it, when, where, how; the link's health.
    if (cfg.is_object() && cfg.contains("provenance") && cfg["provenance"].is_object()) {
        for (auto it = cfg["provenance"].begin(); it != cfg["provenance"].end(); ++it) {
            o.summary.emplace_back(it.key(), fmt(it.value()));
        }
    }
    for (const char *group : {"link", "mcu", "bridge"}) {
        const auto g = summary.value(group, nlohmann::json());
        if (!g.is_object()) {
            continue;
        }
        for (auto it = g.begin(); it != g.end(); ++it) {
            o.summary.emplace_back(std::string(group) + "." + it.key(), fmt(it.value()));
        }
    }
    // The path error is in the headline, in mil: not again here in inches.
    for (const char *k : {"mode", "path", "robot", "dynamics", "outcome", "points", "ticks",
                          "completion_time_s", "peak_joint_error_rad",
                          "every_waypoint_once_in_order", "real_time_factor", "command_hash"}) {
        // From the log alone (pfr report) the wall time is unknown: no real-time factor row.
        const bool unknown =
            std::string(k) == "real_time_factor" && summary.value("wall_time_s", 0.0) <= 0.0;
        if (summary.contains(k) && !unknown) {
            o.summary.emplace_back(k, fmt(summary[k]));
        }
    }
    if (cfg.is_object()) {
        for (auto it = cfg.begin(); it != cfg.end(); ++it) {
            if (it.key() == "firmware" || it.key() == "provenance") {
                continue; // firmware: the servo rows in Q16; provenance: above
            }
            if (it.value().is_object()) { // one row per key: a long JSON line runs off the page
                for (auto in = it.value().begin(); in != it.value().end(); ++in) {
                    o.summary.emplace_back("config." + it.key() + "." + in.key(), fmt(in.value()));
                }
            } else {
                o.summary.emplace_back("config." + it.key(), fmt(it.value()));
            }
        }
    }
    return pfr::report::render_all(log.trace, out_dir, o);
}

} // namespace pfr::run
