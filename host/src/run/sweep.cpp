// Sweeps: the grid, parallel SIL runs, sweep.json / sweep.csv, shards and their merge.
// SPDX-License-Identifier: MIT
#include "pfr/run/sweep.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "pfr/robot/robot.hpp"
#include "pfr/run/args.hpp"
#include "pfr/run/finish.hpp"
#include "pfr/run/outputs.hpp"
#include "pfr/run/sil.hpp"
#include "pfr/run/steps.hpp"

namespace pfr::run {

namespace {

// The format of sweep.json; merge refuses shards of another.
// 2: rows gained verdict, path distances, report; the grid its tolerance; kind steps.
constexpr int kSweepVersion = 2;

// A sweep's run summarised in memory keeps every tick up to this many (its distance to the path
// is then the one the run's own report gives); beyond, the trace decimates evenly.
constexpr uint64_t kSweepTraceCap = uint64_t{1} << 21;

double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// `pfr run` options a sweep must not set per run: outputs, transport, modes.
bool forbidden_key(const std::string &k) {
    static const std::set<std::string> bad = {"out",       "lcm-url",  "mode",
                                              "help",      "see-also", "quiet",
                                              "no-report", "run-id",   "sensor-seed-from"};
    return bad.count(k) != 0;
}

// Parses `args` as `pfr run` would (without running): throws std::invalid_argument with CLI11's
// message.
RunArgs parse_run_args(const std::vector<std::string> &args) {
    CLI::App app{"pfr run"};
    RunArgs a;
    add_run_options(&app, a);
    std::vector<std::string> owned = {"run"};
    owned.insert(owned.end(), args.begin(), args.end());
    std::vector<char *> argv;
    for (auto &s : owned) {
        argv.push_back(s.data());
    }
    try {
        app.parse(static_cast<int>(argv.size()), argv.data());
    } catch (const CLI::ParseError &e) {
        throw std::invalid_argument(e.what());
    }
    return a;
}

double number_or_nan(const nlohmann::json &v) {
    return v.is_number() ? v.get<double>() : NAN;
}

// Three numbers of a per-joint key (null: NaN).
std::array<double, 3> numbers3(const nlohmann::json &v) {
    return {number_or_nan(v.at(0)), number_or_nan(v.at(1)), number_or_nan(v.at(2))};
}

// The drive metrics of a summary or a sweep.json row (the same keys); a row without them (a
// sweep.json from before them) has drive_metrics false.
void read_drive_metrics(SweepRow &row, const nlohmann::json &j) {
    row.drive_metrics = j.contains("drive_sign_changes");
    if (!row.drive_metrics) {
        return;
    }
    row.copper_loss_j = numbers3(j.at("copper_loss_j"));
    row.peak_current_a = numbers3(j.at("peak_current_a"));
    row.drive_sign_changes = j.at("drive_sign_changes").get<std::array<uint64_t, 3>>();
    row.drive_sign_changes_per_s = numbers3(j.at("drive_sign_changes_per_s"));
    if (j.contains("drive_reversals_per_s")) { // since PTOS (issue 14); older rows: NaN
        row.drive_reversals_per_s = numbers3(j.at("drive_reversals_per_s"));
    }
}

// A row from a run's summary.json (in memory or as written): the same keys either way.
void fill_from_summary(SweepRow &row, const nlohmann::json &sum) {
    row.ticks = sum.at("ticks").get<uint64_t>();
    row.points = sum.at("points").get<std::size_t>();
    row.completion_time_s = sum.at("completion_time_s").get<double>();
    row.peak_path_error_in = sum.at("peak_path_error_in").get<std::array<double, 3>>();
    row.in_order = sum.at("every_waypoint_once_in_order").get<bool>();
    row.command_hash = sum.at("command_hash").get<std::string>();
    row.verdict = sum.at("verdict").at("result").get<std::string>();
    row.peak_path_distance_in = number_or_nan(sum.at("peak_path_distance_in"));
    row.rms_path_distance_in = number_or_nan(sum.at("rms_path_distance_in"));
    read_drive_metrics(row, sum);
}

SweepRow run_one(const SweepGrid &g, std::size_t index, const std::string &reports_dir) {
    SweepRow row;
    row.index = index;
    RunSpec spec;
    RunArgs a;
    try {
        a = parse_run_args(g.args_of(index));
        a.run_id = 1; // SIL: no bus, and the id must not make rows differ
        a.command_line = shell_join(g.command_of(index));
        spec = make_spec(a);
    } catch (const std::exception &e) {
        row.outcome = "bad-input";
        row.message = e.what();
        return row;
    }
    row.points = spec.waypoints_in.size();
    RunMeta meta;
    meta.mode = "sil";
    meta.tolerance_mil = g.tolerance_mil;
    nlohmann::json sum;
    if (reports_dir.empty()) {
        spec.options.trace_cap = std::max(spec.options.trace_cap, kSweepTraceCap);
        Session s(spec);
        int last_state = 0;
        const RunResult r =
            run_sil(s, [&last_state](const pfr::drive_command_t &c) { last_state = c.state; });
        meta.outcome = to_string(r.outcome);
        meta.message = r.message;
        sum = make_summary(
            sil_contents(s, make_run_info(a, spec, "sil"), mcu_state_name(last_state)), meta);
    } else {
        // What `pfr run` leaves, in the run's own directory under the sweep's.
        const std::string rel = run_report_dir(index);
        const std::string dir = reports_dir + "/" + rel;
        prepare_run_dir(dir);
        const RunMeta run = run_sil_logged(a, spec, dir);
        meta.outcome = run.outcome;
        meta.message = run.message;
        meta.wall_time_s = run.wall_time_s;
        meta.plant_hash = run.plant_hash;
        sum = finish_run(dir, meta, finish_options(a, true)).summary;
        row.report = rel + "/index.html";
    }
    row.outcome = meta.outcome;
    row.message = meta.message;
    fill_from_summary(row, sum);
    return row;
}

// "PROGRAM:SIZE" of a steps grid's "step" axis.
std::pair<std::string, double> parse_step_value(const std::string &v) {
    const auto colon = v.find(':');
    if (colon == std::string::npos) {
        throw std::invalid_argument("step \"" + v + "\": want PROGRAM:SIZE");
    }
    std::size_t pos = 0;
    const std::string num = v.substr(colon + 1);
    const double size = std::stod(num, &pos);
    if (pos != num.size()) {
        throw std::invalid_argument("step \"" + v + "\": want PROGRAM:SIZE");
    }
    return {v.substr(0, colon), size};
}

// The shortest "%g" that reads back as v (5e-05, not num17's 5.0000000000000002e-05).
std::string short_num(double v) {
    char b[40];
    for (int p = 6; p <= 17; p++) {
        std::snprintf(b, sizeof b, "%.*g", p, v);
        if (std::strtod(b, nullptr) == v) {
            break;
        }
    }
    return b;
}

int axis_index(const std::string &a) {
    if (a == "x" || a == "y" || a == "z") {
        return a[0] - 'x';
    }
    throw std::invalid_argument("axis \"" + a + "\": want x, y or z");
}

SweepRow run_step_row(const SweepGrid &g, std::size_t index) {
    SweepRow row;
    row.index = index;
    row.points = 1;
    const auto v = g.values_of(index);
    try {
        const auto [program, size] = parse_step_value(v.at(0));
        const int axis = axis_index(v.at(1));
        for (const auto &t : table_4_2()) {
            if (t.program == program && std::fabs(t.size_in - size) < 1e-12) {
                row.thesis_s = t.thesis_s[axis];
            }
        }
        const StepResult r =
            run_step(axis, size, step_options(program, v.size() > 2 ? v[2] : "thesis"));
        row.bound_s = r.bound_s;
        row.settle_s = r.settle_s >= 0 ? r.settle_s : NAN;
        row.outcome = r.completed ? "done" : "timeout";
        row.message = r.message;
        row.completion_time_s = r.time_s;
        row.in_order = r.completed;
    } catch (const std::exception &e) {
        row.outcome = "bad-input";
        row.message = e.what();
    }
    return row;
}

std::string fmt_mil(double in) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.6g", in * 1e3);
    return b;
}

} // namespace

