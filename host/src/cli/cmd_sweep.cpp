// `pfr sweep`: the thesis' experiment grids (Ch. VI: input interval, VALMIN, VMII; Ch. IV: Table
// 4.2) and any grid of run options, through SIL in parallel, into a table, sweep.json/.csv, a
// figure and index.html; shards of a grid and their merge for many machines.
// SPDX-License-Identifier: MIT
#include "command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "pfr/report/plot.hpp"
#include "pfr/report/render.hpp"
#include "pfr/run/args.hpp"
#include "pfr/run/outputs.hpp"
#include "pfr/run/sweep.hpp"

namespace {
using pfr::cli::BadInput;
using pfr::run::SweepAxis;
using pfr::run::SweepGrid;
using pfr::run::SweepRow;

std::vector<std::string> split_list(const std::string &text, const std::string &option) {
    std::vector<std::string> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        if (item.empty()) {
            throw BadInput(option + ": an empty value in \"" + text + "\"");
        }
        v.push_back(item);
    }
    if (v.empty() || text.back() == ',') {
        throw BadInput(option + ": no values in \"" + text + "\"");
    }
    return v;
}

std::vector<double> numbers(const std::vector<std::string> &v, const std::string &option) {
    std::vector<double> out;
    for (const auto &s : v) {
        std::size_t pos = 0;
        double x = NAN;
        try {
            x = std::stod(s, &pos);
        } catch (const std::exception &) {
            pos = 0;
        }
        if (pos != s.size() || !std::isfinite(x) || x <= 0) {
            throw BadInput(option + ": \"" + s + "\" is not a positive number");
        }
        out.push_back(x);
    }
    return out;
}

// What every sweep takes: where it writes, how it runs, how much it says.
struct Common {
    unsigned jobs = 0;
    std::string out;
    std::string shard = "1/1";
    bool json = false;
    bool quiet = false;
    std::string robot = "cartesian";
    std::string servo; // --servo: every run's servo profile (empty: the robot file's)
    double tolerance_mil = pfr::run::kDefaultToleranceMil;
    bool run_reports = false;
    // The options every run of the sweep shares after the path: --robot, and --servo if given.
    std::vector<std::string> robot_args() const {
        std::vector<std::string> v = {"--robot", robot};
        if (!servo.empty()) {
            v.insert(v.end(), {"--servo", servo});
        }
        return v;
    }
};

// `runs`: the sweep is of `pfr run`s (not Table 4.2's steps): robot, verdict, per-run reports.
void add_common(CLI::App *sub, Common &c, const std::string &default_out, bool runs = true) {
    c.out = default_out;
    sub->footer("Exit status: 0 the sweep ran (a run that failed is a row with its outcome); 2 "
                "bad input (options, grid, shard, OUT not writable).");
    sub->add_option("--jobs", c.jobs, "runs in parallel (0: one per core)")->capture_default_str();
    sub->add_option("--out", c.out, "output directory: sweep.json, sweep.csv, PNG, index.html")
        ->capture_default_str();
    sub->add_option("--shard", c.shard,
                    "K/N: run only the K-th of N slices of the grid (merge them with `pfr sweep "
                    "merge`)")
        ->capture_default_str();
    sub->add_flag("--json", c.json, "print sweep.json on stdout instead of the table");
    sub->add_flag("-q,--quiet", c.quiet, "no progress on stderr");
    if (!runs) {
        return;
    }
    sub->add_option("--robot", c.robot, "robot: a shipped name or a robot TOML file")
        ->capture_default_str();
    sub->add_option(
           "--servo", c.servo,
           "every run's servo profile: thesis or ptos (default: the robot file's; `pfr sweep grid "
           "--set servo=thesis,ptos` sweeps it)")
        ->check(CLI::IsMember({"thesis", "ptos"}));
    sub->add_option("--tolerance", c.tolerance_mil,
                    "each run's verdict: tolerance on the path error at advances, mil")
        ->capture_default_str();
    sub->add_flag("--run-reports", c.run_reports,
                  "also write each run's own outputs and report (log, trace.csv, summary.json, "
                  "figures) into OUT/runs/NNNN, linked from index.html (slower: a report per run)");
}

void write_text(const std::string &path, const std::string &text) {
    pfr::run::write_file_atomic(path, text);
}

std::string fixed(double v, const char *format) {
    if (!std::isfinite(v)) {
        return "-";
    }
    char t[32];
    std::snprintf(t, sizeof t, format, v);
    return t;
}

