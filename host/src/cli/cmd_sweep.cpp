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
#include "pfr/run/steps.hpp"
#include "pfr/run/sweep.hpp"

namespace {
using pfr::cli::BadInput;
using pfr::run::SweepAxis;
using pfr::run::SweepGrid;
using pfr::run::SweepRow;

const char *axis_name(int a) {
    return a == 0 ? "x" : (a == 1 ? "y" : "z");
}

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
};

void add_common(CLI::App *sub, Common &c, const std::string &default_out) {
    c.out = default_out;
    sub->add_option("--jobs", c.jobs, "runs in parallel (0: one per core)")->capture_default_str();
    sub->add_option("--out", c.out, "output directory: sweep.json, sweep.csv, PNG, index.html")
        ->capture_default_str();
    sub->add_option("--shard", c.shard,
                    "K/N: run only the K-th of N slices of the grid (merge them with `pfr sweep "
                    "merge`)")
        ->capture_default_str();
    sub->add_flag("--json", c.json, "print sweep.json on stdout instead of the table");
    sub->add_flag("-q,--quiet", c.quiet, "no progress on stderr");
    sub->add_option("--robot", c.robot, "robot: a shipped name or a robot TOML file")
        ->capture_default_str();
}

void write_text(const std::string &path, const std::string &text) {
    pfr::run::write_file_atomic(path, text);
}

std::string shell_words(const std::vector<std::string> &args) {
    std::string s = "pfr run";
    for (const auto &a : args) {
        const bool plain = a.find_first_of(" \t'\"\\$`*?;&|<>()") == std::string::npos;
        s += " " + (plain ? a : "'" + a + "'");
    }
    return s;
}

std::string mil(double in) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", in * 1e3);
    return b;
}

