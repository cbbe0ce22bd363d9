// Sweeps: the grid, parallel SIL runs, sweep.json / sweep.csv, shards and their merge.
// SPDX-License-Identifier: MIT
#include "pfr/run/sweep.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "pfr/run/args.hpp"
#include "pfr/run/outputs.hpp"
#include "pfr/run/sil.hpp"

namespace pfr::run {

namespace {

// The format of sweep.json; merge refuses shards of another.
constexpr int kSweepVersion = 1;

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

SweepRow run_one(const SweepGrid &g, std::size_t index) {
    SweepRow row;
    row.index = index;
    RunSpec spec;
    try {
        RunArgs a = parse_run_args(g.args_of(index));
        a.run_id = 1; // SIL: no bus, and the id must not make rows differ
        spec = make_spec(a);
    } catch (const std::exception &e) {
        row.outcome = "bad-input";
        row.message = e.what();
        return row;
    }
    row.points = spec.waypoints_in.size();
    Session s(spec);
    const RunResult r = run_sil(s);
    row.outcome = to_string(r.outcome);
    row.message = r.message;
    row.ticks = r.ticks;
    row.command_hash = hash_hex(r.command_hash);
    const auto &adv = s.trace().advances;
    row.in_order = adv.size() == row.points;
    for (std::size_t i = 0; i < adv.size(); i++) {
        row.in_order = row.in_order && adv[i].index == i;
        for (std::size_t j = 0; j < 3; j++) {
            row.peak_path_error_in[j] = std::max(
                row.peak_path_error_in[j], std::fabs(adv[i].waypoint_in[j] - adv[i].tip_in[j]));
        }
    }
    row.completion_time_s = row.in_order && !adv.empty() ? adv.back().t : -1.0;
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

nlohmann::json SweepGrid::to_json() const {
    nlohmann::json ax = nlohmann::json::array();
    for (const auto &a : axes) {
        ax.push_back({{"key", a.key}, {"values", a.values}});
    }
    return {
        {"kind", kind},           {"base", base},  {"axes", ax}, {"runs_per_point", runs_per_point},
        {"seed_from", seed_from}, {"runs", size()}};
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

void check_grid(const SweepGrid &g) {
    if (g.runs_per_point < 1) {
        throw std::invalid_argument("--runs-per-point: must be at least 1");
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
            try {
                const RunArgs ra = parse_run_args(args);
                (void)load_robot(ra); // robot keys and values are checked by the robot file
            } catch (const std::invalid_argument &e) {
                throw std::invalid_argument("--set " + a.key + "=" + v + ": " + e.what());
            }
        }
    }
}

std::vector<SweepRow> run_grid(const SweepGrid &g, unsigned jobs, std::size_t shard_k,
                               std::size_t shard_n,
                               const std::function<void(std::size_t, std::size_t)> &progress) {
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
            rows[k] = run_one(g, mine[k]);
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
    nlohmann::json rs = nlohmann::json::array();
    for (const auto &r : rows) {
        nlohmann::json set = nlohmann::json::object();
        const auto v = g.values_of(r.index);
        for (std::size_t i = 0; i < g.axes.size(); i++) {
            set[g.axes[i].key] = v[i];
        }
        nlohmann::json row = {
            {"index", r.index},
            {"set", set},
            {"rep", g.rep_of(r.index)},
            {"outcome", r.outcome},
            {"ticks", r.ticks},
            {"points", r.points},
            {"completion_time_s", r.completion_time_s},
            {"peak_path_error_in", r.peak_path_error_in},
            {"every_waypoint_once_in_order", r.in_order},
            {"command_hash", r.command_hash},
        };
        if (!r.message.empty()) {
            row["message"] = r.message;
        }
        rs.push_back(row);
    }
    out["rows"] = rs;
    return out;
}

std::vector<SweepRow> rows_from_json(const nlohmann::json &j) {
    std::vector<SweepRow> rows;
    try {
        for (const auto &x : j.at("rows")) {
            SweepRow r;
            r.index = x.at("index").get<std::size_t>();
            r.outcome = x.at("outcome").get<std::string>();
            r.message = x.value("message", std::string());
            r.ticks = x.at("ticks").get<uint64_t>();
            r.points = x.at("points").get<std::size_t>();
            r.completion_time_s = x.at("completion_time_s").get<double>();
            r.peak_path_error_in = x.at("peak_path_error_in").get<std::array<double, 3>>();
            r.in_order = x.at("every_waypoint_once_in_order").get<bool>();
            r.command_hash = x.at("command_hash").get<std::string>();
            rows.push_back(r);
        }
    } catch (const nlohmann::json::exception &e) {
        throw std::invalid_argument(std::string("not a sweep's rows: ") + e.what());
    }
    return rows;
}

std::string sweep_csv(const SweepGrid &g, const std::vector<SweepRow> &rows) {
    std::ostringstream o;
    o << "index";
    for (const auto &a : g.axes) {
        o << "," << a.key;
    }
    o << ",rep,outcome,ticks,points,completion_time_s,peak_x_mil,peak_y_mil,peak_z_mil,"
         "every_waypoint_once_in_order,command_hash\n";
    for (const auto &r : rows) {
        o << r.index;
        for (const auto &v : g.values_of(r.index)) {
            o << "," << v;
        }
        char t[32];
        std::snprintf(t, sizeof(t), "%.6g", r.completion_time_s);
        o << "," << g.rep_of(r.index) << "," << r.outcome << "," << r.ticks << "," << r.points
          << "," << t << "," << fmt_mil(r.peak_path_error_in[0]) << ","
          << fmt_mil(r.peak_path_error_in[1]) << "," << fmt_mil(r.peak_path_error_in[2]) << ","
          << (r.in_order ? "true" : "false") << "," << r.command_hash << "\n";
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