std::size_t SweepGrid::size() const {
    std::size_t n = static_cast<std::size_t>(std::max(runs_per_point, 1));
    for (const auto &a : axes) {
        n *= a.values.size();
    }
    return n;
}

std::vector<std::string> SweepGrid::values_of(std::size_t index) const {
    std::size_t rest = index / static_cast<std::size_t>(std::max(runs_per_point, 1));
    std::vector<std::string> v(axes.size());
    for (std::size_t i = axes.size(); i-- > 0;) {
        v[i] = axes[i].values[rest % axes[i].values.size()];
        rest /= axes[i].values.size();
    }
    return v;
}

int SweepGrid::rep_of(std::size_t index) const {
    return static_cast<int>(index % static_cast<std::size_t>(std::max(runs_per_point, 1)));
}

namespace {
// One axis value into `pfr run` arguments: "path" replaces the path, a dotted key is a robot-file
// --set, anything else --KEY VALUE.
void apply_axis(std::vector<std::string> &args, const std::string &key, const std::string &v) {
    if (key == "path" && !args.empty()) {
        args[0] = v;
    } else if (key.find('.') != std::string::npos) {
        args.insert(args.end(), {"--set", key + "=" + v});
    } else {
        args.insert(args.end(), {"--" + key, v});
    }
}
} // namespace

