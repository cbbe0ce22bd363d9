// The plant side of a run: plant stepping, waypoint bookkeeping, command hash, trace.
// SPDX-License-Identifier: MIT
#include "pfr/run/session.hpp"

#include "pfr/run/command_hash.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

#include "pfr/common/fixq.hpp"
#include "pfr/path/retime.hpp"
#include "pfr/plant_truth_t.hpp"
#include "pfr/run_end_t.hpp"
#include "pfr_channels.h"

extern "C" {
#include "seq.h"
}

namespace pfr::run {

const char *to_string(Outcome o) {
    switch (o) {
    case Outcome::kRunning:
        return "running";
    case Outcome::kDone:
        return "done";
    case Outcome::kMcuFault:
        return "mcu-fault";
    case Outcome::kTimeout:
        return "timeout";
    case Outcome::kOrderViolation:
        return "order-violation";
    case Outcome::kMcuLost:
        return "mcu-lost";
    case Outcome::kPlantDiverged:
        return "plant-diverged";
    case Outcome::kBadMessage:
        return "bad-message";
    case Outcome::kInterrupted:
        return "interrupted";
    }
    return "?";
}

std::vector<JointPoint> to_q16(const std::vector<kinematics::Vec3> &q) {
    std::vector<JointPoint> out;
    out.reserve(q.size());
    for (const auto &w : q) {
        JointPoint p{};
        for (size_t j = 0; j < 3; j++) {
            p[j] = fixq::from_double(w[static_cast<Eigen::Index>(j)]);
        }
        out.push_back(p);
    }
    return out;
}

namespace {
kinematics::Vec3 eig(const Vec3 &v) {
    return {v[0], v[1], v[2]};
}
Vec3 arr(const kinematics::Vec3 &v) {
    return {v[0], v[1], v[2]};
}
} // namespace

std::vector<JointPoint> to_joints(const std::vector<Vec3> &wps, double ro) {
    std::vector<kinematics::Vec3> tip;
    tip.reserve(wps.size());
    for (const auto &w : wps) {
        tip.push_back(eig(w));
    }
    return to_q16(kinematics::CartesianKinematics(ro).to_joints(kinematics::Vec3::Zero(), tip).q);
}

std::unique_ptr<kinematics::Kinematics> make_kinematics(const RunSpec &spec) {
    if (spec.robot) {
        return spec.robot->make_kinematics();
    }
    return std::make_unique<kinematics::CartesianKinematics>(spec.options.ro);
}

std::unique_ptr<plant::Arm> make_arm(const RunSpec &spec) {
    if (spec.robot) {
        return spec.robot->make_arm();
    }
    return std::make_unique<plant::CartesianArm>(plant::CartesianModel(spec.plant));
}

kinematics::JointPath convert_path(const RunSpec &spec) {
    if (spec.joints) {
        return *spec.joints;
    }
    std::vector<kinematics::Vec3> tip;
    tip.reserve(spec.waypoints_in.size());
    for (const auto &w : spec.waypoints_in) {
        tip.push_back(eig(w));
    }
    return make_kinematics(spec)->to_joints(eig(spec.options.start_in), tip);
}

namespace {

// Room for `n` trace samples, once, up front: growing by doubling copied the trace about twice
// and touched twice the memory. Untouched capacity costs no memory. The buffer is then filled
// front to back, 168 B per tick, and the first touch of fresh memory is what that costs: on the
// 2-core VM this was measured on, 15 us per 4 KiB page (~600 ns per tick, far more than the
// rest of the tick); advised for transparent huge pages, 0.3-8 us per 4 KiB (a 2 MiB fault
// zeroes and maps the lot at once; the upper figure when the hypervisor must back it too).
// Advice only: where it is refused or THP is off, nothing changes but speed.
void reserve_trace(std::vector<TraceSample> &v, uint64_t n) {
    v.reserve(static_cast<size_t>(n));
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const auto page = static_cast<uintptr_t>(sysconf(_SC_PAGESIZE));
    const auto begin = reinterpret_cast<uintptr_t>(v.data());
    if (page > 0u) {
        // Whole pages: the start rounded down (the allocator's header page joins the range,
        // which is harmless), the end down.
        const uintptr_t first = begin / page * page;
        const uintptr_t last = (begin + v.capacity() * sizeof(TraceSample)) / page * page;
        if (last > first) {
            (void)madvise(reinterpret_cast<void *>(first), last - first, MADV_HUGEPAGE);
        }
    }
#endif
}

const char *fault_name(int f) {
    switch (f) {
    case SEQ_FAULT_BAD_CONFIG:
        return "bad configuration";
    case SEQ_FAULT_WAYPOINT_RANGE:
        return "waypoint out of range";
    case SEQ_FAULT_FIFO_OVERFLOW:
        return "waypoint FIFO overflow";
    case SEQ_FAULT_SENSOR_RANGE:
        return "measured position out of range";
    case SEQ_FAULT_EXTERNAL:
        return "stopped (external/watchdog)";
    default:
        return "unknown fault";
    }
}
} // namespace

nlohmann::json kinematics_json(const RunSpec &spec) {
    const auto kin = make_kinematics(spec);
    if (const auto *a = dynamic_cast<const kinematics::ArticulatedKinematics *>(kin.get())) {
        const auto &o = a->options();
        return {{"type", "articulated"},
                {"elbow", o.elbow == kinematics::Elbow::kDown ? "down" : "up"},
                {"keep_out_in", o.keep_out},
                {"car_limit", o.car_limit},
                {"car_scale", o.car_scale},
                {"car_scale_max", o.car_scale_max},
                {"sph_limit", o.sph_limit},
                {"sph_scale", o.sph_scale},
                {"sph_scale_max", o.sph_scale_max},
                {"usp_scale", o.usp_scale}};
    }
    return {{"type", "cartesian"}, {"ro_in_per_rad", spec.options.ro}};
}

std::unique_ptr<kinematics::Kinematics> kinematics_from_json(const nlohmann::json &j) {
    try {
        const std::string type = j.at("type").get<std::string>();
        if (type == "cartesian") {
            return std::make_unique<kinematics::CartesianKinematics>(
                j.at("ro_in_per_rad").get<double>());
        }
        if (type == "articulated") {
            kinematics::ConversionOptions o;
            o.elbow = j.at("elbow").get<std::string>() == "down" ? kinematics::Elbow::kDown
                                                                 : kinematics::Elbow::kUp;
            o.keep_out = j.at("keep_out_in").get<double>();
            o.car_limit = j.at("car_limit").get<bool>();
            o.car_scale = j.at("car_scale").get<double>();
            o.car_scale_max = j.at("car_scale_max").get<double>();
            o.sph_limit = j.at("sph_limit").get<bool>();
            o.sph_scale = j.at("sph_scale").get<double>();
            o.sph_scale_max = j.at("sph_scale_max").get<double>();
            o.usp_scale = j.at("usp_scale").get<double>();
            return std::make_unique<kinematics::ArticulatedKinematics>(o);
        }
        throw std::invalid_argument("unknown kinematics type \"" + type + "\"");
    } catch (const nlohmann::json::exception &e) {
        throw std::invalid_argument(std::string("kinematics: ") + e.what());
    }
}

std::vector<JointPoint> scheduled_km(const RunSpec &spec, const plant::Arm &arm,
                                     const kinematics::JointPath &jp) {
    std::vector<JointPoint> km;
    if (!spec.options.km_schedule_pose) {
        return km;
    }
    km.reserve(jp.q.size());
    for (const auto &q : jp.q) {
        const Eigen::Vector3d k = arm.stall_km(q);
        JointPoint p{};
        for (size_t j = 0; j < 3; j++) {
            // The firmware's KM range (servo_consts_init): (0, 1000] rad/s^2 per V.
            const double v = std::clamp(k[static_cast<Eigen::Index>(j)], 1.0 / 65536.0, 1000.0);
            p[j] = fixq::from_double(v);
        }
        km.push_back(p);
    }
    return km;
}

std::vector<int32_t> scheduled_ticks(const RunSpec &spec, const kinematics::JointPath &jp) {
    std::vector<int32_t> ticks;
    const auto &o = spec.options;
    if (o.max_dv_in_s <= 0.0) {
        return ticks;
    }
    const auto pt = [](const kinematics::Vec3 &v) { return pfr::path::Point3{v[0], v[1], v[2]}; };
    std::vector<pfr::path::Point3> tip;
    tip.reserve(jp.tip.size());
    for (const auto &v : jp.tip) {
        tip.push_back(pt(v));
    }
    const std::vector<double> t =
        pfr::path::corner_times(pt(jp.start_tip), tip, o.interval_s, o.max_dv_in_s);
    const int64_t tstep = std::llround(o.interval_s / o.tick_s); // make_mcu_config's
    ticks.reserve(t.size());
    for (double s : t) {
        // Up to whole ticks (never faster than planned); the nominal interval stays exact.
        const double n = s / o.tick_s;
        int64_t k = static_cast<int64_t>(std::ceil(n - 1e-6));
        k = std::max(k, tstep);
        if (k > static_cast<int64_t>(SEQ_MAX_WAYPOINT_TICKS)) {
            throw std::invalid_argument("--max-dv: a waypoint would take more than 2^24 ticks (" +
                                        std::to_string(s) + " s); raise --max-dv");
        }
        ticks.push_back(static_cast<int32_t>(k));
    }
    return ticks;
}

uint64_t tick_limit(const RunSpec &spec, const std::vector<int32_t> &ticks) {
    const auto &o = spec.options;
    const double limit_s = auto_max_time_s(o, spec.waypoints_in.size());
    double n = std::ceil(limit_s / o.tick_s);
    if (o.max_time_s <= 0.0) {
        // Waypoints slowed down for corners (--max-dv) take longer than the interval.
        const int64_t tstep = std::llround(o.interval_s / o.tick_s);
        for (int32_t k : ticks) {
            n += static_cast<double>(std::max<int64_t>(0, k - tstep));
        }
    }
    if (n > static_cast<double>(o.max_ticks)) {
        char msg[512];
        std::snprintf(msg, sizeof msg,
                      "--max-ticks: this run may take up to %.0f ticks (%.6g s of simulated time "
                      "at %g s per tick%s): about %.1f GB of run.lcmlog (%.1f GB with --log "
                      "full), %.1f GB of trace.csv with --trace full; "
                      "the cap is %llu ticks: raise it with --max-ticks, or lower --max-time",
                      n, n * o.tick_s, o.tick_s,
                      o.max_time_s > 0.0 ? ", --max-time" : ", the limit derived from the path",
                      n * kCommandsLogBytesPerTick / 1e9, n * kLogBytesPerTick / 1e9,
                      n * kTraceCsvBytesPerTick / 1e9,
                      static_cast<unsigned long long>(o.max_ticks));
        throw std::invalid_argument(msg);
    }
    return static_cast<uint64_t>(n);
}

namespace {
// Tick `tick`'s command applied to the plant, as Session::on_command applies it.
plant::StepStatus apply_volts(const plant::Arm::Stepper &stepper, plant::CartesianState &s,
                              const int32_t *volt_q16, uint64_t tick, double tick_s) {
    Eigen::Vector3d v;
    for (int j = 0; j < 3; j++) {
        v[j] = fixq::to_double(volt_q16[j]);
    }
    return stepper.step(s, v, static_cast<double>(tick) * tick_s);
}
} // namespace

Session::Session(const RunSpec &spec, double retransmit_s)
    : spec_(spec), kin_(make_kinematics(spec)), arm_(make_arm(spec)), joints_(convert_path(spec)),
      rng_(spec.sensor_seed),
      streamer_(to_q16(joints_.q), spec.run_id, 3, SEQ_FIFO_LEN, retransmit_s,
                scheduled_km(spec, *arm_, joints_), scheduled_ticks(spec, joints_)) {
    validate(spec_.options);
    const auto &o = spec_.options;
    stepper_ = arm_->stepper(o.tick_s, o.plant_substeps);
    state_.theta = joints_.start_q;
    sensors_ = plant::read(state_, spec_.sensors, rng_);
    max_ticks_ = tick_limit(spec_, streamer_.ticks());
    settle_ticks_ = static_cast<uint64_t>(std::llround(o.settle_s / o.tick_s));
    trace_.name = spec_.name;
    trace_.tick_s = o.tick_s;
    trace_.robot = spec_.robot ? spec_.robot->name : std::string("cartesian");
    trace_.joint_space_figures = !kin_->joints_are_tip_axes();
    trace_.path_in = spec_.waypoints_in;
    // Where the desired path begins, as a log reader rebuilds it (the start's direct conversion).
    trace_.start_in = arr(joints_.start_tip);
    for (size_t i = 0; i < joints_.q.size(); i++) {
        trace_.waypoints_in.push_back(arr(joints_.tip[i]));
        trace_.waypoints_q.push_back(arr(joints_.q[i]));
    }
}

pfr::mcu_config_t Session::config_message() const {
    std::array<int32_t, 3> init{};
    for (size_t j = 0; j < 3; j++) {
        init[j] = sensors_.encoder_rad[j];
    }
    // The firmware starts its model and reference at the encoder reading it was configured with.
    auto m = make_mcu_config(spec_.options, spec_.run_id, init,
                             static_cast<int32_t>(spec_.waypoints_in.size()));
    m.utime = sim_utime();
    return m;
}

pfr::mcu_control_t Session::control_message(int8_t op) const {
    pfr::mcu_control_t c{};
    c.utime = sim_utime();
    c.run_id = spec_.run_id;
    c.op = op;
    return c;
}

pfr::sensor_state_t Session::state_message() const {
    pfr::sensor_state_t s{};
    s.utime = sim_utime();
    s.tick = static_cast<int64_t>(tick_);
    s.run_id = spec_.run_id;
    s.num_joints = 3;
    for (size_t j = 0; j < 3; j++) {
        s.pos[j] = sensors_.encoder_rad[j];
        s.vel[j] = sensors_.tach_rad_s[j];
    }
    return s;
}

void Session::on_status(const pfr::mcu_status_t &st) {
    if (st.run_id != spec_.run_id) {
        return;
    }
    streamer_.on_report(st.ticks, st.chunk_ack, st.fifo_free);
}

void Session::fail(Outcome why, const std::string &message) {
    if (outcome_ == Outcome::kRunning) {
        outcome_ = why;
        message_ = message;
    }
}

bool Session::on_command(const pfr::drive_command_t &cmd) {
    if (finished() || cmd.run_id != spec_.run_id || cmd.tick != static_cast<int64_t>(tick_)) {
        stale_++;
        return false;
    }
    if (cmd.num_joints != 3 || cmd.state < 0 || cmd.state > 3 || cmd.done_count < 0 ||
        cmd.done_count > SEQ_FIFO_LEN + 1) {
        fail(Outcome::kBadMessage, "drive command for tick " + std::to_string(tick_) +
                                       ": impossible contents (num_joints/state/done_count)");
        return false;
    }
    streamer_.on_report(cmd.tick + 1, cmd.chunk_ack, cmd.fifo_free);
    // Each waypoint must complete exactly once, in order.
    for (int32_t i = 0; i < cmd.done_count; i++) {
        const int64_t idx = static_cast<int64_t>(cmd.done_first) + i;
        if (idx != static_cast<int64_t>(next_done_) ||
            idx >= static_cast<int64_t>(spec_.waypoints_in.size())) {
            std::ostringstream m;
            m << "tick " << tick_ << ": waypoint " << idx << " reported done, expected "
              << next_done_;
            fail(Outcome::kOrderViolation, m.str());
            return false;
        }
        Advance a;
        a.index = static_cast<uint32_t>(idx);
        a.tick = tick_;
        a.t = sim_time_s();
        a.waypoint_in = trace_.waypoints_in[static_cast<size_t>(idx)];
        a.tip_in = arr(kin_->to_tip(state_.theta));
        a.waypoint_q = trace_.waypoints_q[static_cast<size_t>(idx)];
        a.joint_q = arr(state_.theta);
        for (size_t j = 0; j < 3; j++) {
            a.model_q[j] = fixq::to_double(cmd.model_pos[j]);
        }
        trace_.advances.push_back(a);
        next_done_++;
    }
    if (cmd.underrun) {
        underruns_++;
    }
    record(cmd);

    // FNV-1a 64 over every command's voltages (raw Q15.16, little-endian), in tick order.
    hash_ = command_hash_add(hash_, cmd.volt);

    const auto st = apply_volts(*stepper_, state_, cmd.volt, tick_, spec_.options.tick_s);
    tick_++;
    sensors_ = plant::read(state_, spec_.sensors, rng_);
    if (st != plant::StepStatus::kOk) {
        fail(Outcome::kPlantDiverged,
             "the plant's state is no longer finite after tick " + std::to_string(tick_ - 1) +
                 " (" + arm_->dynamics() +
                 " dynamics; the RSIMREV1 listing's equations are not energy-conserving and "
                 "diverge with heavier links or loads: see README, or --dynamics lagrange)");
        return true;
    }

    if (cmd.state == SEQ_FAULT) {
        fault_code_ = cmd.fault;
        fail(Outcome::kMcuFault, std::string("MCU fault at tick ") + std::to_string(tick_ - 1) +
                                     ": " + fault_name(cmd.fault));
    } else if (cmd.state == SEQ_DONE && !done_seen_) {
        done_seen_ = true;
        done_tick_ = tick_ - 1;
        completion_s_ = static_cast<double>(done_tick_) * spec_.options.tick_s;
        if (next_done_ != spec_.waypoints_in.size()) {
            fail(Outcome::kOrderViolation, "sequencer done after " + std::to_string(next_done_) +
                                               " of " + std::to_string(spec_.waypoints_in.size()) +
                                               " waypoints");
        }
    }
    if (done_seen_ && tick_ > done_tick_ + settle_ticks_) {
        outcome_ = outcome_ == Outcome::kRunning ? Outcome::kDone : outcome_;
    } else if (!finished() && tick_ >= max_ticks_) {
        fail(Outcome::kTimeout,
             "no completion within " +
                 std::to_string(static_cast<double>(max_ticks_) * spec_.options.tick_s) +
                 " s of simulated time (" + std::to_string(next_done_) + " of " +
                 std::to_string(spec_.waypoints_in.size()) + " waypoints done)");
    }
    return true;
}

std::vector<uint8_t> Session::log_end() {
    pfr::run_end_t e{};
    e.utime = sim_utime();
    e.run_id = spec_.run_id;
    e.ticks = static_cast<int64_t>(tick_);
    e.command_hash = static_cast<int64_t>(hash_);
    e.log_hash = static_cast<int64_t>(log_hash_);
    e.outcome = to_string(outcome_);
    e.message = message_;
    std::vector<uint8_t> b;
    encode(e, b);
    emit(PFR_CH_RUN_END, b);
    return b;
}

pfr::plant_truth_t truth_message(const kinematics::Kinematics &kin, const plant::CartesianState &s,
                                 const int32_t *volt_q16, uint64_t tick, double tick_s) {
    const Eigen::Vector3d tip = kin.to_tip(s.theta);
    const Eigen::Vector3d tipv = kin.tip_velocity(s.theta, s.omega);
    pfr::plant_truth_t tr{};
    tr.t = static_cast<double>(tick) * tick_s;
    tr.utime = static_cast<int64_t>(std::llround(tr.t * 1e6));
    tr.tick = static_cast<int64_t>(tick);
    tr.num_joints = 3;
    for (int j = 0; j < 3; j++) {
        tr.joint_pos[j] = s.theta[j];
        tr.joint_vel[j] = s.omega[j];
        tr.current[j] = s.current[j];
        tr.volt[j] = fixq::to_double(volt_q16[j]);
        tr.tip_pos[j] = tip[j];
        tr.tip_vel[j] = tipv[j];
    }
    return tr;
}

PlantReplay::PlantReplay(const nlohmann::json &replay, double tick_s) : tick_s_(tick_s) {
    if (!replay.is_object()) {
        throw std::invalid_argument("no replay record");
    }
    const auto str = [&replay](const char *k) {
        if (!replay.contains(k) || !replay[k].is_string()) {
            throw std::invalid_argument(std::string("replay.") + k + ": missing or not a string");
        }
        return replay[k].get<std::string>();
    };
    std::vector<std::string> sets;
    if (!replay.contains("robot_set") || !replay["robot_set"].is_array()) {
        throw std::invalid_argument("replay.robot_set: missing or not an array");
    }
    for (const auto &v : replay["robot_set"]) {
        if (!v.is_string()) {
            throw std::invalid_argument("replay.robot_set: not an array of strings");
        }
        sets.push_back(v.get<std::string>());
    }
    const auto &q = replay.value("start_q", nlohmann::json());
    if (!q.is_array() || q.size() != 3) {
        throw std::invalid_argument("replay.start_q: want 3 numbers");
    }
    for (size_t j = 0; j < 3; j++) {
        if (!q[j].is_number() || !std::isfinite(q[j].get<double>())) {
            throw std::invalid_argument("replay.start_q: want 3 finite numbers");
        }
        state_.theta[static_cast<int>(j)] = q[j].get<double>();
    }
    const auto &n = replay.value("substeps", nlohmann::json());
    if (!n.is_number_integer() || n.get<int64_t>() < 1 || n.get<int64_t>() > 1000) {
        throw std::invalid_argument("replay.substeps: want an integer in [1, 1000]");
    }
    substeps_ = n.get<int>();
    if (!(std::isfinite(tick_s) && tick_s > 0)) {
        throw std::invalid_argument("tick_s: not a positive number");
    }
    const robot::Robot rb = robot::parse(str("robot_toml"), str("robot_file"), sets);
    kin_ = rb.make_kinematics();
    arm_ = rb.make_arm();
    stepper_ = arm_->stepper(tick_s_, substeps_);
}

plant::StepStatus PlantReplay::step(uint64_t tick, const int32_t *volt_q16) {
    return apply_volts(*stepper_, state_, volt_q16, tick, tick_s_);
}

nlohmann::json PlantReplay::replay_json(const RunSpec &spec) {
    if (!spec.robot) {
        return nullptr;
    }
    const kinematics::JointPath jp = convert_path(spec);
    return {{"robot_toml", spec.robot->source},
            {"robot_file", spec.robot->file},
            {"robot_set", spec.robot->overrides},
            {"start_q", {jp.start_q[0], jp.start_q[1], jp.start_q[2]}},
            {"substeps", spec.options.plant_substeps}};
}

void Session::record(const pfr::drive_command_t &cmd) {
    const bool logged = sink_ || tap_;
    // trace_stride_ is a power of two (it only ever doubles), so the mask is the modulo.
    const bool sampled = spec_.options.keep_trace && (tick_ & (trace_stride_ - 1u)) == 0;
    if (!logged && !sampled) {
        return;
    }
    Vec3 tip, tipv;
    if (logged) {
        const pfr::plant_truth_t tr =
            truth_message(*kin_, state_, cmd.volt, tick_, spec_.options.tick_s);
        tip = {tr.tip_pos[0], tr.tip_pos[1], tr.tip_pos[2]};
        tipv = {tr.tip_vel[0], tr.tip_vel[1], tr.tip_vel[2]};
        // The applied command's bytes as logged (the port logged this same message), then its
        // truth's: what a reader pairs up, so PFR_RUN_END's log_hash checks every tick.
        encode(cmd, scratch_);
        log_hash_ = fnv1a_add(log_hash_, scratch_.data(), scratch_.size());
        encode(tr, scratch_);
        log_hash_ = fnv1a_add(log_hash_, scratch_.data(), scratch_.size());
        emit(PFR_CH_TRUTH, scratch_);
    } else {
        tip = arr(kin_->to_tip(state_.theta)); // as truth_message computes them
        tipv = arr(kin_->tip_velocity(state_.theta, state_.omega));
    }
    if (!sampled) {
        return;
    }
    if (trace_.samples.capacity() == 0) {
        // Up front at most 2^18 samples (44 MB of address space, the default cap's 200000 fit);
        // a larger trace_cap grows the vector as before.
        const uint64_t upfront = uint64_t{1} << 18;
        reserve_trace(trace_.samples,
                      std::min({spec_.options.trace_cap, max_ticks_ + 1u, upfront}));
    }
    TraceSample &s = trace_.samples.emplace_back(); // filled in place: no copy of 168 B
    s.tick = tick_;
    s.t = sim_time_s();
    for (size_t j = 0; j < 3; j++) {
        const int jj = static_cast<int>(j);
        s.ref_q[j] = fixq::to_double(cmd.ref[j]);
        s.model_q[j] = fixq::to_double(cmd.model_pos[j]);
        s.joint_q[j] = state_.theta[jj];
        s.joint_vel[j] = state_.omega[jj];
        s.tip_in[j] = tip[j];
        s.tip_vel_in_s[j] = tipv[j];
        s.volt[j] = fixq::to_double(cmd.volt[j]);
        s.current_a[j] = state_.current[jj];
    }
    s.ref_in = arr(kin_->to_tip(eig(s.ref_q)));
    s.model_in = arr(kin_->to_tip(eig(s.model_q)));
    s.wp_index = cmd.wp_index < 0 ? UINT32_MAX : static_cast<uint32_t>(cmd.wp_index);
    if (trace_.samples.size() >= spec_.options.trace_cap) {
        // Keep every other sample and double the stride: even, deterministic decimation.
        size_t w = 0;
        for (size_t r = 0; r < trace_.samples.size(); r += 2) {
            trace_.samples[w++] = trace_.samples[r];
        }
        trace_.samples.resize(w);
        trace_stride_ *= 2;
    }
}

Vec3 Session::peak_joint_error_rad() const {
    Vec3 p{0, 0, 0};
    for (const auto &a : trace_.advances) {
        for (size_t j = 0; j < 3; j++) {
            p[j] = std::max(p[j], std::fabs(a.waypoint_q[j] - a.joint_q[j]));
        }
    }
    return p;
}

Vec3 Session::peak_path_error_in() const {
    Vec3 p{0, 0, 0};
    for (const auto &a : trace_.advances) {
        for (size_t j = 0; j < 3; j++) {
            p[j] = std::max(p[j], std::fabs(a.waypoint_in[j] - a.tip_in[j]));
        }
    }
    return p;
}

} // namespace pfr::run
