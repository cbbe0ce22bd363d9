// summary.json and trace.csv.
// SPDX-License-Identifier: MIT
#include "pfr/run/outputs.hpp"

#include "pfr/common/atomic_write.hpp"

#include <charconv>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <unistd.h>
#include <vector>

#include "pfr/report/figures.hpp"
#include "pfr/report/render.hpp"

namespace pfr::run {

namespace {

// The MCU's counters from its last status, and what one ctl_tick cost on it. A board counts its
// processor clock; under QEMU with -icount shift=N a count is 2^N ns of virtual time per
// instruction seen through that clock, so instructions = counts * (1e9 / counter_hz) / 2^N.
void add_mcu(nlohmann::json &j, const LogContents &log, const RunMeta &meta) {
    if (!log.have_status) {
        return;
    }
    const auto &st = log.last_status;
    nlohmann::json m = {{"ticks", st.ticks},
                        {"watchdog_trips", st.watchdog_trips},
                        {"rx_rejected", st.rx_rejected},
                        {"rx_stale", st.rx_stale},
                        {"link_bad_frames",
                         {{"crc", st.link_bad[0]},
                          {"cobs", st.link_bad[1]},
                          {"too_long", st.link_bad[2]},
                          {"too_short", st.link_bad[3]},
                          {"channel", st.link_bad[4]}}},
                        {"link_rx_lost", st.link_rx_lost}};
    if (st.counter_hz > 0 && st.tick_cycles_n > 0) {
        const double mean =
            static_cast<double>(st.tick_cycles_sum) / static_cast<double>(st.tick_cycles_n);
        m["tick_counts"] = {{"counter_hz", st.counter_hz},
                            {"max", st.tick_cycles_max},
                            {"mean", mean},
                            {"n", st.tick_cycles_n}};
        const int shift = meta.bridge.is_object() ? meta.bridge.value("icount_shift", -1) : -1;
        double scale = 1.0;
        std::string counted_as = "processor cycles (the board's SysTick)";
        if (shift >= 0) {
            scale = 1e9 / static_cast<double>(st.counter_hz) / std::ldexp(1.0, shift);
            counted_as = "guest instructions (QEMU -icount shift=" + std::to_string(shift) +
                         "); a Cortex-M3 takes more cycles than instructions (README: PIL)";
        }
        // The LM3S6965 at its 50 MHz maximum: the share of one control tick the tick takes.
        const double budget = 50e6 * log.trace.tick_s;
        const double max = static_cast<double>(st.tick_cycles_max) * scale;
        j["mcu_cycles_per_tick"] = {
            {"mean", mean * scale},
            {"max", max},
            {"counted_as", counted_as},
            {"tick_s", log.trace.tick_s},
            {"fraction_of_tick_at_50mhz_max", budget > 0 ? max / budget : 0.0},
            {"fraction_of_tick_at_50mhz_mean", budget > 0 ? mean * scale / budget : 0.0}};
    }
    j["mcu"] = m;
}

// "%.3g" of a value in mil: what a person compares with a tolerance of a few mil.
std::string mil3(double mil) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.3g", mil);
    return b;
}

// The distance from the tip to the desired path over every tick (inches): peak, when, RMS.
// Samples whose tip is not finite are left out; none left: NaN.
struct PathDistance {
    double peak_in = NAN;
    double peak_t_s = NAN;
    double rms_in = NAN;
};

PathDistance path_distance(const Trace &tr) {
    const std::vector<double> d = pfr::report::tip_path_distances(tr);
    PathDistance r;
    double sum2 = 0.0;
    size_t n = 0;
    for (size_t i = 0; i < d.size(); i++) {
        if (std::isnan(d[i])) {
            continue;
        }
        if (n == 0 || d[i] > r.peak_in) {
            r.peak_in = d[i];
            r.peak_t_s = tr.samples[i].t;
        }
        sum2 += d[i] * d[i];
        n++;
    }
    if (n > 0) {
        r.rms_in = std::sqrt(sum2 / static_cast<double>(n));
    }
    return r;
}

// A per-joint value of the run record (options_json, written since the provenance of Issue 12):
// section "motors", key "r_ohm" (the armature resistance, ohm), or "servo", "vsat_v"; nullopt
// when the record has none (an older log, or a run made without a robot file) or not three finite
// values >= 0. No guess: Table 3.1's 0.91 ohm is the thesis' only motor, but a robot file or --set
// may have changed it.
std::optional<Vec3> recorded_vec3(const nlohmann::json &cfg, const char *section, const char *key) {
    if (!cfg.is_object() || !cfg.contains(section) || !cfg[section].is_object()) {
        return std::nullopt;
    }
    const auto &r = cfg[section].value(key, nlohmann::json());
    if (!r.is_array() || r.size() != 3) {
        return std::nullopt;
    }
    Vec3 out{};
    for (size_t j = 0; j < 3; j++) {
        if (!r[j].is_number() || !std::isfinite(r[j].get<double>()) || r[j].get<double>() < 0) {
            return std::nullopt;
        }
        out[j] = r[j].get<double>();
    }
    return out;
}

// The drive's cost and chatter per joint over the trace (see make_summary).
struct DriveMetrics {
    Vec3 copper_loss_j{NAN, NAN, NAN};  // NaN: R unknown
    Vec3 peak_current_a{NAN, NAN, NAN}; // NaN: no samples
    std::array<uint64_t, 3> sign_changes{0, 0, 0};
    std::array<uint64_t, 3> reversals{0, 0, 0}; // through the +-1 % VSAT band
    bool have_reversals = false;                // VSAT known
};

// Counts one more in `count` when v lies beyond +-band on the other side than the last v that did
// (`last`: -1, 0 before any, +1); v inside the band changes nothing.
void count_reversal(double v, double band, int &last, uint64_t &count) {
    const int side = v > band ? 1 : (v < -band ? -1 : 0);
    if (side != 0) {
        if (last != 0 && side != last) {
            count++;
        }
        last = side;
    }
}

// Rectangle rule, left point: a sample's current holds from its tick to the next sample's (the
// last's: to `ticks`), so with every tick sampled (a plant's log; a sweep's in-memory trace up to
// its cap) each tick adds I(t_k)^2 R dt, dt = tick_s, over exactly [0, ticks * tick_s). A trace
// with gaps or decimated counts each sample for the ticks it stands for. I is the armature current
// at the tick's start (TraceSample::current_a, before the plant integrates that tick); A^2 ohm s
// = J. Sign changes: a tick whose drive voltage is non-zero and of the other sign than the last
// non-zero one (+, 0, - is one change), among the samples.
// Reversals: the same with a band, a tick with V > h after the last V beyond the band was < -h, or
// the reverse, h = 1 % of the joint's VSAT: the drive switching between the rails (the thesis'
// chatter) counts each time; a linear loop's dither of a few LSB around 0 V does not.
DriveMetrics drive_metrics(const Trace &tr, uint64_t ticks, const std::optional<Vec3> &r_ohm,
                           const std::optional<Vec3> &vsat) {
    DriveMetrics m;
    std::array<double, 3> i2_ticks{0, 0, 0}; // sum of I^2 x ticks held, A^2
    std::array<int, 3> last_sign{0, 0, 0}, last_side{0, 0, 0};
    m.have_reversals = vsat.has_value();
    const Vec3 band = vsat ? Vec3{0.01 * (*vsat)[0], 0.01 * (*vsat)[1], 0.01 * (*vsat)[2]}
                           : Vec3{INFINITY, INFINITY, INFINITY};
    const size_t n = tr.samples.size();
    for (size_t i = 0; i < n; i++) {
        const TraceSample &s = tr.samples[i];
        const uint64_t until = i + 1 < n ? tr.samples[i + 1].tick : std::max(ticks, s.tick + 1);
        const double held = until > s.tick ? static_cast<double>(until - s.tick) : 0.0;
        for (size_t j = 0; j < 3; j++) {
            const double cur = s.current_a[j];
            i2_ticks[j] += cur * cur * held;
            const double mag = std::fabs(cur);
            if (std::isnan(m.peak_current_a[j]) || mag > m.peak_current_a[j]) {
                m.peak_current_a[j] = mag;
            }
            // A sign change is a reversal through a band of 0 V.
            count_reversal(s.volt[j], 0.0, last_sign[j], m.sign_changes[j]);
            count_reversal(s.volt[j], band[j], last_side[j], m.reversals[j]);
        }
    }
    if (r_ohm) {
        for (size_t j = 0; j < 3; j++) {
            m.copper_loss_j[j] = i2_ticks[j] * (*r_ohm)[j] * tr.tick_s;
        }
    }
    return m;
}

// The verdict (see make_summary in outputs.hpp).
nlohmann::json verdict(const LogContents &log, const RunMeta &meta,
                       const std::array<double, 3> &peak_in, const PathDistance &dist) {
    const double tol = meta.tolerance_mil;
    std::vector<std::string> reasons;
    std::vector<std::string> warnings;
    if (meta.outcome != "done") {
        reasons.push_back("the run did not complete: outcome " + meta.outcome +
                          (meta.message.empty() ? std::string() : " (" + meta.message + ")"));
    }
    const size_t n = log.trace.waypoints_in.size();
    size_t first_wrong = 0;
    while (first_wrong < log.done_order.size() && log.done_order[first_wrong] == first_wrong) {
        first_wrong++;
    }
    if (first_wrong < log.done_order.size()) {
        reasons.push_back("waypoint " + std::to_string(log.done_order[first_wrong]) +
                          " was done in place " + std::to_string(first_wrong) +
                          ": not every waypoint once in order");
    } else if (log.done_order.size() != n) {
        // A log missing ticks cannot show the waypoints done in them: say so, not that the run
        // left them undone (its outcome above is the run's own, from PFR_RUN_END).
        reasons.push_back("only " + std::to_string(log.done_order.size()) + " of " +
                          std::to_string(n) +
                          (log.gap_ticks > 0 ? " waypoints are done in the log, which misses " +
                                                   std::to_string(log.gap_ticks) + " ticks (below)"
                                             : std::string(" waypoints were done")));
    }
    for (size_t j = 0; j < 3; j++) {
        const double mil = peak_in[j] * 1e3;
        if (mil > tol) {
            reasons.push_back(std::string("path error at waypoint advances on ") + "XYZ"[j] +
                              " reaches " + mil3(mil) + " mil, more than the tolerance " +
                              mil3(tol) + " mil");
        }
    }
    // Not a fail: the thesis judges the path at advances; between them the bang-bang servo
    // chatters about the reference by design (the demo circle: 4.36 mil against 0.712 at
    // advances). Shown so nobody takes the at-advance figure for the worst case.
    if (dist.peak_in * 1e3 > tol) {
        char t[32];
        std::snprintf(t, sizeof(t), "%.4g", dist.peak_t_s);
        warnings.push_back("between advances the tip is up to " + mil3(dist.peak_in * 1e3) +
                           " mil from the desired path (at t = " + t +
                           " s), more than the tolerance " + mil3(tol) +
                           " mil; this does not fail the run: the criterion is the error at "
                           "waypoint advances");
    }
    if (log.skipped_events > 0) {
        warnings.push_back(std::to_string(log.skipped_events) +
                           " event(s) of the log were skipped as damaged (the first: " +
                           log.first_skipped + "): the figures leave them out");
    }
    if (log.gap_ticks > 0) {
        std::string what =
            "the log misses " + std::to_string(log.gap_ticks) + " ticks' command or truth";
        if (log.tail_ticks > 0) {
            what += (log.tail_ticks == log.gap_ticks ? ": the run's last " : ", the run's last ") +
                    std::to_string(log.tail_ticks) +
                    (log.tail_ticks == log.gap_ticks ? "" : " among them") +
                    " (the log ends before the run did)";
        }
        warnings.push_back(what +
                           "; a recording of the bus that lost messages, or a damaged copy: "
                           "the command hash, the trace and the waypoints done there are not in "
                           "it; the plant's own run.lcmlog has every tick");
    }
    return {{"result", reasons.empty() ? "pass" : "fail"},
            {"criterion", "the run done, every waypoint done once in order, and at every waypoint "
                          "advance |waypoint - tip| <= tolerance_mil on each axis (the thesis' "
                          "path error and accuracy goal: Goodway 1987, Ch. VI.D)"},
            {"reasons", reasons},
            {"warnings", warnings}};
}

} // namespace

