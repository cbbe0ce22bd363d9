// Report rendering from a run log.
// SPDX-License-Identifier: MIT
#include "pfr/run/finish.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "pfr/report/compare.hpp"
#include "pfr/report/figures.hpp"
#include "pfr/report/render.hpp"
#include "pfr/run/sil.hpp"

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

// "a, b, c" of a summary's per-joint array of three ("?" for a null).
std::string joints3(const nlohmann::json &a, int digits) {
    return num(a[0], digits) + ", " + num(a[1], digits) + ", " + num(a[2], digits);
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
    h.emplace_back("completion time", tc >= 0 ? num(tc, 5) + " s"
                                      : summary.contains("log_gap_ticks")
                                          ? "not in the log (it misses ticks)"
                                          : "not completed");
    // The drive per joint (summary.json's copper_loss_j, peak_current_a, drive_sign_changes*):
    // what a servo profile costs besides its path error.
    const auto cl = summary.value("copper_loss_j", nlohmann::json());
    if (cl.is_array() && cl.size() == 3) {
        const bool known = cl[0].is_number() || cl[1].is_number() || cl[2].is_number();
        h.emplace_back("copper loss, I^2 R over every tick (joints 1, 2, 3)",
                       known ? joints3(cl, 6) + " J"
                             : "unknown (the log records no motor resistance)");
    }
    const auto pc = summary.value("peak_current_a", nlohmann::json());
    if (pc.is_array() && pc.size() == 3) {
        h.emplace_back("peak |current| (joints 1, 2, 3)", joints3(pc, 4) + " A");
    }
    const auto sc = summary.value("drive_sign_changes", nlohmann::json());
    const auto scs = summary.value("drive_sign_changes_per_s", nlohmann::json());
    if (sc.is_array() && sc.size() == 3 && scs.is_array() && scs.size() == 3) {
        h.emplace_back("drive voltage sign changes (joints 1, 2, 3)",
                       joints3(sc, 10) + " (" + joints3(scs, 4) + " per s of simulated time)");
    }
    const auto rv = summary.value("drive_reversals", nlohmann::json());
    const auto rvs = summary.value("drive_reversals_per_s", nlohmann::json());
    if (rv.is_array() && rv.size() == 3 && rvs.is_array() && rvs.size() == 3) {
        h.emplace_back("drive reversals through +-1 % VSAT, chatter (joints 1, 2, 3)",
                       joints3(rv, 10) + " (" + joints3(rvs, 4) + " per s of simulated time)");
    }
}