// index.html: the figures, then the table of runs, each with its own report (--run-reports) and
// the command that reproduces it.
void write_index(const std::string &dir, const std::string &title, const SweepGrid &g,
                 const std::vector<SweepRow> &rows, const std::vector<std::string> &pngs) {
    namespace rp = pfr::report;
    const bool steps = g.kind == "steps";
    std::ostringstream h;
    h << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>" << rp::html_escape(title)
      << "</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
         "td,th{border:1px solid #ccc;padding:2px 8px;text-align:right}td.l{text-align:left;"
         "font-family:monospace;font-size:80%}td.fail{color:#b00;font-weight:bold}"
         "img{max-width:100%}</style></head><body>\n<h1>"
      << rp::html_escape(title) << "</h1>\n<p>" << rows.size()
      << (steps ? " single-axis steps (SIL)" : " SIL runs") << ". Files: <a href=\"sweep.json\">"
      << "sweep.json</a>, <a href=\"sweep.csv\">sweep.csv</a>.";
    if (!steps) {
        h << " Verdict at " << fixed(g.tolerance_mil, "%g") << " mil per axis at advances.";
    }
    h << " Each row's command reproduces that run with its own report.</p>\n";
    for (const auto &p : pngs) {
        h << "<p><img src=\"" << p << "\" alt=\"" << p << "\"></p>\n";
    }
    h << "<table><tr><th>#</th>";
    for (const auto &a : g.axes) {
        h << "<th>" << rp::html_escape(a.key) << "</th>";
    }
    if (steps) {
        h << "<th>outcome</th><th>ours, ms</th><th>thesis, ms</th><th>deviation, %</th>";
    } else {
        h << "<th>outcome</th><th>verdict</th><th>completion, s</th><th>peak X, mil</th><th>"
             "peak Y, mil</th><th>peak Z, mil</th><th>distance peak, mil</th><th>report</th>";
    }
    h << "<th>command</th></tr>\n";
    for (const auto &r : rows) {
        h << "<tr><td>" << r.index << "</td>";
        for (const auto &v : g.values_of(r.index)) {
            h << "<td>" << rp::html_escape(v) << "</td>";
        }
        h << "<td" << (r.outcome == "done" ? "" : " class=\"fail\"") << ">"
          << rp::html_escape(r.outcome) << "</td>";
        if (steps) {
            h << "<td>" << fixed(r.completion_time_s * 1e3, "%.2f") << "</td><td>"
              << fixed(r.thesis_s * 1e3, "%.2f") << "</td><td>"
              << fixed(100.0 * (r.completion_time_s - r.thesis_s) / r.thesis_s, "%+.1f") << "</td>";
        } else {
            h << "<td" << (r.verdict == "pass" ? "" : " class=\"fail\"") << ">"
              << rp::html_escape(r.verdict.empty() ? "-" : r.verdict) << "</td><td>"
              << fixed(r.completion_time_s, "%.4f") << "</td>";
            for (std::size_t a = 0; a < 3; a++) {
                h << "<td>" << fixed(r.peak_path_error_in[a] * 1e3, "%.3f") << "</td>";
            }
            h << "<td>" << fixed(r.peak_path_distance_in * 1e3, "%.3f") << "</td><td>";
            if (!r.report.empty()) {
                h << "<a href=\"" << rp::html_escape(r.report) << "\">report</a>";
            } else {
                h << "-";
            }
            h << "</td>";
        }
        h << "<td class=\"l\">" << rp::html_escape(pfr::run::shell_join(g.command_of(r.index)))
          << "</td></tr>\n";
    }
    h << "</table></body></html>\n";
    write_text(dir + "/index.html", h.str());
}

// Peak error per axis (log10 of mil) against a numeric axis, one line per series; `hline_mil` >
// 0 draws that level, `diag` the line y = x * diag (e.g. VALMIN/2).
struct PlotSeries {
    std::string label;
    std::vector<double> x, y_mil;
    pfr::report::Style style;
};
// `ylabel` empty: the peak path error, drawn as log10(mil); else y as given, linear.
void plot_log_errors(const std::string &file, const std::string &title, const std::string &xlabel,
                     const std::vector<PlotSeries> &series, double hline_mil,
                     const std::string &hline_label, const std::string &ylabel = "") {
    namespace rp = pfr::report;
    const bool log_y = ylabel.empty();
    rp::Figure fig;
    fig.set_title(title);
    auto &ax = fig.add_axes();
    ax.set_xlabel(xlabel);
    ax.set_ylabel(log_y ? "peak path error at advances, log10(mil)" : ylabel);
    ax.set_grid(true);
    for (const auto &s : series) {
        std::vector<double> x, y;
        for (std::size_t i = 0; i < s.x.size(); i++) {
            if (std::isfinite(s.y_mil[i]) && (!log_y || s.y_mil[i] > 0)) {
                x.push_back(s.x[i]);
                y.push_back(log_y ? std::log10(s.y_mil[i]) : s.y_mil[i]);
            }
        }
        ax.plot(x, y, s.style, s.label);
    }
    if (hline_mil > 0) {
        ax.hline(log_y ? std::log10(hline_mil) : hline_mil,
                 {rp::kMuted, true, 2.0, rp::Dash::dashed}, hline_label);
    }
    ax.set_legend(rp::LegendLoc::best);
    const auto png = pfr::report::encode_png(fig.render(), pfr::report::Options{}.png_compression);
    pfr::report::write_file_atomic(file, png.data(), png.size()); // whole or absent, as a run's
    write_text(file.substr(0, file.size() - 4) + ".csv", fig.csv());
}