void check_tolerance_mil(double mil, const std::string &option) {
    if (!(std::isfinite(mil) && mil > 0.0)) {
        char b[40];
        std::snprintf(b, sizeof(b), "%g", mil);
        throw std::invalid_argument(option + ": must be a finite number of mil > 0, not " + b);
    }
}

nlohmann::json read_bridge_stats(const std::string &path) {
    std::ifstream f(path);
    if (!f) {
        return nullptr;
    }
    auto j = nlohmann::json::parse(f, nullptr, false);
    return j.is_object() ? j : nlohmann::json(nullptr);
}

nlohmann::json make_summary(const LogContents &log, const RunMeta &meta) {
    const auto &tr = log.trace;
    std::array<double, 3> peak{0, 0, 0};
    std::array<double, 3> peak_q{0, 0, 0};
    std::array<double, 3> peak_model{0, 0, 0};
    std::array<double, 3> max_step{0, 0, 0};
    for (size_t i = 1; i < tr.waypoints_q.size(); i++) {
        for (size_t j = 0; j < 3; j++) {
            max_step[j] =
                std::max(max_step[j], std::fabs(tr.waypoints_q[i][j] - tr.waypoints_q[i - 1][j]));
        }
    }
    for (const auto &a : tr.advances) {
        for (size_t j = 0; j < 3; j++) {
            peak[j] = std::max(peak[j], std::fabs(a.waypoint_in[j] - a.tip_in[j]));
            peak_q[j] = std::max(peak_q[j], std::fabs(a.waypoint_q[j] - a.joint_q[j]));
            peak_model[j] = std::max(peak_model[j], std::fabs(a.waypoint_q[j] - a.model_q[j]));
        }
    }
    bool in_order = log.done_order.size() == tr.waypoints_in.size();
    for (size_t i = 0; in_order && i < log.done_order.size(); i++) {
        in_order = log.done_order[i] == i;
    }
    double completion = -1.0;
    if (!tr.advances.empty() && in_order) {
        completion = tr.advances.back().t;
    }
    const double sim_s = static_cast<double>(log.ticks) * tr.tick_s;
    nlohmann::json j;
    j["mode"] = meta.mode;
    j["path"] = log.info.path;
    j["robot"] = log.info.robot;
    const auto cfg = nlohmann::json::parse(log.info.options_json, nullptr, false);
    j["dynamics"] = cfg.is_object() ? cfg.value("dynamics", std::string("?")) : "?";
    j["points"] = tr.waypoints_in.size();
    j["ticks"] = log.ticks;
    j["outcome"] = meta.outcome;
    if (!meta.message.empty()) {
        j["message"] = meta.message;
    }
    j["completion_time_s"] = completion;
    j["simulated_time_s"] = sim_s;
    j["peak_path_error_in"] = peak; // tip space: direct conversion vs simulated, at advances
    j["peak_path_error_mil"] = {peak[0] * 1e3, peak[1] * 1e3, peak[2] * 1e3};
    // Every tick, not only at advances: the distance to the polyline of the desired path (the
    // path error figure's lower panel). NaN (JSON null) when no tip sample was finite.
    const PathDistance dist = path_distance(tr);
    j["peak_path_distance_in"] = dist.peak_in;
    j["peak_path_distance_mil"] = dist.peak_in * 1e3;
    j["peak_path_distance_t_s"] = dist.peak_t_s;
    j["rms_path_distance_in"] = dist.rms_in;
    j["rms_path_distance_mil"] = dist.rms_in * 1e3;
    j["tolerance_mil"] = meta.tolerance_mil;
    j["verdict"] = verdict(log, meta, peak, dist);
    j["peak_joint_error_rad"] = peak_q; // waypoint - motor angle at advances
    // The thesis' Path Error (Ch. VII.D, CERR): waypoint - the computer model at advances.
    j["peak_joint_error_model_rad"] = peak_model;
    // The largest step between consecutive joint waypoints (not counting the move from the start).
    j["max_joint_step_rad"] = max_step;
    // The drive per joint: I^2 R over every tick (J; R the motors the run record names, null per
    // joint when it names none), the peak |I| (A), and the drive voltage's sign changes (the
    // bang-bang servo's chatter), also per second of simulated time. See drive_metrics.
    const DriveMetrics dm = drive_metrics(tr, log.ticks, recorded_vec3(cfg, "motors", "r_ohm"),
                                          recorded_vec3(cfg, "servo", "vsat_v"));
    j["copper_loss_j"] = dm.copper_loss_j;
    j["peak_current_a"] = dm.peak_current_a;
    j["drive_sign_changes"] = dm.sign_changes;
    nlohmann::json per_s = nlohmann::json::array();
    for (size_t k = 0; k < 3; k++) {
        per_s.push_back(sim_s > 0 ? static_cast<double>(dm.sign_changes[k]) / sim_s : NAN);
    }
    j["drive_sign_changes_per_s"] = per_s;
    // The same through a band of +-1 % VSAT (null without the servo's VSAT in the record): the
    // switching between the rails that costs copper and excites the mechanism, not a linear
    // loop's dither around 0 V.
    nlohmann::json rev = nlohmann::json::array(), rev_s = nlohmann::json::array();
    for (size_t k = 0; k < 3; k++) {
        rev.push_back(dm.have_reversals ? nlohmann::json(dm.reversals[k]) : nlohmann::json());
        rev_s.push_back(dm.have_reversals && sim_s > 0
                            ? nlohmann::json(static_cast<double>(dm.reversals[k]) / sim_s)
                            : nlohmann::json());
    }
    j["drive_reversals"] = rev;
    j["drive_reversals_per_s"] = rev_s;
    j["every_waypoint_once_in_order"] = in_order;
    j["waypoints_done"] = log.done_order.size();
    j["wall_time_s"] = meta.wall_time_s;
    j["real_time_factor"] = meta.wall_time_s > 0 ? sim_s / meta.wall_time_s : 0.0;
    j["command_hash"] = hash_hex(log.command_hash);
    if (meta.plant_hash != 0 && meta.plant_hash != log.command_hash) {
        j["plant_command_hash"] = hash_hex(meta.plant_hash); // should never differ
    }
    j["final_state"] = log.final_state;
    add_mcu(j, log, meta);
    if (!meta.bridge.is_null()) {
        j["bridge"] = meta.bridge;
    }
    if (!meta.link.is_null()) {
        j["link"] = meta.link;
    }
    j["log_events"] = log.events;
    if (log.gap_ticks > 0) {
        j["log_gap_ticks"] = log.gap_ticks; // a lossy recording: see LogContents::gap_ticks
        if (log.tail_ticks > 0) {
            j["log_tail_ticks"] = log.tail_ticks; // of them, after the log's last tick
        }
    }
    if (log.skipped_events > 0) {
        j["log_skipped_events"] = log.skipped_events; // damaged events: LogContents
        j["log_first_skipped"] = log.first_skipped;
    }
    j["config"] = cfg;
    return j;
}