std::vector<std::string> SweepGrid::args_of(std::size_t index) const {
    std::vector<std::string> args = base;
    const auto v = values_of(index);
    for (std::size_t i = 0; i < axes.size(); i++) {
        apply_axis(args, axes[i].key, v[i]);
    }
    if (runs_per_point > 1) {
        args.insert(args.end(), {"--sensor-seed",
                                 std::to_string(seed_from + static_cast<uint64_t>(rep_of(index)))});
    }
    return args;
}

std::vector<std::string> SweepGrid::command_of(std::size_t index) const {
    if (kind == "steps") {
        const auto v = values_of(index);
        std::vector<std::string> c = {"pfr", "step"};
        try {
            const auto [program, size] = parse_step_value(v.at(0));
            const RunOptions o = program_options(program);
            c.insert(c.end(),
                     {"--axis", v.at(1), "--size", short_num(size), "--tick", short_num(o.tick_s),
                      "--sample-divider", std::to_string(o.sample_divider)});
            if (v.size() > 2) {
                c.insert(c.end(), {"--servo", v[2]});
            }
        } catch (const std::exception &) {
            c.insert(c.end(), v.begin(), v.end()); // not runnable: shown as recorded
        }
        return c;
    }
    std::vector<std::string> c = {"pfr", "run"};
    const auto args = args_of(index);
    c.insert(c.end(), args.begin(), args.end());
    return c;
}

RunOptions step_options(const std::string &program, const std::string &servo) {
    RunOptions o = program_options(program);
    if (servo == "ptos") {
        apply_servo_profile(robot::load("cartesian", {"servo.profile=\"ptos\""}), o);
    } else if (servo != "thesis") {
        throw std::invalid_argument("servo \"" + servo + "\": want thesis or ptos");
    }
    return o;
}

SweepGrid steps_grid(const std::vector<std::string> &programs,
                     const std::vector<std::string> &servos) {
    SweepGrid g;
    g.kind = "steps";
    SweepAxis step{"step", {}};
    std::set<std::string> known, wanted(programs.begin(), programs.end());
    for (const auto &t : table_4_2()) {
        known.insert(t.program);
        if (wanted.empty() || wanted.count(t.program) != 0) {
            char b[32];
            std::snprintf(b, sizeof b, "%.17g", t.size_in);
            step.values.push_back(t.program + ":" + b);
        }
    }
    for (const auto &p : programs) {
        if (known.count(p) == 0) {
            throw std::invalid_argument("--program " + p +
                                        ": not a Table 4.2 program (ROBSIM1, ROBSIM2, ROBSIM3, "
                                        "ROBSIM2N)");
        }
    }
    g.axes = {step, {"axis", {"x", "y", "z"}}};
    for (const auto &s : servos) {
        if (s != "thesis" && s != "ptos") {
            throw std::invalid_argument("--servo " + s + ": want thesis or ptos");
        }
    }
    if (!servos.empty()) {
        g.axes.push_back({"servo", servos});
    }
    return g;
}