// ---- interval: Figures 6.6-6.8 (circle), 6.14-6.18 (helices) --------------------------------

const std::vector<std::string> kThesisIntervals = {"0.020", "0.015", "0.010", "0.008",
                                                   "0.007", "0.006", "0.005", "0.004",
                                                   "0.003", "0.002", "0.001"};

std::size_t axis_at(const SweepGrid &g, const std::string &key) {
    for (std::size_t i = 0; i < g.axes.size(); i++) {
        if (g.axes[i].key == key) {
            return i;
        }
    }
    throw BadInput("sweep.json: a " + g.kind + " grid without the axis " + key);
}

// The interval study's table, figure and page from its grid and rows.
void interval_outputs(const SweepGrid &g, const std::vector<SweepRow> &rows, const std::string &out,
                      bool print) {
    namespace rp = pfr::report;
    const std::size_t ke = axis_at(g, "excitation");
    const std::size_t ki = axis_at(g, "interval");
    if (print) {
        std::printf("%-5s %9s %6s %12s %11s %6s %9s %9s %9s %9s %-7s %s\n", "exc", "interval",
                    "points", "completion_s", "points*T_s", "ratio", "X_mil", "Y_mil", "Z_mil",
                    "dist_mil", "verdict", "outcome");
    }
    std::map<std::string, std::array<PlotSeries, 3>> by_exc;
    for (const auto &r : rows) {
        const auto v = g.values_of(r.index);
        const double t = std::stod(v[ki]);
        const double law = static_cast<double>(r.points) * t;
        if (print) {
            std::printf("%-5s %9s %6zu %12.4f %11.4f %6.3f %9.3f %9.3f %9.3f %9.3f %-7s %s\n",
                        v[ke].c_str(), v[ki].c_str(), r.points, r.completion_time_s, law,
                        r.completion_time_s > 0 ? r.completion_time_s / law : 0.0,
                        r.peak_path_error_in[0] * 1e3, r.peak_path_error_in[1] * 1e3,
                        r.peak_path_error_in[2] * 1e3, r.peak_path_distance_in * 1e3,
                        r.verdict.c_str(), r.outcome.c_str());
        }
        auto &ser = by_exc[v[ke]];
        for (std::size_t a = 0; a < 3; a++) {
            ser[a].x.push_back(t * 1e3);
            ser[a].y_mil.push_back(r.peak_path_error_in[a] * 1e3);
        }
    }
    std::vector<PlotSeries> all;
    for (auto &[exc, ser] : by_exc) {
        for (std::size_t a = 0; a < 3; a++) {
            ser[a].label = std::string(1, static_cast<char>('X' + a)) + " " + exc;
            ser[a].style.color = rp::axis_color(a);
            ser[a].style.width = 3.0;
            ser[a].style.dash = exc == "ramp" ? rp::Dash::dashed : rp::Dash::solid;
            ser[a].style.marker = exc == "ramp" ? rp::Marker::square : rp::Marker::circle;
            all.push_back(ser[a]);
        }
    }
    const std::string path = g.base.empty() ? "?" : g.base[0];
    plot_log_errors(out + "/interval.png",
                    path + ", velocity method: peak error vs interval (cf. Fig. 6.8)",
                    "input interval T, ms", all, 1.0, "1 mil (the thesis' accuracy)");
    write_index(out, "pfr sweep interval: " + path, g, rows, {"interval.png"});
}

// ---- valmin: Section VI.E -------------------------------------------------------------------