void prepare_output_dir(const std::string &dir, const std::string &option) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (!std::filesystem::is_directory(dir)) {
        throw std::invalid_argument(option + ": cannot create directory " + dir +
                                    (ec ? ": " + ec.message() : std::string()));
    }
    // Permissions alone do not tell (root, read-only mounts, /proc): try a file.
    const std::string probe = dir + "/.pfr-write-test." + std::to_string(getpid());
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0) {
        throw std::invalid_argument(option + ": cannot write in " + dir + ": " +
                                    std::strerror(errno));
    }
    ::close(fd);
    std::remove(probe.c_str());
}

const std::vector<std::string> &run_file_names() {
    static const std::vector<std::string> names{"run.lcmlog", "trace.csv", "summary.json",
                                                "plant.json", "pil.json"};
    return names;
}

std::vector<std::string> prepare_run_dir(const std::string &dir, const std::string &option) {
    namespace fs = std::filesystem;
    std::vector<std::string> known = run_file_names();
    for (const std::string &n : pfr::report::report_file_names()) {
        known.push_back(n);
    }
    // A name we write, or its temporary (EventLogWriter and write_file_atomic: .part; the
    // report's: .tmp).
    auto ours = [&known](std::string name) {
        for (const char *suffix : {".part", ".tmp"}) {
            const std::string sfx = suffix;
            if (name.size() > sfx.size() &&
                name.compare(name.size() - sfx.size(), sfx.size(), sfx) == 0) {
                name.resize(name.size() - sfx.size());
                break;
            }
        }
        return std::find(known.begin(), known.end(), name) != known.end();
    };
    std::error_code ec;
    std::vector<std::string> remove;
    std::vector<std::string> foreign;
    if (fs::is_directory(dir, ec)) {
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
            if (it->is_directory(ec)) {
                continue; // another run's directory, a report rendered into a subdirectory
            }
            const std::string name = it->path().filename().string();
            if (name.rfind(".pfr-write-test.", 0) == 0) {
                continue; // prepare_output_dir's probe, left by a crash: not a reason to refuse
            }
            (ours(name) ? remove : foreign).push_back(name);
        }
        if (ec) {
            throw std::invalid_argument(option + ": cannot list " + dir + ": " + ec.message());
        }
    }
    std::sort(remove.begin(), remove.end());
    std::sort(foreign.begin(), foreign.end());
    const bool pfr_run = std::any_of(remove.begin(), remove.end(), [](const std::string &n) {
        return n == "summary.json" || n == "run.lcmlog" || n == "run.lcmlog.part";
    });
    if (!pfr_run && !(remove.empty() && foreign.empty())) {
        const std::string &example = foreign.empty() ? remove.front() : foreign.front();
        throw std::invalid_argument(option + ": " + dir + " is not empty (" + example +
                                    (remove.size() + foreign.size() > 1 ? ", ..." : "") +
                                    ") and is not a pfr run's directory (no summary.json or "
                                    "run.lcmlog): give a new or empty directory");
    }
    prepare_output_dir(dir, option);
    for (const std::string &name : remove) {
        const fs::path p = fs::path(dir) / name;
        if (!fs::remove(p, ec) && ec) {
            throw std::invalid_argument(option + ": cannot remove " + p.string() +
                                        " (a previous run's): " + ec.message());
        }
    }
    return remove;
}