std::string run_report_dir(std::size_t index) {
    char b[32];
    std::snprintf(b, sizeof b, "runs/%04zu", index);
    return b;
}

nlohmann::json SweepGrid::to_json() const {
    nlohmann::json ax = nlohmann::json::array();
    for (const auto &a : axes) {
        ax.push_back({{"key", a.key}, {"values", a.values}});
    }
    return {{"kind", kind},
            {"base", base},
            {"axes", ax},
            {"runs_per_point", runs_per_point},
            {"seed_from", seed_from},
            {"tolerance_mil", tolerance_mil},
            {"runs", size()}};
}

SweepGrid SweepGrid::from_json(const nlohmann::json &j) {
    SweepGrid g;
    try {
        g.kind = j.at("kind").get<std::string>();
        g.base = j.at("base").get<std::vector<std::string>>();
        for (const auto &a : j.at("axes")) {
            g.axes.push_back(
                {a.at("key").get<std::string>(), a.at("values").get<std::vector<std::string>>()});
        }
        g.runs_per_point = j.at("runs_per_point").get<int>();
        g.seed_from = j.at("seed_from").get<uint64_t>();
        g.tolerance_mil = j.at("tolerance_mil").get<double>();
    } catch (const nlohmann::json::exception &e) {
        throw std::invalid_argument(std::string("not a sweep grid: ") + e.what());
    }
    return g;
}

std::pair<std::size_t, std::size_t> parse_shard(const std::string &spec,
                                                const std::string &option) {
    const auto slash = spec.find('/');
    std::size_t k = 0, n = 0;
    try {
        std::size_t pos = 0;
        if (slash == std::string::npos || slash == 0) {
            throw std::invalid_argument("no K/");
        }
        k = std::stoul(spec.substr(0, slash), &pos);
        if (pos != slash) {
            throw std::invalid_argument("K");
        }
        const std::string ns = spec.substr(slash + 1);
        n = std::stoul(ns, &pos);
        if (pos != ns.size() || ns.empty() || ns[0] == '-' || spec[0] == '-') {
            throw std::invalid_argument("N");
        }
    } catch (const std::exception &) {
        throw std::invalid_argument(option + ": \"" + spec + "\" is not K/N (e.g. 2/4)");
    }
    if (n == 0 || k == 0 || k > n) {
        throw std::invalid_argument(option + ": \"" + spec +
                                    "\": want 1 <= K <= N (the K-th of N shards)");
    }
    return {k, n};
}

void check_grid(const SweepGrid &g, bool run_outputs) {
    if (g.runs_per_point < 1) {
        throw std::invalid_argument("--runs-per-point: must be at least 1");
    }
    check_tolerance_mil(g.tolerance_mil);
    if (g.kind == "steps") {
        for (std::size_t i = 0; i < g.size(); i++) {
            const auto v = g.values_of(i);
            (void)parse_step_value(v.at(0));
            (void)program_options(parse_step_value(v.at(0)).first);
            (void)axis_index(v.at(1));
        }
        return;
    }
    std::set<std::string> seen;
    for (const auto &a : g.axes) {
        if (a.key.empty() || a.key[0] == '-' || forbidden_key(a.key)) {
            throw std::invalid_argument("--set " + a.key + ": not a run option a sweep can vary");
        }
        if (!seen.insert(a.key).second) {
            throw std::invalid_argument("--set " + a.key + ": given twice");
        }
        if (a.values.empty()) {
            throw std::invalid_argument("--set " + a.key + ": no values");
        }
        for (const auto &v : a.values) {
            if (v.empty()) {
                throw std::invalid_argument("--set " + a.key + ": an empty value");
            }
            std::vector<std::string> args = g.base;
            apply_axis(args, a.key, v);
            RunArgs ra;
            try {
                ra = parse_run_args(args);
                (void)load_robot(ra); // robot keys and values are checked by the robot file
            } catch (const std::invalid_argument &e) {
                throw std::invalid_argument("--set " + a.key + "=" + v + ": " + e.what());
            }
            if (!run_outputs && (ra.log != RunArgs{}.log || ra.trace != RunArgs{}.trace)) {
                throw std::invalid_argument(
                    "--log, --trace (" + shell_join(args) +
                    "): they choose a run's own log and trace, which a sweep writes only with "
                    "--run-reports (OUT/runs/NNNN)");
            }
        }
    }
}