void valmin_outputs(const SweepGrid &g, const std::vector<SweepRow> &rows, const std::string &out,
                    bool print) {
    namespace rp = pfr::report;
    const std::size_t kp = axis_at(g, "path");
    const std::size_t kv = axis_at(g, "valmin");
    if (print) {
        std::printf("%-10s %9s %6s %9s %9s %9s %9s %9s %-7s %s\n", "path", "valmin", "points",
                    "X_mil", "Y_mil", "Z_mil", "dist_mil", "time_s", "verdict", "outcome");
    }
    std::map<std::string, std::array<PlotSeries, 3>> by_path;
    for (const auto &row : rows) {
        const auto v = g.values_of(row.index);
        if (print) {
            std::printf("%-10s %9s %6zu %9.3f %9.3f %9.3f %9.3f %9.4f %-7s %s\n", v[kp].c_str(),
                        v[kv].c_str(), row.points, row.peak_path_error_in[0] * 1e3,
                        row.peak_path_error_in[1] * 1e3, row.peak_path_error_in[2] * 1e3,
                        row.peak_path_distance_in * 1e3, row.completion_time_s, row.verdict.c_str(),
                        row.outcome == "done" ? "done" : ("FAILED: " + row.outcome).c_str());
        }
        if (row.outcome != "done") {
            continue; // not drawn: it did not finish (the table says so)
        }
        auto &ser = by_path[v[kp]];
        for (std::size_t a = 0; a < 3; a++) {
            ser[a].x.push_back(std::stod(v[kv]) * 1e3);
            ser[a].y_mil.push_back(row.peak_path_error_in[a] * 1e3);
        }
    }
    std::vector<PlotSeries> all;
    std::size_t pi = 0;
    const rp::Marker marks[] = {rp::Marker::circle, rp::Marker::square, rp::Marker::triangle,
                                rp::Marker::diamond};
    for (auto &[p, ser] : by_path) {
        for (std::size_t a = 0; a < 3; a++) {
            ser[a].label = std::string(1, static_cast<char>('X' + a)) + " " + p;
            ser[a].style.color = rp::axis_color(a);
            ser[a].style.dash = pi % 2 ? rp::Dash::dashed : rp::Dash::solid;
            ser[a].style.marker = marks[pi % 4];
            all.push_back(ser[a]);
        }
        pi++;
    }
    PlotSeries half;
    half.label = "VALMIN / 2";
    half.style = {rp::okabe_ito::black, true, 2.5, rp::Dash::dotted};
    for (const auto &v : g.axes[kv].values) {
        half.x.push_back(std::stod(v) * 1e3);
        half.y_mil.push_back(std::stod(v) * 1e3 / 2.0);
    }
    all.push_back(half);
    std::string points = "all points";
    for (std::size_t i = 0; i + 1 < g.base.size(); i++) {
        if (g.base[i] == "--points") {
            points = g.base[i + 1] + " points";
        }
    }
    plot_log_errors(out + "/valmin.png",
                    "Position method, " + points + ": peak error vs VALMIN (Section VI.E)",
                    "VALMIN, mrad (= mil on the cartesian robot)", all, 0.0, "");
    write_index(out, "pfr sweep valmin", g, rows, {"valmin.png"});
}

// ---- steps: Table 4.2 -----------------------------------------------------------------------

void steps_outputs(const SweepGrid &g, const std::vector<SweepRow> &rows, const std::string &out,
                   bool print) {
    namespace rp = pfr::report;
    if (print) {
        std::printf("%-9s %6s %4s %6s %9s %9s %8s %9s %7s %9s %7s\n", "program", "size", "axis",
                    "servo", "ours_ms", "thesis_ms", "dev_%", "bound_ms", "t/bound", "settle_ms",
                    "s/bound");
    }
    std::vector<double> dev1;
    std::map<std::string, std::array<PlotSeries, 6>> by_prog; // ours x, y, z, thesis x, y, z
    for (const auto &r : rows) {
        const auto v = g.values_of(r.index);
        const auto colon = v[0].find(':');
        const std::string program = v[0].substr(0, colon);
        const double size = std::stod(v[0].substr(colon + 1));
        const double dev = 100.0 * (r.completion_time_s - r.thesis_s) / r.thesis_s;
        if (print) {
            std::printf("%-9s %6.3f %4s %6s %9.2f %9.2f %+8.1f %9.3f %7.3f %9.2f %7.3f%s\n",
                        program.c_str(), size, v[1].c_str(), v.size() > 2 ? v[2].c_str() : "thesis",
                        r.completion_time_s * 1e3, r.thesis_s * 1e3, dev, r.bound_s * 1e3,
                        r.completion_time_s / r.bound_s, r.settle_s * 1e3, r.settle_s / r.bound_s,
                        r.outcome == "done" ? "" : ("  " + r.outcome).c_str());
        }
        if (v.size() > 2 && v[2] != "thesis") {
            continue; // the deviation and the figure are the thesis profile's against Table 4.2
        }
        if (program == "ROBSIM1" && std::isfinite(dev)) {
            dev1.push_back(std::fabs(dev));
        }
        const std::size_t a = static_cast<std::size_t>(v[1][0] - 'x');
        auto &ser = by_prog[program];
        ser[a].x.push_back(std::fabs(size));
        ser[a].y_mil.push_back(r.completion_time_s > 0 ? r.completion_time_s * 1e3 : NAN);
        ser[3 + a].x.push_back(std::fabs(size));
        ser[3 + a].y_mil.push_back(r.thesis_s * 1e3);
    }
    std::sort(dev1.begin(), dev1.end());
    if (print && !dev1.empty()) {
        const double med = (dev1[(dev1.size() - 1) / 2] + dev1[dev1.size() / 2]) / 2.0;
        std::printf("ROBSIM1: median |deviation| %.1f %%, largest %.1f %% (%zu values)\n", med,
                    dev1.back(), dev1.size());
    }
    // The figure: ROBSIM1, the thesis' main program (DELT 50 us), ours as lines and the thesis'
    // as open markers, per axis.
    std::vector<PlotSeries> all;
    const auto it = by_prog.find("ROBSIM1");
    if (it != by_prog.end()) {
        for (std::size_t a = 0; a < 3; a++) {
            auto ours = it->second[a];
            ours.label = std::string(1, static_cast<char>('X' + a)) + " ours";
            ours.style = {rp::axis_color(a), true, 3.0, rp::Dash::solid, rp::Marker::circle};
            auto thesis = it->second[3 + a];
            thesis.label = std::string(1, static_cast<char>('X' + a)) + " Table 4.2";
            thesis.style = {rp::axis_color(a), false, 2.0, rp::Dash::solid, rp::Marker::square};
            thesis.style.marker_size = 16.0;
            thesis.style.marker_filled = false;
            all.push_back(ours);
            all.push_back(thesis);
        }
    }
    std::vector<std::string> pngs;
    if (!all.empty()) {
        plot_log_errors(out + "/steps.png",
                        "Table 4.2, ROBSIM1 (tick 50 us, resync 250 us): step completion time",
                        "step size, in", all, 0.0, "", "completion time (|E| < VALMIN), ms");
        pngs.push_back("steps.png");
    }
    write_index(out, "pfr sweep steps: Table 4.2", g, rows, pngs);
}