// Links to the run's raw files that exist in run_dir, relative to out_dir (the report may be
// rendered elsewhere: pfr report LOG --out DIR).
void add_files(pfr::report::Options &o, const std::string &run_dir, const std::string &out_dir) {
    namespace fs = std::filesystem;
    const std::pair<const char *, const char *> files[] = {
        {"run.lcmlog", "the LCM event log (lcm-logplayer; pfr report reads it)"},
        {"trace.csv", "the ticks (every tick with --trace full): reference, model, tip, velocity, "
                      "volts, currents, joints"},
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

RunMeta run_sil_logged(const RunArgs &a, RunSpec spec, const std::string &dir) {
    EventLogWriter log(dir + "/run.lcmlog");
    spec.options.keep_trace = false; // the outputs are made from the log
    Session session(spec);
    log_run(session, log, a, "sil");
    const RunResult r = run_sil(session);
    log.close();
    RunMeta meta;
    meta.mode = "sil";
    meta.outcome = to_string(r.outcome);
    meta.message = r.message;
    meta.wall_time_s = r.wall_time_s;
    meta.plant_hash = r.command_hash;
    return meta;
}

FinishOptions finish_options(const RunArgs &a, bool report) {
    FinishOptions o;
    o.report = report;
    o.trace = a.trace;
    o.keep_log = a.log != "none";
    return o;
}

Finished finish_run(const std::string &dir, const RunMeta &meta, const FinishOptions &o) {
    Finished f;
    const std::string log = dir + "/run.lcmlog";
    f.log = read_log(log);
    if (!o.keep_log) {
        std::remove(log.c_str()); // --log none: read, then gone (the report links no log)
    }
    // One pass for the summary's path distance and the path error figure.
    f.log.trace.path_distance_in = pfr::report::tip_path_distances(f.log.trace);
    f.summary = make_summary(f.log, meta);
    if (o.trace != "none") {
        write_trace_csv(dir + "/trace.csv", f.log.trace, o.trace == "full" ? 0 : kTraceCsvRows);
    }
    write_file_atomic(dir + "/summary.json", f.summary.dump(2) + "\n");
    if (o.report) {
        render_report(f.log, f.summary, dir, o.links, dir);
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
            if (it.key() == "firmware" || it.key() == "provenance" || it.key() == "replay") {
                // firmware: the servo rows in Q16; provenance: above; replay: the robot file's
                // whole text, for a reader of a commands log (robot_file and robot_set name it)
                continue;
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

std::vector<std::string> render_comparison(const std::vector<LogContents> &logs,
                                           const std::vector<nlohmann::json> &summaries,
                                           const std::vector<std::string> &labels,
                                           const std::vector<std::string> &run_dirs,
                                           const std::string &out_dir, double tolerance_mil) {
    namespace rp = pfr::report;
    namespace fs = std::filesystem;
    std::vector<rp::ComparedRun> runs;
    for (std::size_t i = 0; i < logs.size(); i++) {
        runs.push_back({&logs[i].trace, labels.at(i)});
    }
    rp::Options o;
    o.tolerance_in = tolerance_mil * 1e-3;
    std::vector<std::pair<std::string, rp::Figure>> figs;
    figs.emplace_back("compare_distance", rp::compare_distance_figure(runs, o));
    figs.emplace_back("compare_plane_xy", rp::compare_plane_figure(runs, rp::Plane::xy, o));
    figs.emplace_back("compare_plane_xz", rp::compare_plane_figure(runs, rp::Plane::xz, o));
    figs.emplace_back("compare_plane_yz", rp::compare_plane_figure(runs, rp::Plane::yz, o));
    std::vector<std::string> written;
    for (auto &[stem, fig] : figs) {
        const auto png = rp::encode_png(fig.render(), o.png_compression);
        rp::write_file_atomic(out_dir + "/" + stem + ".png", png.data(), png.size());
        rp::write_file_atomic(out_dir + "/" + stem + ".csv", fig.csv());
        written.push_back(stem + ".png");
        written.push_back(stem + ".csv");
    }
    std::ostringstream h;
    std::string title = "pfr report: ";
    for (std::size_t i = 0; i < labels.size(); i++) {
        title += (i ? " vs " : "") + labels[i];
    }
    h << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>" << rp::html_escape(title)
      << "</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
         "td,th{border:1px solid #ccc;padding:2px 8px;text-align:right}td.l{text-align:left}"
         "td.fail{color:#b00;font-weight:bold}td.pass{color:#070;font-weight:bold}"
         "img{max-width:100%}</style></head><body>\n<h1>"
      << rp::html_escape(title) << "</h1>\n<table><tr><th>run</th><th>mode</th><th>verdict</th>"
      << "<th>outcome</th><th>peak at advances X, Y, Z (mil)</th><th>distance peak / RMS (mil)"
      << "</th><th>completion (s)</th><th>ticks</th><th>copper loss per joint (J)</th>"
      << "<th>peak |current| per joint (A)</th><th>drive sign changes per joint (1/s)</th>"
      << "<th>command hash</th><th>report</th></tr>\n";
    for (std::size_t i = 0; i < summaries.size(); i++) {
        const auto &sm = summaries[i];
        const std::string verdict = sm["verdict"].value("result", std::string("?"));
        const auto pe = sm.value("peak_path_error_mil", nlohmann::json::array());
        // A summary from before the drive metrics (or without R: copper loss) shows "?".
        auto per_joint = [&sm](const char *key, int digits) {
            const auto a = sm.value(key, nlohmann::json());
            return a.is_array() && a.size() == 3 ? joints3(a, digits) : std::string("?");
        };
        std::string peaks;
        for (std::size_t a = 0; a < pe.size(); a++) {
            peaks += (a ? ", " : "") + num(pe[a], 3);
        }
        std::string report = "-";
        std::error_code ec;
        const fs::path own = fs::path(run_dirs.at(i)) / "index.html";
        if (fs::is_regular_file(own, ec)) {
            const fs::path rel = fs::weakly_canonical(fs::absolute(own, ec), ec)
                                     .lexically_relative(fs::weakly_canonical(out_dir, ec));
            report = "<a href=\"" + rp::html_escape(rel.generic_string()) + "\">report</a>";
        }
        h << "<tr><td class=\"l\">" << rp::html_escape(labels[i]) << "</td><td>"
          << rp::html_escape(sm.value("mode", std::string("?"))) << "</td><td class=\""
          << (verdict == "pass" ? "pass" : "fail") << "\">" << rp::html_escape(verdict)
          << "</td><td>" << rp::html_escape(sm.value("outcome", std::string("?"))) << "</td><td>"
          << peaks << "</td><td>" << num(sm.value("peak_path_distance_mil", nlohmann::json()), 3)
          << " / " << num(sm.value("rms_path_distance_mil", nlohmann::json()), 3) << "</td><td>"
          << num(sm.value("completion_time_s", nlohmann::json()), 5) << "</td><td>"
          << sm.value("ticks", 0) << "</td><td>" << per_joint("copper_loss_j", 6) << "</td><td>"
          << per_joint("peak_current_a", 4) << "</td><td>"
          << per_joint("drive_sign_changes_per_s", 4) << "</td><td class=\"l\">"
          << rp::html_escape(sm.value("command_hash", std::string())) << "</td><td>" << report
          << "</td></tr>\n";
    }
    h << "</table>\n<p>Verdicts at " << num(nlohmann::json(tolerance_mil), 3)
      << " mil per axis at waypoint advances.</p>\n";
    for (const auto &[stem, fig] : figs) {
        h << "<p><img src=\"" << stem << ".png\" alt=\"" << stem << "\"> <a href=\"" << stem
          << ".csv\">" << stem << ".csv</a></p>\n";
    }
    h << "</body></html>\n";
    rp::write_file_atomic(out_dir + "/index.html", h.str());
    written.push_back("index.html");
    return written;
}

} // namespace pfr::run