std::vector<SweepRow> run_grid(const SweepGrid &g, unsigned jobs, std::size_t shard_k,
                               std::size_t shard_n,
                               const std::function<void(std::size_t, std::size_t)> &progress,
                               const std::string &reports_dir) {
    std::vector<std::size_t> mine;
    for (std::size_t i = 0; i < g.size(); i++) {
        if (i % shard_n == shard_k - 1) {
            mine.push_back(i);
        }
    }
    std::vector<SweepRow> rows(mine.size());
    if (jobs == 0) {
        jobs = std::max(1u, std::thread::hardware_concurrency());
    }
    jobs = std::min<unsigned>(jobs, static_cast<unsigned>(std::max<std::size_t>(mine.size(), 1)));
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> done{0};
    std::mutex mu;
    auto worker = [&] {
        for (std::size_t k = next++; k < mine.size(); k = next++) {
            try {
                rows[k] =
                    g.kind == "steps" ? run_step_row(g, mine[k]) : run_one(g, mine[k], reports_dir);
            } catch (const std::exception &e) {
                // Not the run's outcome but the sweep's failure to record it (e.g. its report
                // directory): still a row, never the end of the sweep.
                rows[k] = SweepRow{};
                rows[k].index = mine[k];
                rows[k].outcome = "error";
                rows[k].message = e.what();
            }
            const std::size_t d = ++done;
            if (progress) {
                std::lock_guard<std::mutex> lock(mu);
                progress(d, mine.size());
            }
        }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < jobs; t++) {
        pool.emplace_back(worker);
    }
    worker();
    for (auto &t : pool) {
        t.join();
    }
    return rows;
}

nlohmann::json sweep_json(const SweepGrid &g, const std::vector<SweepRow> &rows,
                          std::size_t shard_k, std::size_t shard_n) {
    nlohmann::json out;
    out["pfr_sweep"] = kSweepVersion;
    out["grid"] = g.to_json();
    if (shard_n != 1) {
        out["shard"] = std::to_string(shard_k) + "/" + std::to_string(shard_n);
    }
    const bool steps = g.kind == "steps";
    nlohmann::json rs = nlohmann::json::array();
    for (const auto &r : rows) {
        nlohmann::json set = nlohmann::json::object();
        const auto v = g.values_of(r.index);
        for (std::size_t i = 0; i < g.axes.size(); i++) {
            set[g.axes[i].key] = v[i];
        }
        nlohmann::json row = {{"index", r.index}, {"set", set}, {"outcome", r.outcome}};
        if (steps) {
            row["time_s"] = r.completion_time_s;
            row["thesis_s"] = r.thesis_s; // NaN: not in the table (null)
            row["bound_s"] = r.bound_s;   // NaN: not computed (null)
            row["time_over_bound"] =
                r.completion_time_s > 0 ? r.completion_time_s / r.bound_s : NAN;
            row["settle_s"] = r.settle_s; // NaN: never settled (null)
            row["settle_over_bound"] = r.settle_s / r.bound_s;
        } else {
            row["rep"] = g.rep_of(r.index);
            row["verdict"] = r.verdict;
            row["ticks"] = r.ticks;
            row["points"] = r.points;
            row["completion_time_s"] = r.completion_time_s;
            row["peak_path_error_in"] = r.peak_path_error_in;
            row["peak_path_distance_in"] = r.peak_path_distance_in; // NaN: null
            row["rms_path_distance_in"] = r.rms_path_distance_in;
            row["every_waypoint_once_in_order"] = r.in_order;
            row["command_hash"] = r.command_hash;
            if (r.drive_metrics) {
                row["copper_loss_j"] = r.copper_loss_j; // NaN: null
                row["peak_current_a"] = r.peak_current_a;
                row["drive_sign_changes"] = r.drive_sign_changes;
                row["drive_sign_changes_per_s"] = r.drive_sign_changes_per_s;
                row["drive_reversals_per_s"] = r.drive_reversals_per_s; // NaN: null
            }
        }
        if (!r.message.empty()) {
            row["message"] = r.message;
        }
        if (!r.report.empty()) {
            row["report"] = r.report;
        }
        rs.push_back(row);
    }
    out["rows"] = rs;
    return out;
}