// A sweep's outputs beside sweep.json / .csv, by kind (also what merge writes).
void kind_outputs(const SweepGrid &g, const std::vector<SweepRow> &rows, const std::string &out,
                  bool print) {
    if (g.kind == "interval") {
        interval_outputs(g, rows, out, print);
    } else if (g.kind == "valmin") {
        valmin_outputs(g, rows, out, print);
    } else if (g.kind == "steps") {
        steps_outputs(g, rows, out, print);
    } else {
        write_index(out, "pfr sweep " + g.kind + ": " + (g.base.empty() ? "" : g.base[0]), g, rows,
                    {});
        if (print) {
            std::fputs(pfr::run::sweep_csv(g, rows).c_str(), stdout);
        }
    }
}

// Runs the grid (or this process's shard of it) and writes the outputs.
void run_and_write(SweepGrid g, const Common &c, const std::string &what) {
    std::pair<std::size_t, std::size_t> shard;
    g.tolerance_mil = c.tolerance_mil;
    try {
        shard = pfr::run::parse_shard(c.shard);
        pfr::run::check_grid(g, c.run_reports);
        pfr::run::prepare_output_dir(c.out);
    } catch (const std::invalid_argument &e) {
        throw BadInput(e.what());
    }
    pfr::run::SweepProgress progress("pfr sweep " + what, c.quiet);
    const auto rows = pfr::run::run_grid(
        g, c.jobs, shard.first, shard.second, [&](std::size_t d, std::size_t n) { progress(d, n); },
        c.run_reports ? c.out : std::string());
    const auto json = pfr::run::sweep_json(g, rows, shard.first, shard.second);
    write_text(c.out + "/sweep.json", json.dump(2) + "\n");
    write_text(c.out + "/sweep.csv", pfr::run::sweep_csv(g, rows));
    if (c.json) {
        std::cout << json.dump(2) << "\n";
    }
    if (shard.second == 1) {
        kind_outputs(g, rows, c.out, !c.json);
    } else if (!c.json) {
        std::printf("pfr sweep %s: shard %s, %zu runs -> %s (merge the shards with `pfr sweep "
                    "merge`)\n",
                    what.c_str(), c.shard.c_str(), rows.size(), c.out.c_str());
    }
}