void write_file_atomic(const std::string &path, const std::string &text) {
    pfr::io::write_file_atomic(path, text, ".part"); // pfr::io::WriteError is a runtime_error
}

namespace {
// A value as printf's "%.<precision>f" writes it (std::to_chars: the same digits, no locale).
void put_fixed(std::string &row, double v, int precision) {
    char b[400]; // the widest double in fixed notation with 7 decimals: ~317 characters
    const auto r = std::to_chars(b, b + sizeof b, v, std::chars_format::fixed, precision);
    row.append(b, r.ec == std::errc() ? r.ptr : b);
    row += ',';
}
} // namespace

std::vector<size_t> trace_csv_rows(const Trace &trace, size_t max_rows) {
    const size_t n = trace.samples.size();
    std::vector<size_t> rows;
    if (max_rows == 0 || n <= max_rows) {
        rows.resize(n);
        for (size_t i = 0; i < n; i++) {
            rows[i] = i;
        }
        return rows;
    }
    // Every k-th sample from the first, the last, and each advance's sample (by tick: samples
    // are in tick order), merged in order.
    const size_t k = (n + max_rows - 1) / max_rows;
    size_t a = 0;
    for (size_t i = 0; i < n; i++) {
        const uint64_t tick = trace.samples[i].tick;
        bool keep = i % k == 0 || i + 1 == n;
        while (a < trace.advances.size() && trace.advances[a].tick < tick) {
            a++;
        }
        keep = keep || (a < trace.advances.size() && trace.advances[a].tick == tick);
        if (keep) {
            rows.push_back(i);
        }
    }
    return rows;
}