std::vector<SweepRow> rows_from_json(const nlohmann::json &j) {
    std::vector<SweepRow> rows;
    try {
        const bool steps = j.at("grid").at("kind") == "steps";
        for (const auto &x : j.at("rows")) {
            SweepRow r;
            r.index = x.at("index").get<std::size_t>();
            r.outcome = x.at("outcome").get<std::string>();
            r.message = x.value("message", std::string());
            r.report = x.value("report", std::string());
            if (steps) {
                r.completion_time_s = x.at("time_s").get<double>();
                r.thesis_s = number_or_nan(x.at("thesis_s"));
                r.bound_s = number_or_nan(x.value("bound_s", nlohmann::json()));
                r.settle_s = number_or_nan(x.value("settle_s", nlohmann::json()));
                r.points = 1;
                r.in_order = r.outcome == "done";
                rows.push_back(r);
                continue;
            }
            r.verdict = x.at("verdict").get<std::string>();
            r.ticks = x.at("ticks").get<uint64_t>();
            r.points = x.at("points").get<std::size_t>();
            r.completion_time_s = x.at("completion_time_s").get<double>();
            r.peak_path_error_in = x.at("peak_path_error_in").get<std::array<double, 3>>();
            r.peak_path_distance_in = number_or_nan(x.at("peak_path_distance_in"));
            r.rms_path_distance_in = number_or_nan(x.at("rms_path_distance_in"));
            r.in_order = x.at("every_waypoint_once_in_order").get<bool>();
            r.command_hash = x.at("command_hash").get<std::string>();
            read_drive_metrics(r, x);
            rows.push_back(r);
        }
    } catch (const nlohmann::json::exception &e) {
        throw std::invalid_argument(std::string("not a sweep's rows: ") + e.what());
    }
    return rows;
}

std::string sweep_csv(const SweepGrid &g, const std::vector<SweepRow> &rows) {
    std::ostringstream o;
    const bool steps = g.kind == "steps";
    o << "index";
    for (const auto &a : g.axes) {
        o << "," << a.key;
    }
    if (steps) {
        o << ",outcome,time_s,thesis_s,deviation_pct,bound_s,time_over_bound,settle_s,"
             "settle_over_bound\n";
    } else {
        o << ",rep,outcome,verdict,ticks,points,completion_time_s,peak_x_mil,peak_y_mil,"
             "peak_z_mil,peak_distance_mil,rms_distance_mil,every_waypoint_once_in_order,"
             "command_hash,copper_loss_x_j,copper_loss_y_j,copper_loss_z_j,peak_current_x_a,"
             "peak_current_y_a,peak_current_z_a,sign_changes_x,sign_changes_y,sign_changes_z,"
             "sign_changes_x_per_s,sign_changes_y_per_s,sign_changes_z_per_s,reversals_x_per_s,"
             "reversals_y_per_s,reversals_z_per_s\n";
    }
    auto g6 = [](double v) {
        char t[32];
        std::snprintf(t, sizeof(t), "%.6g", v);
        return std::string(std::isfinite(v) ? t : "");
    };
    for (const auto &r : rows) {
        o << r.index;
        for (const auto &v : g.values_of(r.index)) {
            o << "," << v;
        }
        if (steps) {
            const double dev = 100.0 * (r.completion_time_s - r.thesis_s) / r.thesis_s;
            o << "," << r.outcome << "," << g6(r.completion_time_s) << "," << g6(r.thesis_s) << ","
              << g6(r.completion_time_s > 0 ? dev : NAN) << "," << g6(r.bound_s) << ","
              << g6(r.completion_time_s > 0 ? r.completion_time_s / r.bound_s : NAN) << ","
              << g6(r.settle_s) << "," << g6(r.settle_s / r.bound_s) << "\n";
            continue;
        }
        o << "," << g.rep_of(r.index) << "," << r.outcome << "," << r.verdict << "," << r.ticks
          << "," << r.points << "," << g6(r.completion_time_s) << ","
          << fmt_mil(r.peak_path_error_in[0]) << "," << fmt_mil(r.peak_path_error_in[1]) << ","
          << fmt_mil(r.peak_path_error_in[2]) << "," << g6(r.peak_path_distance_in * 1e3) << ","
          << g6(r.rms_path_distance_in * 1e3) << "," << (r.in_order ? "true" : "false") << ","
          << r.command_hash;
        for (const auto *v : {&r.copper_loss_j, &r.peak_current_a}) {
            for (std::size_t k = 0; k < 3; k++) {
                o << "," << (r.drive_metrics ? g6((*v)[k]) : "");
            }
        }
        for (std::size_t k = 0; k < 3; k++) {
            o << "," << (r.drive_metrics ? std::to_string(r.drive_sign_changes[k]) : "");
        }
        for (std::size_t k = 0; k < 3; k++) {
            o << "," << (r.drive_metrics ? g6(r.drive_sign_changes_per_s[k]) : "");
        }
        for (std::size_t k = 0; k < 3; k++) {
            o << "," << (r.drive_metrics ? g6(r.drive_reversals_per_s[k]) : "");
        }
        o << "\n";
    }
    return o.str();
}