// index.html: the table of runs (each with the `pfr run` command that reproduces it with its
// full report) and the figures.
void write_index(const std::string &dir, const std::string &title, const SweepGrid &g,
                 const std::vector<SweepRow> &rows, const std::vector<std::string> &pngs) {
    std::ostringstream h;
    h << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>"
      << pfr::report::html_escape(title)
      << "</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
         "td,th{border:1px solid #ccc;padding:2px 8px;text-align:right}td.l{text-align:left;"
         "font-family:monospace;font-size:80%}img{max-width:100%}</style></head><body>\n<h1>"
      << pfr::report::html_escape(title) << "</h1>\n<p>" << rows.size()
      << " SIL runs. Files: <a href=\"sweep.json\">sweep.json</a>, <a "
         "href=\"sweep.csv\">sweep.csv</a>. Each row's command reproduces that run with its own "
         "report.</p>\n";
    for (const auto &p : pngs) {
        h << "<p><img src=\"" << p << "\" alt=\"" << p << "\"></p>\n";
    }
    h << "<table><tr><th>#</th>";
    for (const auto &a : g.axes) {
        h << "<th>" << pfr::report::html_escape(a.key) << "</th>";
    }
    h << "<th>outcome</th><th>completion, s</th><th>peak X, mil</th><th>peak Y, mil</th><th>"
         "peak Z, mil</th><th>command</th></tr>\n";
    for (const auto &r : rows) {
        h << "<tr><td>" << r.index << "</td>";
        for (const auto &v : g.values_of(r.index)) {
            h << "<td>" << pfr::report::html_escape(v) << "</td>";
        }
        char t[32];
        std::snprintf(t, sizeof t, "%.4f", r.completion_time_s);
        h << "<td>" << pfr::report::html_escape(r.outcome) << "</td><td>" << t << "</td><td>"
          << mil(r.peak_path_error_in[0]) << "</td><td>" << mil(r.peak_path_error_in[1])
          << "</td><td>" << mil(r.peak_path_error_in[2]) << "</td><td class=\"l\">"
          << pfr::report::html_escape(shell_words(g.args_of(r.index))) << "</td></tr>\n";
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
void plot_log_errors(const std::string &file, const std::string &title, const std::string &xlabel,
                     const std::vector<PlotSeries> &series, double hline_mil,
                     const std::string &hline_label) {
    namespace rp = pfr::report;
    rp::Figure fig;
    fig.set_title(title);
    auto &ax = fig.add_axes();
    ax.set_xlabel(xlabel);
    ax.set_ylabel("peak path error at advances, log10(mil)");
    ax.set_grid(true);
    for (const auto &s : series) {
        std::vector<double> x, y;
        for (std::size_t i = 0; i < s.x.size(); i++) {
            if (s.y_mil[i] > 0 && std::isfinite(s.y_mil[i])) {
                x.push_back(s.x[i]);
                y.push_back(std::log10(s.y_mil[i]));
            }
        }
        ax.plot(x, y, s.style, s.label);
    }
    if (hline_mil > 0) {
        ax.hline(std::log10(hline_mil), {rp::kMuted, true, 2.0, rp::Dash::dashed}, hline_label);
    }
    ax.set_legend(rp::LegendLoc::best);
    const auto png = pfr::report::encode_png(fig.render(), pfr::report::Options{}.png_compression);
    pfr::report::write_file_atomic(file, png.data(), png.size()); // whole or absent, as a run's
    write_text(file.substr(0, file.size() - 4) + ".csv", fig.csv());
}

// Runs the grid (or this process's shard of it) and writes the outputs; returns the rows.
struct Ran {
    std::vector<SweepRow> rows;
    nlohmann::json json;
    bool sharded = false;
};
Ran run_and_write(const SweepGrid &g, const Common &c, const std::string &what) {
    std::pair<std::size_t, std::size_t> shard;
    try {
        shard = pfr::run::parse_shard(c.shard);
        pfr::run::check_grid(g);
        pfr::run::prepare_output_dir(c.out);
    } catch (const std::invalid_argument &e) {
        throw BadInput(e.what());
    }
    pfr::run::SweepProgress progress("pfr sweep " + what, c.quiet);
    Ran r;
    r.rows = pfr::run::run_grid(g, c.jobs, shard.first, shard.second,
                                [&](std::size_t d, std::size_t n) { progress(d, n); });
    r.json = pfr::run::sweep_json(g, r.rows, shard.first, shard.second);
    r.sharded = shard.second != 1;
    write_text(c.out + "/sweep.json", r.json.dump(2) + "\n");
    write_text(c.out + "/sweep.csv", pfr::run::sweep_csv(g, r.rows));
    if (c.json) {
        std::cout << r.json.dump(2) << "\n";
    }
    return r;
}

// ---- interval: Figures 6.6-6.8 (circle), 6.14-6.18 (helices) --------------------------------

const std::vector<std::string> kThesisIntervals = {"0.020", "0.015", "0.010", "0.008",
                                                   "0.007", "0.006", "0.005", "0.004",
                                                   "0.003", "0.002", "0.001"};

// The interval study's table, figure and page from its grid and rows.
void interval_outputs(const SweepGrid &g, const std::vector<SweepRow> &rows, const Common &c,
                      bool print) {
    namespace rp = pfr::report;
    const auto ie = std::find_if(g.axes.begin(), g.axes.end(),
                                 [](const SweepAxis &a) { return a.key == "excitation"; });
    const auto ii = std::find_if(g.axes.begin(), g.axes.end(),
                                 [](const SweepAxis &a) { return a.key == "interval"; });
    const std::size_t ke = static_cast<std::size_t>(ie - g.axes.begin());
    const std::size_t ki = static_cast<std::size_t>(ii - g.axes.begin());
    if (print) {
        std::printf("%-5s %9s %6s %12s %11s %6s %9s %9s %9s  %s\n", "exc", "interval", "points",
                    "completion_s", "points*T_s", "ratio", "X_mil", "Y_mil", "Z_mil", "outcome");
    }
    std::map<std::string, std::array<PlotSeries, 3>> by_exc;
    for (const auto &r : rows) {
        const auto v = g.values_of(r.index);
        const double t = std::stod(v[ki]);
        const double law = static_cast<double>(r.points) * t;
        if (print) {
            std::printf("%-5s %9s %6zu %12.4f %11.4f %6.3f %9.3f %9.3f %9.3f  %s\n", v[ke].c_str(),
                        v[ki].c_str(), r.points, r.completion_time_s, law,
                        r.completion_time_s > 0 ? r.completion_time_s / law : 0.0,
                        r.peak_path_error_in[0] * 1e3, r.peak_path_error_in[1] * 1e3,
                        r.peak_path_error_in[2] * 1e3, r.outcome.c_str());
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
    plot_log_errors(c.out + "/interval.png",
                    path + ", velocity method: peak error vs interval (cf. Fig. 6.8)",
                    "input interval T, ms", all, 1.0, "1 mil (the thesis' accuracy)");
    write_index(c.out, "pfr sweep interval: " + path, g, rows, {"interval.png"});
}

const bool registered = pfr::cli::add_command("sweep", [](CLI::App &app) {
    auto *sub = app.add_subcommand(
        "sweep", "Parameter sweeps through SIL, in parallel: the thesis' studies and any grid");
    sub->require_subcommand(1);

    // steps: Table 4.2 (unchanged numbers).
    auto json = std::make_shared<bool>(false);
    auto threads = std::make_shared<unsigned>(0);
    auto *steps = sub->add_subcommand(
        "steps", "The whole Table 4.2 grid (ROBSIM1/2/3/2N step sizes on X, Y, Z) beside the "
                 "thesis' times");
    steps->add_flag("--json", *json,
                    "print a JSON list of {program, axis, size, time_s, thesis_s}");
    steps->add_option("--threads,--jobs", *threads, "worker threads (0 = one per core)");
    auto run_steps = [json, threads] {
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
            return;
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
    };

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
                 "unsharded sweep (the same sweep.json, byte for byte)");
    merge->add_option("DIR", *dirs, "shard output directories")->required();
    merge->add_option("--out", *mout, "output directory")->capture_default_str();

    return [=]() -> int {
        if (steps->parsed()) {
            run_steps();
            return pfr::cli::kOk;
        }
        if (interval->parsed()) {
            SweepGrid g;
            g.kind = "interval";
            g.base = {ia->path, "--robot", ia->c.robot, "--method", "velocity"};
            if (!std::isnan(ia->tv_frac)) {
                g.base.insert(g.base.end(), {"--tv-frac", pfr::run::num17(ia->tv_frac)});
            }
            const auto excs = split_list(ia->excitations, "--excitation");
            const auto ivs =
                ia->intervals.empty() ? kThesisIntervals : split_list(ia->intervals, "--intervals");
            (void)numbers(ivs, "--intervals");
            g.axes = {{"excitation", excs}, {"interval", ivs}};
            const auto r = run_and_write(g, ia->c, "interval");
            if (!r.sharded) {
                interval_outputs(g, r.rows, ia->c, !ia->c.json);
            }
            return pfr::cli::kOk;
        }
        if (valmin->parsed()) {
            SweepGrid g;
            g.kind = "valmin";
            g.base = {"?",        "--robot",      va->c.robot,   "--method",
                      "position", "--excitation", va->excitation};
            const auto vs = split_list(va->valmins, "--valmins");
            (void)numbers(vs, "--valmins");
            g.axes = {{"path", split_list(va->paths, "--path")}, {"valmin", vs}};
            g.base[0] = g.axes[0].values[0];
            const auto r = run_and_write(g, va->c, "valmin");
            if (!r.sharded) {
                namespace rp = pfr::report;
                if (!va->c.json) {
                    std::printf("%-10s %9s %9s %9s %9s %9s  %s\n", "path", "valmin", "X_mil",
                                "Y_mil", "Z_mil", "time_s", "outcome");
                }
                std::map<std::string, std::array<PlotSeries, 3>> by_path;
                for (const auto &row : r.rows) {
                    const auto v = g.values_of(row.index);
                    if (!va->c.json) {
                        std::printf(
                            "%-10s %9s %9.3f %9.3f %9.3f %9.4f  %s\n", v[0].c_str(), v[1].c_str(),
                            row.peak_path_error_in[0] * 1e3, row.peak_path_error_in[1] * 1e3,
                            row.peak_path_error_in[2] * 1e3, row.completion_time_s,
                            row.outcome == "done" ? "done" : ("FAILED: " + row.outcome).c_str());
                    }
                    if (row.outcome != "done") {
                        continue; // not drawn: it did not finish (the table says so)
                    }
                    auto &ser = by_path[v[0]];
                    for (std::size_t a = 0; a < 3; a++) {
                        ser[a].x.push_back(std::stod(v[1]) * 1e3);
                        ser[a].y_mil.push_back(row.peak_path_error_in[a] * 1e3);
                    }
                }
                std::vector<PlotSeries> all;
                std::size_t pi = 0;
                const rp::Marker marks[] = {rp::Marker::circle, rp::Marker::square,
                                            rp::Marker::triangle, rp::Marker::diamond};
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
                for (const auto &v : numbers(vs, "--valmins")) {
                    half.x.push_back(v * 1e3);
                    half.y_mil.push_back(v * 1e3 / 2.0);
                }
                all.push_back(half);
                plot_log_errors(va->c.out + "/valmin.png",
                                "Position method: peak error vs VALMIN (Section VI.E)",
                                "VALMIN, mrad (= mil on the cartesian robot)", all, 0.0, "");
                write_index(va->c.out, "pfr sweep valmin", g, r.rows, {"valmin.png"});
            }
            return pfr::cli::kOk;
        }
        if (vmii->parsed()) {
            if (!(ma->lo > 0 && ma->lo < ma->hi)) {
                throw BadInput("--lo, --hi: want 0 < lo < hi");
            }
            if (ma->c.shard != "1/1") {
                throw BadInput("--shard: a bisection is sequential; shard a grid instead");
            }
            try {
                pfr::run::prepare_output_dir(ma->c.out);
            } catch (const std::invalid_argument &e) {
                throw BadInput(e.what());
            }
            // Every run tried, in order, as one grid of the intervals tried.
            std::vector<std::string> tried;
            std::vector<SweepRow> rows;
            std::vector<std::string> base = {ma->path,   "--robot",      ma->c.robot,   "--method",
                                             "velocity", "--excitation", ma->excitation};
            if (!std::isnan(ma->tv_frac)) {
                base.insert(base.end(), {"--tv-frac", pfr::run::num17(ma->tv_frac)});
            }
            auto ok_at = [&](double t) {
                char b[32];
                std::snprintf(b, sizeof b, "%.10g", t); // exact for the bisection's dyadic steps
                SweepGrid one;
                one.kind = "vmii";
                one.base = base;
                one.axes = {{"interval", {b}}};
                try {
                    pfr::run::check_grid(one);
                } catch (const std::invalid_argument &e) {
                    throw BadInput(e.what());
                }
                auto r = pfr::run::run_grid(one, 1);
                r[0].index = rows.size();
                tried.push_back(b);
                rows.push_back(r[0]);
                const double peak = *std::max_element(r[0].peak_path_error_in.begin(),
                                                      r[0].peak_path_error_in.end());
                const bool ok = r[0].outcome == "done" && r[0].in_order && peak < ma->error_in;
                if (!ma->c.quiet) {
                    std::fprintf(stderr, "pfr sweep vmii: T = %s s: peak %.3f mil, %s\n", b,
                                 peak * 1e3, ok ? "under the bound" : "over");
                }
                return ok;
            };
            // The error grows as the interval shrinks (the arm falls behind the points): find
            // the shortest interval that stays under the bound, assuming that monotony between
            // --lo and --hi (the runs tried are all in the output, so a violation is visible).
            double lo = ma->lo, hi = ma->hi;
            double found = -1.0;
            if (!ok_at(hi)) {
                found = -1.0; // even the slowest interval is over the bound
            } else if (ok_at(lo)) {
                found = lo;
            } else {
                while (hi - lo > ma->resolution) {
                    const double mid = 0.5 * (lo + hi);
                    (ok_at(mid) ? hi : lo) = mid;
                }
                found = hi;
            }
            SweepGrid g;
            g.kind = "vmii";
            g.base = base;
            g.axes = {{"interval", tried}};
            // Rows by index of the runs tried (the grid's order is the bisection's).
            auto j = pfr::run::sweep_json(g, rows);
            j["vmii"] = {{"error_bound_in", ma->error_in},
                         {"interval_s", found},
                         {"bracket_s", {lo, hi}},
                         {"runs", rows.size()}};
            write_text(ma->c.out + "/sweep.json", j.dump(2) + "\n");
            write_text(ma->c.out + "/sweep.csv", pfr::run::sweep_csv(g, rows));
            write_index(ma->c.out, "pfr sweep vmii: " + ma->path, g, rows, {});
            if (ma->c.json) {
                std::cout << j.dump(2) << "\n";
            } else if (found > 0) {
                std::printf("VMII of %s (%s): %.4f s, the shortest input interval that keeps the "
                            "peak path error under %.3f mil (bracket %.4f..%.4f s, %zu runs)\n",
                            ma->path.c_str(), ma->excitation.c_str(), found, ma->error_in * 1e3, lo,
                            hi, rows.size());
            } else {
                std::printf("VMII of %s (%s): none: even %.4f s exceeds %.3f mil (%zu runs)\n",
                            ma->path.c_str(), ma->excitation.c_str(), ma->hi, ma->error_in * 1e3,
                            rows.size());
            }
            return pfr::cli::kOk;
        }
        if (grid->parsed()) {
            SweepGrid g;
            g.kind = "grid";
            g.base = {ga->path, "--robot", ga->c.robot};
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
            const auto r = run_and_write(g, ga->c, "grid");
            if (!r.sharded) {
                write_index(ga->c.out, "pfr sweep grid: " + ga->path, g, r.rows, {});
                if (!ga->c.json) {
                    std::fputs(pfr::run::sweep_csv(g, r.rows).c_str(), stdout);
                }
            }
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
            try {
                j = pfr::run::merge_sweeps(shards, names);
                pfr::run::prepare_output_dir(*mout);
            } catch (const std::invalid_argument &e) {
                throw BadInput(e.what());
            }
            const SweepGrid g = SweepGrid::from_json(j.at("grid"));
            const auto rows = pfr::run::rows_from_json(j);
            write_text(*mout + "/sweep.json", j.dump(2) + "\n");
            write_text(*mout + "/sweep.csv", pfr::run::sweep_csv(g, rows));
            Common c;
            c.out = *mout;
            if (g.kind == "interval") {
                interval_outputs(g, rows, c, false);
            } else {
                write_index(*mout, "pfr sweep " + g.kind, g, rows, {});
            }
            std::printf("pfr sweep merge: %zu shards, %zu runs -> %s\n", shards.size(), rows.size(),
                        mout->c_str());
            return pfr::cli::kOk;
        }
        return pfr::cli::kOk;
    };
});

} // namespace
