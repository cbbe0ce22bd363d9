// Shared run options: CLI definitions, path loading, run info.
// SPDX-License-Identifier: MIT
#include "pfr/run/args.hpp"

#include <chrono>
#include <cstdio>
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

void add_run_options(CLI::App *app, RunArgs &a) {
    app->add_option("PATH", a.path, "shipped path name (see `pfr path --list`) or a TOML path file")
        ->required();
    app->add_option("--robot", a.robot, "robot kind")
        ->check(CLI::IsMember({"cartesian"}))
        ->capture_default_str();
    app->add_option("--method", a.method,
                    "position: next waypoint when every |E| < VALMIN; velocity: every --interval")
        ->check(CLI::IsMember({"position", "velocity"}))
        ->capture_default_str();
    app->add_option("--interval", a.interval_s, "velocity method: seconds per waypoint (TSTEP)")
        ->capture_default_str();
    app->add_option("--excitation", a.excitation, "step, or ramp over --tv")
        ->check(CLI::IsMember({"step", "ramp"}))
        ->capture_default_str();
    app->add_option("--tv", a.tv_s, "RAMP rise time TV, seconds")->capture_default_str();
    app->add_option("--valmin", a.valmin_rad, "VALMIN, motor radians (the thesis' 0.001)")
        ->capture_default_str();
    app->add_option("--tick", a.tick_s, "servo tick, seconds")->capture_default_str();
    app->add_option("--sample-divider", a.sample_divider, "model resync every N ticks")
        ->capture_default_str();
    app->add_option("--substeps", a.substeps, "plant RK4 steps per tick")->capture_default_str();
    app->add_option("--settle", a.settle_s, "keep simulating this long after the last waypoint, s")
        ->capture_default_str();
    app->add_option("--max-time", a.max_time_s,
                    "give up after this much simulated time, s (0: from the path length)")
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
        ->capture_default_str();
    app->add_option("--out", a.out, "output directory")->capture_default_str();
    app->add_option("--lcm-url", a.lcm_url,
                    "LCM URL: run on this network instead of a private namespace (HIL)");
}

void add_hil_options(CLI::App *app, RunArgs &a) {
    app->add_option("--command-timeout-ms", a.command_timeout_ms,
                    "re-publish the state when no command came within this time")
        ->capture_default_str();
    app->add_option("--max-rerequests", a.max_rerequests,
                    "declare the MCU lost after this many re-requests of one tick")
        ->capture_default_str();
    app->add_flag("--realtime", a.realtime, "pace ticks on the wall clock, count missed deadlines");
    app->add_option("--drop", a.drop, "test only: drop outgoing messages with this probability")
        ->check(CLI::Range(0.0, 0.5));
    app->add_option("--dup", a.dup, "test only: duplicate outgoing messages with this probability")
        ->check(CLI::Range(0.0, 0.5));
    app->add_option("--seed", a.seed, "seed of the drop/duplicate sequence");
    app->add_option("--run-id", a.run_id,
                    "run identifier carried by every message (default: a fresh one per run; a "
                    "long-lived pfr-mcu takes a configuration with a new id as a new run)")
        ->check(CLI::Range(0, 0x7FFFFFFF));
}

namespace {
// Every waypoint within the MCU's position limit (the firmware would fault at the first beyond
// it, mid-run): a bad path is bad input, named before anything runs.
void check_reach(const std::string &path, const std::vector<Vec3> &wps, double ro) {
    ctl_config_t d;
    ctl_config_default(&d);
    const auto joints = to_joints(wps, ro);
    for (size_t i = 0; i < joints.size(); i++) {
        for (int j = 0; j < 3; j++) {
            const q16_t q = joints[i][static_cast<size_t>(j)];
            if (q > d.pos_limit || q < -d.pos_limit) {
                char msg[256];
                std::snprintf(msg, sizeof msg,
                              "%s: waypoint %zu (%.6g, %.6g, %.6g in) is beyond the MCU's "
                              "position limit on %c: |position| <= %.4g in (%.4g rad at RO %g)",
                              path.c_str(), i, wps[i][0], wps[i][1], wps[i][2], "XYZ"[j],
                              fixq::to_double(d.pos_limit) * ro, fixq::to_double(d.pos_limit), ro);
                throw std::invalid_argument(msg);
            }
        }
    }
}
} // namespace