nlohmann::json merge_sweeps(const std::vector<nlohmann::json> &shards,
                            const std::vector<std::string> &names) {
    if (shards.empty()) {
        throw std::invalid_argument("pfr sweep merge: no shard directories");
    }
    nlohmann::json grid;
    std::size_t n_expected = 0;
    std::vector<SweepRow> all;
    std::set<std::string> seen_shards;
    std::string metrics_from; // the first shard with rows, and whether they had drive metrics
    bool metrics = true;
    for (std::size_t s = 0; s < shards.size(); s++) {
        const auto &j = shards[s];
        const std::string &name = names.at(s);
        if (!j.is_object() || j.value("pfr_sweep", 0) != kSweepVersion) {
            throw std::invalid_argument(name + ": not a pfr sweep.json of format version " +
                                        std::to_string(kSweepVersion));
        }
        if (s == 0) {
            grid = j.at("grid");
            const auto sh = parse_shard(j.value("shard", std::string("1/1")), name + ": shard");
            n_expected = sh.second;
        } else if (j.at("grid") != grid) {
            throw std::invalid_argument(name + ": another grid than " + names[0] +
                                        "'s (kind, base arguments, axes or runs differ)");
        }
        const std::string spec = j.value("shard", std::string("1/1"));
        const auto sh = parse_shard(spec, name + ": shard");
        if (sh.second != n_expected) {
            throw std::invalid_argument(name + ": shard " + spec + " of another split than " +
                                        names[0] + "'s (1/" + std::to_string(n_expected) + "..)");
        }
        if (!seen_shards.insert(spec).second) {
            throw std::invalid_argument(name + ": shard " + spec + " given twice");
        }
        const auto rows = rows_from_json(j);
        // A shard from a pfr before the drive metrics beside one after: its rows would lack them
        // and the merge would be neither sweep. Refused (rerun it, or merge old shards alone).
        if (j.at("grid").value("kind", std::string()) != "steps" && !rows.empty()) {
            if (metrics_from.empty()) {
                metrics_from = name;
                metrics = rows.front().drive_metrics;
            }
            for (const auto &r : rows) {
                if (r.drive_metrics != metrics) {
                    const std::string &without = metrics ? name : metrics_from;
                    const std::string &with = metrics ? metrics_from : name;
                    throw std::invalid_argument(
                        without +
                        ": rows without copper_loss_j, peak_current_a and "
                        "drive_sign_changes (a sweep.json of a pfr before them) beside " +
                        with + "'s with them: merge shards of one pfr (rerun the older)");
                }
            }
        }
        all.insert(all.end(), rows.begin(), rows.end());
    }
    if (seen_shards.size() != n_expected) {
        std::string missing;
        for (std::size_t k = 1; k <= n_expected; k++) {
            const std::string spec = std::to_string(k) + "/" + std::to_string(n_expected);
            if (seen_shards.count(spec) == 0) {
                missing += (missing.empty() ? "" : ", ") + spec;
            }
        }
        throw std::invalid_argument("pfr sweep merge: missing shard(s) " + missing);
    }
    const SweepGrid g = SweepGrid::from_json(grid);
    std::sort(all.begin(), all.end(),
              [](const SweepRow &a, const SweepRow &b) { return a.index < b.index; });
    for (std::size_t i = 0; i < all.size(); i++) {
        if (all[i].index != i || i >= g.size()) {
            throw std::invalid_argument("pfr sweep merge: run " + std::to_string(i) +
                                        " is missing or duplicated in the shards");
        }
    }
    if (all.size() != g.size()) {
        throw std::invalid_argument("pfr sweep merge: " + std::to_string(all.size()) + " runs, " +
                                    "the grid has " + std::to_string(g.size()));
    }
    return sweep_json(g, all);
}