const bool registered = pfr::cli::add_command("sweep", [](CLI::App &app) {
    auto *sub = app.add_subcommand(
        "sweep", "Parameter sweeps through SIL, in parallel: the thesis' studies and any grid");
    sub->require_subcommand(1);

    // steps: Table 4.2 (unchanged numbers).
    struct StepsArgs {
        Common c;
        std::string programs;
        std::string servos;
    };
    auto sa = std::make_shared<StepsArgs>();
    auto *steps = sub->add_subcommand(
        "steps", "Table 4.2: single-axis steps (ROBSIM1/2/3/2N sizes on X, Y, Z) beside the "
                 "thesis' times");
    steps->add_option("--program", sa->programs,
                      "comma-separated: ROBSIM1, ROBSIM2, ROBSIM3, ROBSIM2N (default: all)");
    steps->add_option("--servo", sa->servos,
                      "comma-separated servo profiles, each step with each: thesis, ptos "
                      "(default: the thesis' only)");
    add_common(steps, sa->c, "out/sweep-steps", false);

    // interval.
    struct IntervalArgs {
        Common c;
        std::string path = "circle";
        std::string excitations = "step,ramp";
        std::string intervals;
        double tv_frac = NAN;
    };
    auto ia = std::make_shared<IntervalArgs>();
    auto *interval = sub->add_subcommand(
        "interval", "Velocity method: peak path error per axis and completion time against the "
                    "input interval, STEP and RAMP (Figures 6.6-6.8, 6.14-6.18)");
    interval->add_option("--path", ia->path, "path")->capture_default_str();
    interval->add_option("--excitation", ia->excitations, "comma-separated: step, ramp")
        ->capture_default_str();
    interval->add_option("--intervals", ia->intervals,
                         "comma-separated seconds (default: the thesis' 0.020 ... 0.001)");
    interval
        ->add_option("--tv-frac", ia->tv_frac,
                     "RAMP rise time as a fraction of the interval (the thesis' Figures "
                     "4.2, 4.3: 0.5, 0.66); default: the robot's fixed TV")
        ->check(CLI::Range(0.001, 1.0));
    add_common(interval, ia->c, "out/sweep-interval");

    // valmin: Section VI.E.
    struct ValminArgs {
        Common c;
        std::string paths = "circle,helix-1";
        std::string valmins = "0.0005,0.001,0.002,0.005,0.01,0.02";
        std::string excitation = "step";
        std::size_t points = 50;
    };
    auto va = std::make_shared<ValminArgs>();
    auto *valmin = sub->add_subcommand(
        "valmin", "Position method: peak path error per axis against VALMIN, with the VALMIN/2 "
                  "line (Section VI.E); runs that do not finish are rows with their outcome");
    valmin->add_option("--path", va->paths, "comma-separated paths")->capture_default_str();
    valmin->add_option("--valmins", va->valmins, "comma-separated VALMIN values, motor rad")
        ->capture_default_str();
    valmin->add_option("--excitation", va->excitation, "step or ramp")
        ->check(CLI::IsMember({"step", "ramp"}))
        ->capture_default_str();
    valmin
        ->add_option("--points", va->points,
                     "waypoints per path, evenly spaced along its table (Section VI.E: \"only 50 "
                     "position steps were utilized\"); 0: all of them")
        ->capture_default_str();
    add_common(valmin, va->c, "out/sweep-valmin");

    // vmii: the largest interval under an error bound.
    struct VmiiArgs {
        Common c;
        std::string path = "helix-1";
        double error_in = 0.001;
        std::string excitation = "ramp";
        double lo = 0.001, hi = 0.030, resolution = 0.0005;
        double tv_frac = NAN;
    };
    auto ma = std::make_shared<VmiiArgs>();
    auto *vmii = sub->add_subcommand(
        "vmii", "The velocity-method input interval (VMII): the shortest interval whose peak "
                "path error stays under --error, by bisection over SIL runs (the thesis "
                "estimated 0.0155 s for helix-2 with RAMP by hand)");
    vmii->add_option("--path", ma->path, "path")->capture_default_str();
    vmii->add_option("--error", ma->error_in, "bound on the peak path error, inches")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    vmii->add_option("--excitation", ma->excitation, "step or ramp")
        ->check(CLI::IsMember({"step", "ramp"}))
        ->capture_default_str();
    vmii->add_option("--lo", ma->lo, "smallest interval tried, s")->capture_default_str();
    vmii->add_option("--hi", ma->hi, "largest interval tried, s")->capture_default_str();
    vmii->add_option("--resolution", ma->resolution, "stop when the bracket is this narrow, s")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    vmii->add_option("--tv-frac", ma->tv_frac, "RAMP rise time as a fraction of the interval")
        ->check(CLI::Range(0.001, 1.0));
    add_common(vmii, ma->c, "out/sweep-vmii");

    // grid: any run option or robot key.
    struct GridArgs {
        Common c;
        std::string path;
        std::vector<std::string> sets;
        std::vector<std::string> fixed;
        int runs_per_point = 1;
        uint64_t seed_from = 1;
    };
    auto ga = std::make_shared<GridArgs>();
    auto *grid = sub->add_subcommand(
        "grid", "Any grid: each --set KEY=V1,V2,... is an axis (KEY: a `pfr run` option without "
                "its dashes, e.g. interval, excitation, encoder-noise; a robot-file key with a "
                "dot, e.g. servo.k1; or path); Monte Carlo over sensor seeds with "
                "--runs-per-point");
    grid->add_option("PATH", ga->path, "path (shipped name or TOML file)")->required();
    grid->add_option("--set", ga->sets, "KEY=V1,V2,...: a grid axis; repeatable")->required();
    grid->add_option("--fix", ga->fixed,
                     "KEY=VALUE: the same for every run (e.g. method=velocity); repeatable");
    grid->add_option("--runs-per-point", ga->runs_per_point,
                     "runs per grid point, sensor seeds --seed-from, --seed-from + 1, ...")
        ->check(CLI::Range(1, 100000))
        ->capture_default_str();
    grid->add_option("--seed-from", ga->seed_from, "first sensor seed")->capture_default_str();
    add_common(grid, ga->c, "out/sweep-grid");

    // merge.
    auto dirs = std::make_shared<std::vector<std::string>>();
    auto mout = std::make_shared<std::string>("out/sweep");
    auto *merge = sub->add_subcommand(
        "merge", "Combine the --shard K/N directories of one grid into the outputs of the "
                 "unsharded sweep (the same sweep.json, byte for byte; each shard's runs/ too)");
    merge->add_option("DIR", *dirs, "shard output directories")->required();
    merge->add_option("--out", *mout, "output directory")->capture_default_str();

    return [=]() -> int {
        if (steps->parsed()) {
            SweepGrid g;
            try {
                g = pfr::run::steps_grid(sa->programs.empty()
                                             ? std::vector<std::string>{}
                                             : split_list(sa->programs, "--program"),
                                         sa->servos.empty() ? std::vector<std::string>{}
                                                            : split_list(sa->servos, "--servo"));
            } catch (const std::invalid_argument &e) {
                throw BadInput(e.what());
            }
            run_and_write(g, sa->c, "steps");
            return pfr::cli::kOk;
        }
        if (interval->parsed()) {
            SweepGrid g;
            g.kind = "interval";
            g.base = {ia->path};
            const auto ra_ia = ia->c.robot_args();
            g.base.insert(g.base.end(), ra_ia.begin(), ra_ia.end());
            g.base.insert(g.base.end(), {"--method", "velocity"});
            if (!std::isnan(ia->tv_frac)) {
                g.base.insert(g.base.end(), {"--tv-frac", pfr::run::num17(ia->tv_frac)});
            }
            const auto excs = split_list(ia->excitations, "--excitation");
            const auto ivs =
                ia->intervals.empty() ? kThesisIntervals : split_list(ia->intervals, "--intervals");
            (void)numbers(ivs, "--intervals");
            g.axes = {{"excitation", excs}, {"interval", ivs}};
            run_and_write(g, ia->c, "interval");
            return pfr::cli::kOk;
        }
        if (valmin->parsed()) {
            SweepGrid g;
            g.kind = "valmin";
            g.base = {"?"};
            const auto ra_va = va->c.robot_args();
            g.base.insert(g.base.end(), ra_va.begin(), ra_va.end());
            g.base.insert(g.base.end(), {"--method", "position", "--excitation", va->excitation});
            if (va->points != 0) {
                g.base.insert(g.base.end(), {"--points", std::to_string(va->points)});
            }
            const auto vs = split_list(va->valmins, "--valmins");
            (void)numbers(vs, "--valmins");
            g.axes = {{"path", split_list(va->paths, "--path")}, {"valmin", vs}};
            g.base[0] = g.axes[0].values[0];
            run_and_write(g, va->c, "valmin");
            return pfr::cli::kOk;
        }
        if (vmii->parsed()) {
            if (ma->c.shard != "1/1") {
                throw BadInput("--shard: a bisection is sequential; shard a grid instead");
            }
            try {
                pfr::run::check_tolerance_mil(ma->c.tolerance_mil);
                pfr::run::prepare_output_dir(ma->c.out);
            } catch (const std::invalid_argument &e) {
                throw BadInput(e.what());
            }
            std::vector<std::string> base = {ma->path};
            const auto ra_ma = ma->c.robot_args();
            base.insert(base.end(), ra_ma.begin(), ra_ma.end());
            base.insert(base.end(), {"--method", "velocity", "--excitation", ma->excitation});
            if (!std::isnan(ma->tv_frac)) {
                base.insert(base.end(), {"--tv-frac", pfr::run::num17(ma->tv_frac)});
            }
            pfr::run::VmiiResult v;
            try {
                v = pfr::run::find_vmii(
                    base, ma->error_in, ma->lo, ma->hi, ma->resolution,
                    [&](const std::string &t, const SweepRow &row) {
                        if (ma->c.quiet) {
                            return;
                        }
                        const double peak = *std::max_element(row.peak_path_error_in.begin(),
                                                              row.peak_path_error_in.end());
                        std::fprintf(stderr, "pfr sweep vmii: T = %s s: peak %.3f mil, %s\n",
                                     t.c_str(), peak * 1e3,
                                     row.outcome == "done" && peak < ma->error_in
                                         ? "under the bound"
                                         : "over");
                    },
                    ma->c.tolerance_mil);
            } catch (const std::invalid_argument &e) {
                throw BadInput(e.what());
            }
            auto j = pfr::run::sweep_json(v.grid, v.rows);
            j["vmii"] = {{"error_bound_in", ma->error_in},
                         {"interval_s", v.interval_s},
                         {"bracket_s", {v.lo, v.hi}},
                         {"runs", v.rows.size()}};
            write_text(ma->c.out + "/sweep.json", j.dump(2) + "\n");
            write_text(ma->c.out + "/sweep.csv", pfr::run::sweep_csv(v.grid, v.rows));
            write_index(ma->c.out, "pfr sweep vmii: " + ma->path, v.grid, v.rows, {});
            if (ma->c.json) {
                std::cout << j.dump(2) << "\n";
            } else if (v.interval_s > 0) {
                std::printf("VMII of %s (%s): %.4f s, the shortest input interval that keeps the "
                            "peak path error under %.3f mil (bracket %.4f..%.4f s, %zu runs)\n",
                            ma->path.c_str(), ma->excitation.c_str(), v.interval_s,
                            ma->error_in * 1e3, v.lo, v.hi, v.rows.size());
            } else {
                std::printf("VMII of %s (%s): none: even %.4f s exceeds %.3f mil (%zu runs)\n",
                            ma->path.c_str(), ma->excitation.c_str(), ma->hi, ma->error_in * 1e3,
                            v.rows.size());
            }
            return pfr::cli::kOk;
        }
        if (grid->parsed()) {
            SweepGrid g;
            g.kind = "grid";
            g.base = {ga->path};
            const auto ra_ga = ga->c.robot_args();
            g.base.insert(g.base.end(), ra_ga.begin(), ra_ga.end());
            for (const auto &f : ga->fixed) {
                const auto eq = f.find('=');
                if (eq == std::string::npos || eq == 0 || eq + 1 == f.size()) {
                    throw BadInput("--fix: want KEY=VALUE, not \"" + f + "\"");
                }
                g.axes.push_back({f.substr(0, eq), {f.substr(eq + 1)}});
            }
            for (const auto &s : ga->sets) {
                const auto eq = s.find('=');
                if (eq == std::string::npos || eq == 0) {
                    throw BadInput("--set: want KEY=V1,V2,..., not \"" + s + "\"");
                }
                g.axes.push_back(
                    {s.substr(0, eq), split_list(s.substr(eq + 1), "--set " + s.substr(0, eq))});
            }
            g.runs_per_point = ga->runs_per_point;
            g.seed_from = ga->seed_from;
            run_and_write(g, ga->c, "grid");
            return pfr::cli::kOk;
        }
        if (merge->parsed()) {
            std::vector<nlohmann::json> shards;
            std::vector<std::string> names;
            for (const auto &d : *dirs) {
                const std::string f = d + "/sweep.json";
                std::ifstream in(f);
                if (!in) {
                    throw BadInput(f + ": cannot read (not a shard's output directory?)");
                }
                shards.push_back(nlohmann::json::parse(in, nullptr, false));
                names.push_back(f);
            }
            nlohmann::json j;
            SweepGrid g;
            std::vector<SweepRow> rows;
            try {
                j = pfr::run::merge_sweeps(shards, names);
                g = SweepGrid::from_json(j.at("grid"));
                rows = pfr::run::rows_from_json(j);
                pfr::run::prepare_output_dir(*mout);
            } catch (const std::invalid_argument &e) {
                throw BadInput(e.what());
            }
            // The shards' own run reports (--run-reports), under the same names.
            namespace fs = std::filesystem;
            for (const auto &d : *dirs) {
                std::error_code ec;
                if (fs::is_directory(d + "/runs") &&
                    fs::weakly_canonical(d) != fs::weakly_canonical(*mout)) {
                    fs::copy(d + "/runs", *mout + "/runs",
                             fs::copy_options::recursive | fs::copy_options::overwrite_existing,
                             ec);
                    if (ec) {
                        throw std::runtime_error("pfr sweep merge: cannot copy " + d +
                                                 "/runs: " + ec.message());
                    }
                }
            }
            write_text(*mout + "/sweep.json", j.dump(2) + "\n");
            write_text(*mout + "/sweep.csv", pfr::run::sweep_csv(g, rows));
            kind_outputs(g, rows, *mout, false);
            std::printf("pfr sweep merge: %zu shards, %zu runs -> %s\n", shards.size(), rows.size(),
                        mout->c_str());
            return pfr::cli::kOk;
        }
        return pfr::cli::kOk;
    };
});

} // namespace
