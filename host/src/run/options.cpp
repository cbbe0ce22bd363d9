// Run options: validation and the MCU configuration built from them.
// SPDX-License-Identifier: MIT
#include "pfr/run/options.hpp"

#include <cmath>
#include <stdexcept>

#include "pfr/common/fixq.hpp"

extern "C" {
#include "config.h"
}

namespace pfr::run {

const char *to_string(Method m) {
    return m == Method::kPosition ? "position" : "velocity";
}
const char *to_string(Excitation e) {
    return e == Excitation::kStep ? "step" : "ramp";
}
const char *to_string(ServoProfile p) {
    return p == ServoProfile::kPtos ? "ptos" : "thesis";
}

namespace {
void require(bool ok, const std::string &msg) {
    if (!ok) {
        throw std::invalid_argument(msg);
    }
}
int64_t ticks_of(double s, double tick_s) {
    return std::llround(s / tick_s);
}
} // namespace

void validate(const RunOptions &o) {
    require(std::isfinite(o.tick_s) && o.tick_s >= 1e-6 && o.tick_s <= 1e-3,
            "--tick: must be between 1e-6 and 1e-3 s");
    require(o.sample_divider >= 1 && o.sample_divider <= 10000,
            "--sample-divider: must be 1..10000");
    // The firmware's limit on the resync period T = tick * divider (ctl_init: T <= 1 s).
    require(std::llround(o.tick_s * 1e9) * o.sample_divider <= 1000000000LL,
            "--sample-divider: tick x divider (the resync period T) must be at most 1 s");
    require(o.plant_substeps >= 1 && o.plant_substeps <= 1000, "--substeps: must be 1..1000");
    require(std::isfinite(o.tv_s) && ticks_of(o.tv_s, o.tick_s) >= 1 && o.tv_s <= 10.0,
            "--tv: must be at least one tick and at most 10 s");
    require(std::isfinite(o.interval_s) && ticks_of(o.interval_s, o.tick_s) >= 1 &&
                o.interval_s <= 10.0,
            "--interval: must be at least one tick and at most 10 s");
    require(std::isfinite(o.valmin_rad) && o.valmin_rad >= 1.0 / 65536.0 && o.valmin_rad <= 1.0,
            "--valmin: must be between 1.5e-5 (one LSB) and 1 rad");
    require(std::isfinite(o.ro) && o.ro > 0.0 && o.ro <= 10.0, "RO: must be in (0, 10]");
    require(std::isfinite(o.settle_s) && o.settle_s >= 0.0 && o.settle_s <= 100.0,
            "--settle: must be 0..100 s");
    require(std::isfinite(o.max_time_s) && o.max_time_s >= 0.0 && o.max_time_s <= 1e5,
            "--max-time: must be 0..100000 s (0: from the path length)");
    require(o.trace_cap >= 1000, "trace cap: must be >= 1000");
    require(o.max_ticks >= 1000 && o.max_ticks <= (uint64_t{1} << 40),
            "--max-ticks: must be 1000..2^40");
    require(std::isfinite(o.max_dv_in_s) && o.max_dv_in_s >= 0.0 && o.max_dv_in_s <= 1000.0,
            "--max-dv: must be 0..1000 in/s (0: off)");
    require(o.max_dv_in_s == 0.0 || o.method == Method::kVelocity,
            "--max-dv: the velocity method's (it sets each waypoint's time); the position method "
            "takes no time per waypoint");
    for (double s : o.start_in) {
        require(std::isfinite(s) && std::fabs(s / o.ro) < 100.0, "start: outside the workspace");
    }
    for (size_t j = 0; j < 3; j++) {
        const std::string n = " (joint " + std::to_string(j + 1) + ")";
        require(std::isfinite(o.k[j]) && o.k[j] >= 0.0 && o.k[j] <= 10.0, "servo.k: 0..10" + n);
        require(std::isfinite(o.k1[j]) && o.k1[j] > 0.0 && o.k1[j] <= 2.0, "servo.k1: (0, 2]" + n);
        require(std::isfinite(o.k2[j]) && o.k2[j] > 0.0 && o.k2[j] <= 32767.0,
                "servo.k2: (0, 32767]" + n);
        require(std::isfinite(o.km[j]) && o.km[j] >= 1.0 / 65536.0 && o.km[j] <= 1000.0,
                "servo.km: [1.5e-5, 1000]" + n);
        require(std::isfinite(o.vsat[j]) && o.vsat[j] > 0.0 && o.vsat[j] <= 200.0,
                "servo.vsat: (0, 200]" + n);
        require(std::isfinite(o.alpha[j]) && o.alpha[j] >= 1.0 / 64.0 && o.alpha[j] <= 1.0,
                "servo.alpha: [1/64, 1]" + n);
        require(std::isfinite(o.omega[j]) && o.omega[j] >= 1.0 && o.omega[j] <= 20000.0,
                "servo.omega: [1, 20000] rad/s" + n);
    }
    require(std::isfinite(o.pos_limit_rad) && o.pos_limit_rad > 0.0 && o.pos_limit_rad <= 16000.0,
            "servo.pos_limit: (0, 16000] rad");
    require(o.robot_kind == 0 || o.robot_kind == 1, "robot kind: 0 or 1");
    require(o.profile == ServoProfile::kThesis || o.profile == ServoProfile::kPtos,
            "--servo: thesis or ptos");
}

void validate(const plant::SensorOptions &s) {
    require(s.encoder_counts_per_rev <= (1u << 24), "--encoder-counts: must be 0..16777216");
    require(std::isfinite(s.tach_resolution_rad_s) && s.tach_resolution_rad_s >= 0.0 &&
                s.tach_resolution_rad_s <= 100.0,
            "--tach-resolution: must be 0..100 rad/s");
    require(std::isfinite(s.encoder_noise_rad) && s.encoder_noise_rad >= 0.0 &&
                s.encoder_noise_rad <= 1.0,
            "--encoder-noise: must be 0..1 rad");
    require(std::isfinite(s.tach_noise_rad_s) && s.tach_noise_rad_s >= 0.0 &&
                s.tach_noise_rad_s <= 100.0,
            "--tach-noise: must be 0..100 rad/s");
}

pfr::mcu_config_t make_mcu_config(const RunOptions &o, int32_t run_id,
                                  const std::array<int32_t, 3> &initial, int32_t num_waypoints) {
    validate(o);
    ctl_config_t d;
    ctl_config_default(&d);
    pfr::mcu_config_t m{};
    m.utime = 0;
    m.run_id = run_id;
    m.version = static_cast<int32_t>(d.version);
    m.robot = static_cast<int8_t>(o.robot_kind);
    m.num_joints = 3;
    m.tick_ns = static_cast<int32_t>(std::llround(o.tick_s * 1e9));
    m.sample_divider = o.sample_divider;
    m.method = static_cast<int8_t>(o.method);
    m.excitation = static_cast<int8_t>(o.excitation);
    m.tv_ticks = static_cast<int32_t>(ticks_of(o.tv_s, o.tick_s));
    m.tstep_ticks = static_cast<int32_t>(ticks_of(o.interval_s, o.tick_s));
    m.adapt_km = o.adapt_km ? 1 : 0;
    m.resync_always = o.resync_always ? 1 : 0;
    m.profile = static_cast<int8_t>(o.profile);
    m.valmin = static_cast<int32_t>(std::llround(o.valmin_rad * 65536.0));
    // The defaults equal ctl_config_default's integers (from_double rounds to nearest as
    // Q16_RATIO does: tests/run checks it).
    m.pos_limit = fixq::from_double(o.pos_limit_rad);
    for (size_t j = 0; j < 3; j++) {
        m.k[j] = fixq::from_double(o.k[j]);
        m.k1[j] = fixq::from_double(o.k1[j]);
        m.k2[j] = fixq::from_double(o.k2[j]);
        m.km[j] = fixq::from_double(o.km[j]);
        m.vsat[j] = fixq::from_double(o.vsat[j]);
        m.alpha[j] = fixq::from_double(o.alpha[j]);
        m.omega[j] = fixq::from_double(o.omega[j]);
        m.initial_pos[j] = initial[j];
    }
    m.num_waypoints = num_waypoints;
    return m;
}

double auto_max_time_s(const RunOptions &o, size_t points) {
    if (o.max_time_s > 0.0) {
        return o.max_time_s;
    }
    // Generous: a position-method waypoint of the thesis' sizes completes in < 50 ms.
    const double per = o.method == Method::kVelocity ? o.interval_s : 0.25;
    return 1.0 + static_cast<double>(points) * per + o.settle_s;
}

} // namespace pfr::run