VmiiResult find_vmii(const std::vector<std::string> &base, double error_in, double lo, double hi,
                     double resolution,
                     const std::function<void(const std::string &, const SweepRow &)> &on_run,
                     double tolerance_mil) {
    if (!(lo > 0 && lo < hi)) {
        throw std::invalid_argument("--lo, --hi: want 0 < lo < hi");
    }
    if (!(resolution > 0) || !(error_in > 0)) {
        throw std::invalid_argument("--resolution, --error: want positive numbers");
    }
    VmiiResult out;
    out.grid.kind = "vmii";
    out.grid.base = base;
    out.grid.tolerance_mil = tolerance_mil;
    std::vector<std::string> tried;
    auto ok_at = [&](double t) {
        char b[32];
        std::snprintf(b, sizeof b, "%.10g", t); // exact for the bisection's dyadic steps
        SweepGrid one = out.grid;
        one.axes = {{"interval", {b}}};
        check_grid(one);
        SweepRow row = run_grid(one, 1).at(0);
        row.index = out.rows.size();
        tried.push_back(b);
        out.rows.push_back(row);
        const double peak =
            *std::max_element(row.peak_path_error_in.begin(), row.peak_path_error_in.end());
        if (on_run) {
            on_run(b, row);
        }
        return row.outcome == "done" && row.in_order && peak < error_in;
    };
    // The error grows as the interval shrinks (the arm falls behind the points): the shortest
    // interval under the bound, assuming that monotony between lo and hi.
    if (!ok_at(hi)) {
        out.interval_s = -1.0; // even the slowest interval is over the bound
    } else if (ok_at(lo)) {
        out.interval_s = lo;
    } else {
        while (hi - lo > resolution) {
            const double mid = 0.5 * (lo + hi);
            (ok_at(mid) ? hi : lo) = mid;
        }
        out.interval_s = hi;
    }
    out.lo = lo;
    out.hi = hi;
    out.grid.axes = {{"interval", tried}};
    return out;
}

SweepProgress::SweepProgress(std::string what, bool quiet)
    : what_(std::move(what)), quiet_(quiet), tty_(isatty(2) != 0), t0_(now_s()) {}

void SweepProgress::operator()(std::size_t done, std::size_t total) {
    if (quiet_ || total == 0) {
        return;
    }
    const double t = now_s() - t0_;
    const double eta =
        done > 0 ? t * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
    const int pct = static_cast<int>(100 * done / total);
    if (tty_) {
        const int w = 30, fill = static_cast<int>(w * done / total);
        std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% %zu/%zu ETA %.0f s ", what_.c_str(), fill,
                     "##############################", w - fill, "", pct, done, total, eta);
        if (done == total) {
            std::fprintf(stderr, "\n");
        }
    } else if (t - last_ >= 5.0 || done == total) {
        std::fprintf(stderr, "%s: %zu/%zu runs (%d%%), %.1f s, ETA %.0f s\n", what_.c_str(), done,
                     total, pct, t, eta);
        last_ = t;
    }
}

} // namespace pfr::run