RunSpec make_spec(const RunArgs &a) {
    RunSpec spec;
    pfr::path::Path p;
    try {
        p = pfr::path::load(a.path);
    } catch (const std::exception &e) {
        throw std::invalid_argument(e.what());
    }
    spec.name = p.name;
    for (const auto &w : p.waypoints) {
        spec.waypoints_in.push_back({w[0], w[1], w[2]});
    }
    auto &o = spec.options;
    o.method = a.method == "velocity" ? Method::kVelocity : Method::kPosition;
    o.excitation = a.excitation == "ramp" ? Excitation::kRamp : Excitation::kStep;
    o.interval_s = a.interval_s;
    o.tv_s = a.tv_s;
    o.valmin_rad = a.valmin_rad;
    o.tick_s = a.tick_s;
    o.sample_divider = a.sample_divider;
    o.plant_substeps = a.substeps;
    o.settle_s = a.settle_s;
    o.max_time_s = a.max_time_s;
    o.adapt_km = a.adapt_km;
    o.start_in = {p.start[0], p.start[1], p.start[2]};
    validate(o);
    spec.sensors.encoder_counts_per_rev = a.encoder_counts;
    spec.sensors.tach_resolution_rad_s = a.tach_resolution;
    spec.sensors.encoder_noise_rad = a.encoder_noise;
    spec.sensors.tach_noise_rad_s = a.tach_noise;
    spec.sensor_seed = a.sensor_seed;
    validate(spec.sensors);
    check_reach(a.path, spec.waypoints_in, o.ro);
    spec.run_id = a.run_id != 0 ? a.run_id : fresh_run_id();
    return spec;
}

std::vector<std::string> plant_node_argv(const RunArgs &a) {
    auto num = [](double v) {
        char b[40];
        std::snprintf(b, sizeof(b), "%.17g", v);
        return std::string(b);
    };
    std::vector<std::string> v = {a.path,
                                  "--robot",
                                  a.robot,
                                  "--method",
                                  a.method,
                                  "--interval",
                                  num(a.interval_s),
                                  "--excitation",
                                  a.excitation,
                                  "--tv",
                                  num(a.tv_s),
                                  "--valmin",
                                  num(a.valmin_rad),
                                  "--tick",
                                  num(a.tick_s),
                                  "--sample-divider",
                                  std::to_string(a.sample_divider),
                                  "--substeps",
                                  std::to_string(a.substeps),
                                  "--settle",
                                  num(a.settle_s),
                                  "--max-time",
                                  num(a.max_time_s),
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
                                  "--progress"};
    if (a.adapt_km) {
        v.push_back("--adapt-km");
    }
    if (a.realtime) {
        v.push_back("--realtime");
    }
    if (!a.lcm_url.empty()) {
        v.insert(v.end(), {"--lcm-url", a.lcm_url});
    }
    return v;
}

HilOptions make_hil_options(const RunArgs &a) {
    if (!(a.command_timeout_ms >= 0.5 && a.command_timeout_ms <= 10000.0)) {
        throw std::invalid_argument("--command-timeout-ms: must be 0.5..10000");
    }
    if (a.max_rerequests < 0 || a.max_rerequests > 100000) {
        throw std::invalid_argument("--max-rerequests: must be 0..100000");
    }
    HilOptions h;
    h.lcm_url = a.lcm_url;
    h.command_timeout_s = a.command_timeout_ms / 1000.0;
    h.max_rerequests = a.max_rerequests;
    h.realtime = a.realtime;
    h.drop_prob = a.drop;
    h.dup_prob = a.dup;
    h.seed = a.seed;
    return h;
}

std::string options_json(const RunArgs &a, const RunSpec &spec) {
    const auto &o = spec.options;
    nlohmann::json j = {{"path", a.path},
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
                        {"adapt_km", o.adapt_km},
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
                         {"valmin_q16", m.valmin},
                         {"pos_limit_q16", m.pos_limit}};
    for (const char *k : {"k", "k1", "k2", "km", "vsat"}) {
        fw[std::string(k) + "_q16"] = nlohmann::json::array();
    }
    for (int i = 0; i < 3; i++) {
        fw["k_q16"].push_back(m.k[i]);
        fw["k1_q16"].push_back(m.k1[i]);
        fw["k2_q16"].push_back(m.k2[i]);
        fw["km_q16"].push_back(m.km[i]);
        fw["vsat_q16"].push_back(m.vsat[i]);
    }
    j["firmware"] = fw;
    return j.dump();
}

void log_run(Session &session, EventLogWriter &log, const RunArgs &a, const std::string &mode) {
    session.set_sink([&log](const std::string &ch, const std::vector<uint8_t> &b, int64_t t) {
        log.write(ch, b, t);
    });
    session.log(PFR_CH_RUN_INFO, make_run_info(a, session.spec(), mode));
}

pfr::run_info_t make_run_info(const RunArgs &a, const RunSpec &spec, const std::string &mode) {
    pfr::run_info_t ri{};
    ri.utime = 0;
    ri.run_id = spec.run_id;
    ri.version = 1;
    ri.path = a.path;
    ri.mode = mode;
    ri.robot = a.robot;
    ri.options_json = options_json(a, spec);
    ri.tick_s = spec.options.tick_s;
    ri.ro = spec.options.ro;
    ri.num_waypoints = static_cast<int32_t>(spec.waypoints_in.size());
    for (const auto &w : spec.waypoints_in) {
        ri.waypoints_in.push_back({w[0], w[1], w[2]});
    }
    return ri;
}

} // namespace pfr::run