void write_trace_csv(const std::string &path, const Trace &trace, size_t max_rows) {
    pfr::io::AtomicWriter w(path, ".part"); // whole or absent; a device or FIFO written through
    w.write("tick,t_s,ref_x_in,ref_y_in,ref_z_in,model_x_in,model_y_in,model_z_in,"
            "tip_x_in,tip_y_in,tip_z_in,vel_x_in_s,vel_y_in_s,vel_z_in_s,"
            "volt_x,volt_y,volt_z,current_x_a,current_y_a,current_z_a,waypoint,"
            "ref_q1_rad,ref_q2_rad,ref_q3_rad,model_q1_rad,model_q2_rad,model_q3_rad,"
            "q1_rad,q2_rad,q3_rad\n");
    std::string buf;
    buf.reserve(1 << 16);
    for (const size_t i : trace_csv_rows(trace, max_rows)) {
        const TraceSample &s = trace.samples[i];
        buf += std::to_string(s.tick);
        buf += ',';
        put_fixed(buf, s.t, 6);
        for (const auto *v : {&s.ref_in, &s.model_in, &s.tip_in}) {
            for (double x : *v) {
                put_fixed(buf, x, 7);
            }
        }
        for (double x : s.tip_vel_in_s) {
            put_fixed(buf, x, 5);
        }
        for (double x : s.volt) {
            put_fixed(buf, x, 4);
        }
        for (double x : s.current_a) {
            put_fixed(buf, x, 5);
        }
        buf += s.wp_index == UINT32_MAX ? std::string("-1") : std::to_string(s.wp_index);
        buf += ',';
        for (const auto *v : {&s.ref_q, &s.model_q, &s.joint_q}) {
            for (double x : *v) {
                put_fixed(buf, x, 7);
            }
        }
        buf.back() = '\n';
        if (buf.size() >= (1 << 16) - 2048) {
            w.write(buf.data(), buf.size());
            buf.clear();
        }
    }
    w.write(buf.data(), buf.size());
    w.commit();
}

} // namespace pfr::run
