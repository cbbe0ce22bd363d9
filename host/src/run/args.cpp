// Shared run options: CLI definitions, path loading, run info.
// SPDX-License-Identifier: MIT
#include "pfr/run/args.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "pfr/common/fixq.hpp"
#include "pfr/path/path.hpp"
#include "pfr/run_info_t.hpp"
#include "pfr_channels.h"

extern "C" {
#include "config.h"
}

namespace pfr::run {

int32_t fresh_run_id() {
    const auto t = std::chrono::system_clock::now().time_since_epoch().count();
    const uint64_t mix =
        static_cast<uint64_t>(t) * 0x9E3779B97F4A7C15ull ^ static_cast<uint64_t>(getpid()) << 17;
    const auto id = static_cast<int32_t>((mix >> 33) & 0x7FFFFFFF);
    return id == 0 ? 1 : id;
}

namespace {
// A value that is a finite number: NaN marks "not given" in RunArgs, so "nan" must not get in.
const CLI::Validator kFinite(
    [](std::string &v) {
        char *end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (v.empty() || end == v.c_str() || *end != '\0' || !std::isfinite(x)) {
            return std::string("must be a finite number, not ") + v;
        }
        return std::string();
    },
    "NUMBER");
// An unsigned count or seed: "-1" would otherwise wrap to 2^64 - 1 (issue 16).
const CLI::Validator kNotNegative(
    [](std::string &v) {
        const auto first = v.find_first_not_of(" \t");
        return first != std::string::npos && v[first] == '-'
                   ? std::string("must not be negative, not ") + v
                   : std::string();
    },
    "UINT");
} // namespace

std::vector<std::string> ineffective_options(const RunArgs &a, const std::string &mode) {
    std::vector<std::string> w;
    if (mode == "sil") {
        if (a.drop > 0 || a.dup > 0) {
            w.push_back("--drop/--dup act on the LCM link: with --mode sil there is none");
        }
        if (a.realtime) {
            w.push_back("--realtime paces the plant node: with --mode sil there is none");
        }
        if (!a.lcm_url.empty()) {
            w.push_back("--lcm-url: with --mode sil nothing goes on a network");
        }
    }
    const bool ramp = a.excitation == "ramp";
    const bool velocity = a.method == "velocity";
    if (!std::isnan(a.tv_s) && !ramp) {
        w.push_back("--tv is the RAMP rise time: with --excitation step it does nothing");
    }
    if (!std::isnan(a.tv_frac) && (!ramp || !velocity)) {
        w.push_back("--tv-frac sets TV from the velocity method's interval: it needs --method "
                    "velocity --excitation ramp");
    }
    if (!std::isnan(a.interval_s) && !velocity) {
        w.push_back("--interval is the velocity method's time per waypoint: with --method "
                    "position it does nothing");
    }
    return w;
}

void add_robot_options(CLI::App *app, RunArgs &a) {
    app->add_option("--robot", a.robot,
                    "robot: a shipped name (cartesian, articulated) or a robot TOML file")
        ->capture_default_str();
    app->add_option("--set", a.sets,
                    "override one value of the robot file, KEY=VALUE (e.g. servo.k1=0.5, "
                    "servo.km=[60,90,77], arm.dynamics=lagrange); repeatable");
    app->add_option("--dynamics", a.dynamics,
                    "articulated plant model: listing (RSIMREV1 as written) or lagrange");
    app->add_flag("--gravity", a.gravity,
                  "gravity on (lagrange; the listing computes it and never uses it)");
    app->add_option("--elbow", a.elbow, "articulated: elbow up or down (SPART)");
    app->add_option("--keep-out", a.keep_out,
                    "articulated: keep-out sphere radius around (.5,.5,.5), inches (robot: 0.1)")
        ->check(kFinite);
    app->add_flag("--no-keep-out", a.no_keep_out,
                  "articulated: no keep-out check (as the thesis ran: linear-3 goes through the "
                  "centre, where the arm swings by pi)");
    app->add_flag("--car-limit", a.car_limit,
                  "articulated conversion: CARLI (coordinates > 1 -> 1)");
    app->add_option("--car-scale", a.car_scale, "articulated conversion: CARSC scale factor SF")
        ->check(kFinite);
    app->add_flag("--sph-limit", a.sph_limit,
                  "articulated conversion: SPHLI (rho > 0.5 -> 0.5); needed for points outside "
                  "the reach sphere");
    app->add_option("--sph-scale", a.sph_scale, "articulated conversion: SPHSC scale factor SF")
        ->check(kFinite);
    app->add_option("--usp-scale", a.usp_scale,
                    "articulated conversion back to the tip: USPSC factor (rho * SF)")
        ->check(kFinite);
    app->add_option("--servo", a.servo,
                    "servo profile: thesis (the listing's bang-bang on K1's parabola) or ptos "
                    "(proximate time-optimal: servo.alpha, servo.omega; see README)")
        ->check(CLI::IsMember({"thesis", "ptos"}));
    app->add_option("--km-schedule", a.km_schedule,
                    "servo model KM: fixed (the robot file's), or pose (per waypoint, from the "
                    "arm's inertia there)");
}

void add_run_options(CLI::App *app, RunArgs &a) {
    app->add_option("PATH", a.path, "shipped path name (see `pfr path --list`) or a TOML path file")
        ->required();
    add_robot_options(app, a);
    app->add_option("--method", a.method,
                    "position: next waypoint when every |E| < VALMIN; velocity: every --interval")
        ->check(CLI::IsMember({"position", "velocity"}))
        ->capture_default_str();
    app->add_option("--interval", a.interval_s,
                    "velocity method: seconds per waypoint (TSTEP; default: the robot's, "
                    "cartesian 0.008)")
        ->check(kFinite)
        ->capture_default_str();
    app->add_option("--points", a.points,
                    "use N of the path's waypoints, evenly spaced along its table, the last kept "
                    "(0: all; Section VI.E's position-accuracy study used 50)")
        ->check(CLI::Range(std::size_t{0}, std::size_t{1000000}))
        ->capture_default_str();
    app->add_option("--excitation", a.excitation, "step, or ramp over --tv")
        ->check(CLI::IsMember({"step", "ramp"}))
        ->capture_default_str();
    auto *tv =
        app->add_option("--tv", a.tv_s, "RAMP rise time TV, seconds (default: the robot's, 0.0075)")
            ->check(kFinite);
    app->add_option("--tv-frac", a.tv_frac,
                    "velocity method: RAMP rise time as a fraction of the interval, TV = F x "
                    "--interval (the thesis' Figures 4.2, 4.3: 0.5, 0.66); instead of --tv")
        ->check(CLI::Range(0.001, 1.0))
        ->excludes(tv);
    app->add_option("--max-dv", a.max_dv,
                    "velocity method: slow down before corners and from and to rest, so that no "
                    "tip axis' reference velocity steps by more than this from one waypoint to "
                    "the next, in/s (each waypoint gets its own time, at least --interval; the "
                    "path is unchanged; 0: off, the thesis' fixed interval). A step of dv costs "
                    "about dv / omega of error with --servo ptos: 0.1 in/s ~ 0.05 mil")
        ->check(kFinite)
        ->capture_default_str();
    app->add_option("--valmin", a.valmin_rad,
                    "VALMIN, motor radians (default: the robot's, the thesis' 0.001)")
        ->check(kFinite);
    app->add_option("--tick", a.tick_s, "servo tick, seconds (default: the robot's, 50e-6)")
        ->check(kFinite);
    app->add_option("--sample-divider", a.sample_divider,
                    "model resync every N ticks (default: the robot's, 5: T = 250 us)");
    app->add_option("--substeps", a.substeps, "plant RK4 steps per tick")->capture_default_str();
    app->add_option("--settle", a.settle_s, "keep simulating this long after the last waypoint, s")
        ->capture_default_str();
    app->add_option("--max-time", a.max_time_s,
                    "give up after this much simulated time, s (0: from the path length)")
        ->capture_default_str();
    app->add_option("--max-ticks", a.max_ticks,
                    "refuse a run whose time limit (--max-time, or the one derived from the path) "
                    "exceeds this many ticks; each tick costs ~139 B of log (--log full: "
                    "~443 B) and with --trace full ~290 B of trace.csv (the default: 200 s at "
                    "50 us, ~0.56 GB of log)")
        ->check(CLI::Range(uint64_t{1000}, uint64_t{1} << 40))
        ->capture_default_str();
    app->add_flag("--adapt-km", a.adapt_km, "the listing's KM adaptation (off by default)");
    app->add_option("--encoder-counts", a.encoder_counts,
                    "encoder counts per motor revolution (0: ideal encoder)")
        ->capture_default_str();
    app->add_option("--tach-resolution", a.tach_resolution,
                    "tach resolution, rad/s per step (0: ideal tach)")
        ->capture_default_str();
    app->add_option("--encoder-noise", a.encoder_noise,
                    "encoder noise, standard deviation in rad (0: none)")
        ->capture_default_str();
    app->add_option("--tach-noise", a.tach_noise,
                    "tach noise, standard deviation in rad/s (0: none)")
        ->capture_default_str();
    app->add_option("--sensor-seed", a.sensor_seed, "seed of the sensor noise")
        ->check(kNotNegative)
        ->capture_default_str();
    app->add_option("--out", a.out, "output directory")->capture_default_str();
    app->add_option("--log", a.log,
                    "what OUT/run.lcmlog keeps: full (every message: the sensor states and the "
                    "plant's truth too, ~443 B per tick), commands (the run's records and the "
                    "MCU's drive commands, ~139 B per tick; readers replay the plant's truth from "
                    "them, checked bit for bit against the run's end record) or none (no log "
                    "kept)")
        ->check(CLI::IsMember({"full", "commands", "none"}))
        ->capture_default_str();
    app->add_option("--trace", a.trace,
                    "OUT/trace.csv: decimated (at most 10000 ticks, evenly spaced, with every "
                    "waypoint advance), full (every tick, ~290 B each) or none")
        ->check(CLI::IsMember({"decimated", "full", "none"}))
        ->capture_default_str();
    app->add_option("--lcm-url", a.lcm_url,
                    "LCM URL: run on this network instead of a private namespace (HIL)");
}

std::string shell_join(const std::vector<std::string> &words) {
    std::string s;
    for (const auto &w : words) {
        const bool plain =
            !w.empty() && w.find_first_of(" \t\n'\"\\$`*?[#~;&|<>(){}!") == std::string::npos;
        std::string q = "'";
        for (const char c : w) {
            q += c == '\'' ? std::string("'\\''") : std::string(1, c);
        }
        s += (s.empty() ? "" : " ") + (plain ? w : q + "'");
    }
    return s;
}

std::string invocation() {
    std::ifstream f("/proc/self/cmdline", std::ios::binary);
    const std::string raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::vector<std::string> words;
    std::string w;
    for (const char c : raw) {
        if (c == '\0') {
            words.push_back(w);
            w.clear();
        } else {
            w += c;
        }
    }
    if (!w.empty()) {
        words.push_back(w);
    }
    return shell_join(words);
}

void add_hil_options(CLI::App *app, RunArgs &a) {
    app->add_option("--command-line", a.command_line,
                    "the command that started the run (pfr run passes its own; provenance)")
        ->group(""); // internal: not in --help
    app->add_option("--command-timeout-ms", a.command_timeout_ms,
                    "re-publish the state when no command came within this time")
        ->capture_default_str();
    app->add_option("--startup-timeout-s", a.startup_timeout_s,
                    "wait this long for the MCU to take the configuration and the first "
                    "waypoints (a board under instruction tracing needs more: tools/pil-profile)")
        ->check(kFinite)
        ->capture_default_str();
    app->add_option("--max-rerequests", a.max_rerequests,
                    "declare the MCU lost after this many re-requests of one tick")
        ->capture_default_str();
    app->add_flag("--realtime", a.realtime, "pace ticks on the wall clock, count missed deadlines");
    // kFinite first: "nan" passes CLI::Range (every comparison with NaN is false) and was taken as
    // 0 (issue 16).
    app->add_option("--drop", a.drop, "test only: drop outgoing messages with this probability")
        ->check(kFinite)
        ->check(CLI::Range(0.0, 0.5));
    app->add_option("--dup", a.dup, "test only: duplicate outgoing messages with this probability")
        ->check(kFinite)
        ->check(CLI::Range(0.0, 0.5));
    app->add_option("--seed", a.seed, "seed of the drop/duplicate sequence");
    app->add_option("--log-mode", a.log_mode,
                    "what the MCU is, as the log and summary record it: hil (pfr-mcu) or pil "
                    "(pfr-pil and the Cortex-M3 image)")
        ->check(CLI::IsMember({"hil", "pil"}))
        ->capture_default_str();
    app->add_option("--run-id", a.run_id,
                    "run identifier carried by every message (default: a fresh one per run; a "
                    "long-lived pfr-mcu takes a configuration with a new id as a new run)")
        ->check(CLI::Range(0, 0x7FFFFFFF));
}

namespace {
// Every joint waypoint (and the start) within the robot's joint limits, which lie inside the MCU's
// position limit (the firmware would fault at the first beyond it, mid-run): a bad path is bad
// input, named before anything runs.
void check_reach(const std::string &path, const std::vector<Vec3> &wps, const Vec3 &start,
                 const kinematics::JointPath &jp, const robot::Robot &rb) {
    for (size_t i = 0; i <= jp.q.size(); i++) {
        const kinematics::Vec3 &q = i == 0 ? jp.start_q : jp.q[i - 1];
        const Vec3 &w = i == 0 ? start : wps[i - 1];
        for (size_t j = 0; j < 3; j++) {
            const double v = q[static_cast<Eigen::Index>(j)];
            if (!(v >= rb.joint_min[j] && v <= rb.joint_max[j])) {
                char msg[400];
                const std::string who = i == 0 ? "the start" : "waypoint " + std::to_string(i);
                std::snprintf(msg, sizeof msg,
                              "%s: %s (%.6g, %.6g, %.6g in) is joint %zu = %.6g rad, beyond the "
                              "%s robot's joint limits [%.6g, %.6g] rad (%s; the MCU's position "
                              "limit is %.6g rad)",
                              path.c_str(), who.c_str(), w[0], w[1], w[2], j + 1, v,
                              rb.name.c_str(), rb.joint_min[j], rb.joint_max[j], rb.file.c_str(),
                              rb.servo.pos_limit_rad);
                throw std::invalid_argument(msg);
            }
        }
    }
}

} // namespace

std::vector<std::string> robot_sets(const RunArgs &a) {
    std::vector<std::string> v;
    if (!a.dynamics.empty()) {
        v.push_back("arm.dynamics=\"" + a.dynamics + "\"");
    }
    if (a.gravity) {
        v.push_back("arm.gravity=true");
    }
    if (!a.elbow.empty()) {
        v.push_back("kinematics_options.elbow=\"" + a.elbow + "\"");
    }
    if (!std::isnan(a.keep_out)) {
        if (!(a.keep_out > 0.0 && a.keep_out < 0.5)) {
            throw std::invalid_argument("--keep-out: must be in (0, 0.5) inches, not " +
                                        num17(a.keep_out) + " (--no-keep-out turns it off)");
        }
        v.push_back("kinematics_options.keep_out=" + num17(a.keep_out));
    }
    if (a.no_keep_out) {
        v.push_back("kinematics_options.keep_out=0");
    }
    if (a.car_limit) {
        v.push_back("kinematics_options.car_limit=true");
    }
    if (!std::isnan(a.car_scale)) {
        v.push_back("kinematics_options.car_scale=" + num17(a.car_scale));
    }
    if (a.sph_limit) {
        v.push_back("kinematics_options.sph_limit=true");
    }
    if (!std::isnan(a.sph_scale)) {
        v.push_back("kinematics_options.sph_scale=" + num17(a.sph_scale));
    }
    if (!std::isnan(a.usp_scale)) {
        v.push_back("kinematics_options.usp_scale=" + num17(a.usp_scale));
    }
    if (!a.km_schedule.empty()) {
        v.push_back("servo.km_schedule=\"" + a.km_schedule + "\"");
    }
    if (!a.servo.empty()) {
        v.push_back("servo.profile=\"" + a.servo + "\"");
    }
    v.insert(v.end(), a.sets.begin(), a.sets.end());
    return v;
}

robot::Robot load_robot(const RunArgs &a, const pfr::path::Path &p) {
    robot::Robot rb = load_robot(a);
    if (!p.spherical || !rb.spherical()) {
        return rb;
    }
    // The path file's [spherical] settings, then the command line's again (it has the last word).
    const pfr::path::Spherical &s = *p.spherical;
    std::vector<std::string> sets;
    if (s.limit) {
        sets.push_back("kinematics_options.sph_limit=" + std::string(*s.limit ? "true" : "false"));
    }
    if (s.scale) {
        sets.push_back("kinematics_options.sph_scale=" + num17(*s.scale));
    }
    if (s.scale_max) {
        sets.push_back("kinematics_options.sph_scale_max=" + num17(*s.scale_max));
    }
    if (s.unscale) {
        sets.push_back("kinematics_options.usp_scale=" + num17(*s.unscale));
    }
    const std::vector<std::string> cli = robot_sets(a);
    sets.insert(sets.end(), cli.begin(), cli.end());
    try {
        return robot::load(a.robot, sets);
    } catch (const robot::RobotError &e) {
        throw std::invalid_argument(p.file + ": [spherical]: " + e.what());
    }
}

robot::Robot load_robot(const RunArgs &a) {
    // Each option is named as the user typed it when its value is what is wrong.
    const std::pair<const char *, std::string> named[] = {
        {"--dynamics", "arm.dynamics"},
        {"--elbow", "kinematics_options.elbow"},
        {"--keep-out", "kinematics_options.keep_out"},
        {"--car-scale", "kinematics_options.car_scale"},
        {"--sph-scale", "kinematics_options.sph_scale"},
        {"--usp-scale", "kinematics_options.usp_scale"},
        {"--km-schedule", "servo.km_schedule"},
        {"--servo", "servo.profile"},
        {"--gravity", "arm.gravity"},
        {"--car-limit", "kinematics_options.car_limit"},
        {"--sph-limit", "kinematics_options.sph_limit"}};
    try {
        return robot::load(a.robot, robot_sets(a));
    } catch (const robot::RobotError &e) {
        for (const auto &[opt, key] : named) {
            const bool ours = std::find_if(a.sets.begin(), a.sets.end(), [&](const std::string &s) {
                                  return s.rfind(key + "=", 0) == 0;
                              }) == a.sets.end();
            if (e.file() == "--set" && e.key() == key && ours) {
                std::string why = e.what();
                why = why.substr(why.find(key) + key.size());
                throw std::invalid_argument(std::string(opt) + why);
            }
        }
        throw std::invalid_argument(e.what());
    }
}

void apply_robot(const robot::Robot &rb, RunOptions &o) {
    const robot::Servo &sv = rb.servo;
    o.tv_s = sv.tv_s;
    o.interval_s = sv.interval_s;
    o.valmin_rad = sv.valmin_rad;
    o.tick_s = sv.tick_s;
    o.sample_divider = sv.sample_divider;
    o.ro = rb.ro;
    o.k = sv.k;
    o.k1 = sv.k1;
    o.k2 = sv.k2;
    o.vsat = sv.vsat;
    o.pos_limit_rad = sv.pos_limit_rad;
    o.robot_kind = rb.mcu_kind();
    o.resync_always = sv.resync == "always";
    o.km_schedule_pose = sv.km_schedule == "pose";
    apply_servo_profile(rb, o);
}

void apply_servo_profile(const robot::Robot &rb, RunOptions &o) {
    o.profile = rb.servo.profile == "ptos" ? ServoProfile::kPtos : ServoProfile::kThesis;
    o.km = rb.model_km();
    o.alpha = rb.servo.alpha;
    o.omega = rb.servo.omega;
}

std::string num17(double v) {
    char b[40];
    std::snprintf(b, sizeof(b), "%.17g", v);
    return b;
}

std::vector<Vec3> subsample_waypoints(const std::vector<Vec3> &w, std::size_t n,
                                      const std::string &file) {
    if (n == 0 || n == w.size()) {
        return w;
    }
    if (n > w.size()) {
        throw std::invalid_argument("--points " + std::to_string(n) + ": " + file + " has only " +
                                    std::to_string(w.size()) + " waypoints");
    }
    // Point k (1..n) is waypoint ceil(k * M / n) - 1: evenly spaced, strictly increasing (n <= M),
    // and k = n is the last.
    std::vector<Vec3> out;
    out.reserve(n);
    const std::size_t m = w.size();
    for (std::size_t k = 1; k <= n; k++) {
        out.push_back(w[(k * m + n - 1) / n - 1]);
    }
    return out;
}

RunSpec make_spec(const RunArgs &a) {
    RunSpec spec;
    pfr::path::Path p;
    try {
        p = pfr::path::load(a.path);
    } catch (const std::exception &e) {
        throw std::invalid_argument(e.what());
    }
    auto rb = std::make_shared<robot::Robot>(load_robot(a, p));
    spec.name = p.name;
    for (const auto &w : p.waypoints) {
        spec.waypoints_in.push_back({w[0], w[1], w[2]});
    }
    spec.waypoints_in = subsample_waypoints(spec.waypoints_in, a.points, p.file);
    auto &o = spec.options;
    apply_robot(*rb, o);
    o.method = a.method == "velocity" ? Method::kVelocity : Method::kPosition;
    o.excitation = a.excitation == "ramp" ? Excitation::kRamp : Excitation::kStep;
    o.interval_s = std::isnan(a.interval_s) ? o.interval_s : a.interval_s;
    o.tv_s = std::isnan(a.tv_s) ? o.tv_s : a.tv_s;
    if (!std::isnan(a.tv_frac)) {
        if (o.method != Method::kVelocity) {
            throw std::invalid_argument("--tv-frac: the velocity method's (it is a fraction of "
                                        "--interval); the position method takes --tv");
        }
        o.tv_s = a.tv_frac * o.interval_s;
    }
    o.valmin_rad = std::isnan(a.valmin_rad) ? o.valmin_rad : a.valmin_rad;
    o.tick_s = std::isnan(a.tick_s) ? o.tick_s : a.tick_s;
    o.sample_divider = a.sample_divider == 0 ? o.sample_divider : a.sample_divider;
    o.plant_substeps = a.substeps;
    o.settle_s = a.settle_s;
    o.max_time_s = a.max_time_s;
    o.adapt_km = a.adapt_km;
    o.max_dv_in_s = a.max_dv;
    o.max_ticks = a.max_ticks;
    o.start_in = {p.start[0], p.start[1], p.start[2]};
    validate(o);
    spec.sensors.encoder_counts_per_rev = a.encoder_counts;
    spec.sensors.tach_resolution_rad_s = a.tach_resolution;
    spec.sensors.encoder_noise_rad = a.encoder_noise;
    spec.sensors.tach_noise_rad_s = a.tach_noise;
    spec.sensor_seed = a.sensor_seed;
    validate(spec.sensors);
    spec.plant = rb->cartesian;
    spec.robot = rb;
    kinematics::JointPath jp;
    try {
        jp = convert_path(spec);
    } catch (const kinematics::KinematicsError &e) {
        throw std::invalid_argument(p.file + ": " + e.what());
    } catch (const std::invalid_argument &e) {
        throw std::invalid_argument(std::string(e.what()));
    }
    check_reach(p.file, spec.waypoints_in, o.start_in, jp, *rb);
    tick_limit(spec, scheduled_ticks(spec, jp)); // refuses a run above --max-ticks
    spec.run_id = a.run_id != 0 ? a.run_id : fresh_run_id();
    return spec;
}

std::vector<std::string> plant_node_argv(const RunArgs &a) {
    const auto &num = num17;
    std::vector<std::string> v = {a.path,
                                  "--robot",
                                  a.robot,
                                  "--method",
                                  a.method,
                                  "--excitation",
                                  a.excitation,
                                  "--substeps",
                                  std::to_string(a.substeps),
                                  "--settle",
                                  num(a.settle_s),
                                  "--max-time",
                                  num(a.max_time_s),
                                  "--max-ticks",
                                  std::to_string(a.max_ticks),
                                  "--encoder-counts",
                                  std::to_string(a.encoder_counts),
                                  "--tach-resolution",
                                  num(a.tach_resolution),
                                  "--encoder-noise",
                                  num(a.encoder_noise),
                                  "--tach-noise",
                                  num(a.tach_noise),
                                  "--sensor-seed",
                                  std::to_string(a.sensor_seed),
                                  "--out",
                                  a.out,
                                  "--command-timeout-ms",
                                  num(a.command_timeout_ms),
                                  "--startup-timeout-s",
                                  num(a.startup_timeout_s),
                                  "--max-rerequests",
                                  std::to_string(a.max_rerequests),
                                  "--seed",
                                  std::to_string(a.seed),
                                  "--run-id",
                                  std::to_string(a.run_id != 0 ? a.run_id : fresh_run_id()),
                                  "--drop",
                                  num(a.drop),
                                  "--dup",
                                  num(a.dup),
                                  "--log-mode",
                                  a.log_mode,
                                  "--log",
                                  a.log,
                                  "--progress"};
    // Values left to the robot file stay unset, so the plant reads the same robot.
    const std::pair<const char *, double> opt_num[] = {
        {"--interval", a.interval_s},
        {"--tv", a.tv_s},
        {"--tv-frac", a.tv_frac},
        {"--valmin", a.valmin_rad},
        {"--max-dv", a.max_dv == 0.0 ? NAN : a.max_dv},
        {"--tick", a.tick_s},
        {"--keep-out", a.keep_out},
        {"--car-scale", a.car_scale},
        {"--sph-scale", a.sph_scale},
        {"--usp-scale", a.usp_scale}};
    for (const auto &[name, value] : opt_num) {
        if (!std::isnan(value)) {
            v.insert(v.end(), {name, num(value)});
        }
    }
    if (a.sample_divider != 0) {
        v.insert(v.end(), {"--sample-divider", std::to_string(a.sample_divider)});
    }
    if (a.points != 0) {
        v.insert(v.end(), {"--points", std::to_string(a.points)});
    }
    if (!a.command_line.empty()) {
        v.insert(v.end(), {"--command-line", a.command_line});
    }
    const std::pair<const char *, std::string> opt_str[] = {{"--dynamics", a.dynamics},
                                                            {"--elbow", a.elbow},
                                                            {"--km-schedule", a.km_schedule},
                                                            {"--servo", a.servo}};
    for (const auto &[name, value] : opt_str) {
        if (!value.empty()) {
            v.insert(v.end(), {name, value});
        }
    }
    for (const auto &s : a.sets) {
        v.insert(v.end(), {"--set", s});
    }
    const std::pair<const char *, bool> flags[] = {
        {"--adapt-km", a.adapt_km},       {"--realtime", a.realtime},
        {"--gravity", a.gravity},         {"--car-limit", a.car_limit},
        {"--no-keep-out", a.no_keep_out}, {"--sph-limit", a.sph_limit}};
    for (const auto &[name, on] : flags) {
        if (on) {
            v.push_back(name);
        }
    }
    if (!a.lcm_url.empty()) {
        v.insert(v.end(), {"--lcm-url", a.lcm_url});
    }
    return v;
}

// liblcm 1.3's providers: a URL naming another fails only when LCM is opened, after liblcm's
// own message and once the run's log exists (issue 16, finding 9); refused as bad input here.
void check_lcm_url(const std::string &url) {
    if (url.empty()) {
        return;
    }
    const size_t sep = url.find("://");
    const std::string provider = sep == std::string::npos ? std::string() : url.substr(0, sep);
    for (const char *p : {"udpm", "mpudpm", "tcpq", "memq", "file"}) {
        if (provider == p) {
            return;
        }
    }
    throw std::invalid_argument("--lcm-url: \"" + url.substr(0, 200) +
                                "\" is not PROVIDER://... with a provider liblcm has (udpm, "
                                "mpudpm, tcpq, memq, file)");
}

HilOptions make_hil_options(const RunArgs &a) {
    check_lcm_url(a.lcm_url);
    if (!(a.command_timeout_ms >= 0.5 && a.command_timeout_ms <= 10000.0)) {
        throw std::invalid_argument("--command-timeout-ms: must be 0.5..10000");
    }
    if (!(a.startup_timeout_s >= 0.1 && a.startup_timeout_s <= 3600.0)) {
        throw std::invalid_argument("--startup-timeout-s: must be 0.1..3600");
    }
    if (a.max_rerequests < 0 || a.max_rerequests > 100000) {
        throw std::invalid_argument("--max-rerequests: must be 0..100000");
    }
    HilOptions h;
    h.lcm_url = a.lcm_url;
    h.command_timeout_s = a.command_timeout_ms / 1000.0;
    h.max_rerequests = a.max_rerequests;
    h.startup_timeout_s = a.startup_timeout_s;
    h.realtime = a.realtime;
    h.drop_prob = a.drop;
    h.dup_prob = a.dup;
    h.seed = a.seed;
    return h;
}

std::string options_json(const RunArgs &a, const RunSpec &spec) {
    const auto &o = spec.options;
    nlohmann::json j = {
        {"path", a.path},
        {"robot", a.robot},
        {"method", to_string(o.method)},
        {"excitation", to_string(o.excitation)},
        {"interval_s", o.interval_s},
        {"tv_s", o.tv_s},
        {"valmin_rad", o.valmin_rad},
        {"tick_s", o.tick_s},
        {"sample_divider", o.sample_divider},
        {"plant_substeps", o.plant_substeps},
        {"settle_s", o.settle_s},
        {"max_time_s", o.max_time_s},
        {"max_dv_in_s", o.max_dv_in_s},
        {"adapt_km", o.adapt_km},
        {"robot_name", spec.robot ? spec.robot->name : std::string("cartesian")},
        {"robot_file", spec.robot ? spec.robot->file : std::string()},
        {"robot_set", spec.robot ? spec.robot->overrides : std::vector<std::string>{}},
        {"dynamics", make_arm(spec)->dynamics()},
        {"km_schedule", spec.robot ? spec.robot->servo.km_schedule : std::string("fixed")},
        {"kinematics", kinematics_json(spec)},
        {"ro_in_per_rad", o.ro},
        {"start_in", o.start_in},
        {"sensors",
         {{"encoder_counts_per_rev", spec.sensors.encoder_counts_per_rev},
          {"tach_resolution_rad_s", spec.sensors.tach_resolution_rad_s},
          {"encoder_noise_rad", spec.sensors.encoder_noise_rad},
          {"tach_noise_rad_s", spec.sensors.tach_noise_rad_s},
          {"seed", spec.sensor_seed}}}};
    const auto m = make_mcu_config(o, spec.run_id, {0, 0, 0}, 0);
    nlohmann::json fw = {{"version", m.version},
                         {"tick_ns", m.tick_ns},
                         {"sample_divider", m.sample_divider},
                         {"tv_ticks", m.tv_ticks},
                         {"tstep_ticks", m.tstep_ticks},
                         {"resync_always", m.resync_always},
                         {"profile", m.profile},
                         {"valmin_q16", m.valmin},
                         {"pos_limit_q16", m.pos_limit}};
    for (const char *k : {"k", "k1", "k2", "km", "vsat", "alpha", "omega"}) {
        fw[std::string(k) + "_q16"] = nlohmann::json::array();
    }
    for (int i = 0; i < 3; i++) {
        fw["k_q16"].push_back(m.k[i]);
        fw["k1_q16"].push_back(m.k1[i]);
        fw["k2_q16"].push_back(m.k2[i]);
        fw["km_q16"].push_back(m.km[i]);
        fw["vsat_q16"].push_back(m.vsat[i]);
        fw["alpha_q16"].push_back(m.alpha[i]);
        fw["omega_q16"].push_back(m.omega[i]);
    }
    j["firmware"] = fw;
    // What a reader of the log needs to trust and repeat it: the build, when, where, how.
    char date[32] = "?";
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    if (gmtime_r(&now, &utc) != nullptr) {
        std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", &utc);
    }
    char host[256] = "?";
    if (gethostname(host, sizeof host - 1) != 0) {
        std::snprintf(host, sizeof host, "?");
    }
    host[sizeof host - 1] = '\0';
    j["provenance"] = {{"pfr_version", PFR_VERSION_STRING},
                       {"date_utc", date},
                       {"host", host},
                       {"command_line", a.command_line.empty() ? invocation() : a.command_line}};
    // The servo's gains and the plant's motors in their own units (firmware: the same in Q16).
    j["servo"] = {{"profile", to_string(o.profile)},
                  {"k", o.k},
                  {"k1", o.k1},
                  {"k2", o.k2},
                  {"km", o.km},
                  {"vsat_v", o.vsat},
                  {"alpha", o.alpha},
                  {"omega_rad_s", o.omega},
                  {"pos_limit_rad", o.pos_limit_rad}};
    if (spec.robot) {
        const auto &motors = spec.robot->kinematics == "articulated"
                                 ? spec.robot->articulated.motors
                                 : spec.robot->cartesian.motors;
        // Per quantity, the three joints' values (one readable row each in the report).
        nlohmann::json mj = nlohmann::json::object();
        for (const auto &mp : motors) {
            mj["kt_ozin_per_a"].push_back(mp.kt);
            mj["j_ozin_s2"].push_back(mp.j);
            mj["bm_ozin_s"].push_back(mp.bm);
            mj["kv_v_s"].push_back(mp.kv);
            mj["l_h"].push_back(mp.l);
            mj["r_ohm"].push_back(mp.r);
        }
        j["motors"] = mj;
    }
    if (a.points != 0) {
        j["points"] = a.points; // --points: the path was subsampled to this many waypoints
    }
    // What the log keeps (log_level), and what replays the plant's truth when it has none.
    j["log_level"] = log_level(a, spec);
    j["replay"] = PlantReplay::replay_json(spec);
    return j.dump();
}

std::string log_level(const RunArgs &a, const RunSpec &spec) {
    // A hand-built spec without a robot file has nothing to replay its plant from.
    return a.log == "full" || !spec.robot ? "full" : "commands";
}

pfr::run_info_t log_run(Session &session, EventLogWriter &log, const RunArgs &a,
                        const std::string &mode) {
    // Event timestamps are the wall clock (as lcm-logger's), so a run's log lines up with other
    // recordings; the simulated time stays in the messages (utime, t). A commands log leaves out
    // the sensor states and the truth (the bus still carries them).
    const bool full = log_level(a, session.spec()) == "full";
    session.set_sink([&log, full](const std::string &ch, const std::vector<uint8_t> &b, int64_t) {
        if (!full && (ch == PFR_CH_TRUTH || ch == PFR_CH_STATE)) {
            return;
        }
        const auto now = std::chrono::system_clock::now().time_since_epoch();
        log.write(ch, b, std::chrono::duration_cast<std::chrono::microseconds>(now).count());
    });
    const pfr::run_info_t ri = make_run_info(a, session.spec(), mode);
    session.log(PFR_CH_RUN_INFO, ri);
    return ri;
}

pfr::run_info_t as_full_log(pfr::run_info_t ri) {
    auto j = nlohmann::json::parse(ri.options_json);
    j["log_level"] = "full";
    ri.options_json = j.dump();
    return ri;
}

pfr::run_info_t make_run_info(const RunArgs &a, const RunSpec &spec, const std::string &mode) {
    pfr::run_info_t ri{};
    ri.utime = 0;
    ri.run_id = spec.run_id;
    // 2: waypoints_q, path_in, options_json.kinematics; 3: PFR_RUN_END last; 4: log_level and
    // replay in options_json (a commands log has no PFR_TRUTH or PFR_STATE).
    ri.version = 4;
    ri.path = a.path;
    ri.mode = mode;
    ri.robot = spec.robot ? spec.robot->name : std::string("cartesian");
    ri.options_json = options_json(a, spec);
    ri.tick_s = spec.options.tick_s;
    ri.ro = spec.options.ro;
    ri.num_waypoints = static_cast<int32_t>(spec.waypoints_in.size());
    const kinematics::JointPath jp = convert_path(spec);
    for (size_t i = 0; i < spec.waypoints_in.size(); i++) {
        const auto &w = spec.waypoints_in[i];
        ri.path_in.push_back({w[0], w[1], w[2]});
        ri.waypoints_in.push_back({jp.tip[i][0], jp.tip[i][1], jp.tip[i][2]});
        ri.waypoints_q.push_back({jp.q[i][0], jp.q[i][1], jp.q[i][2]});
    }
    return ri;
}

} // namespace pfr::run
