// The plant side of a run: the plant simulator, the waypoint streamer and the run record, driven
// one tick at a time by the MCU's drive commands. SIL and HIL both run exactly this.
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pfr/drive_command_t.hpp"
#include "pfr/mcu_config_t.hpp"
#include "pfr/mcu_control_t.hpp"
#include "pfr/mcu_status_t.hpp"
#include "pfr/plant_truth_t.hpp"
#include "pfr/kinematics/kinematics.hpp"
#include "pfr/plant/arm.hpp"
#include "pfr/plant/plant.hpp"
#include "pfr/robot/robot.hpp"
#include "pfr/run/command_hash.hpp"
#include "pfr/run/options.hpp"
#include "pfr/run/streamer.hpp"
#include "pfr/run/trace.hpp"
#include "pfr/sensor_state_t.hpp"
#include "pfr/waypoint_chunk_t.hpp"

namespace pfr::run {

enum class Outcome {
    kRunning = 0,
    kDone = 1,           // every waypoint completed exactly once, in order
    kMcuFault = 2,       // the MCU reported a fault (see fault_code)
    kTimeout = 3,        // simulated time ran past max_time_s
    kOrderViolation = 4, // a waypoint completed out of order, twice, or not at all
    kMcuLost = 5,        // the MCU stopped answering (HIL)
    kBadMessage = 6,     // the MCU sent something impossible
    kPlantDiverged = 7,  // the plant's state is no longer finite (e.g. the listing's dynamics)
    kInterrupted = 8     // SIGINT or SIGTERM: stopped cleanly between ticks (see stop_requested)
};
const char *to_string(Outcome o);

// Joint waypoints (rad) as the references the MCU gets, in q16.
std::vector<JointPoint> to_q16(const std::vector<kinematics::Vec3> &q);
// Tip waypoints (inches) of the cartesian robot as its joint references: motor rad = tip / RO.
std::vector<JointPoint> to_joints(const std::vector<Vec3> &wps, double ro);

// Everything a run needs. Waypoints are tip positions in inches; the robot's kinematics turns
// them (and options.start_in) into joint waypoints.
struct RunSpec {
    std::string name;
    std::vector<Vec3> waypoints_in; // the tip path as generated, inches
    RunOptions options;
    // The robot (kinematics, plant, servo data). Null: the cartesian robot of `plant` with RO =
    // options.ro (what tests that build a spec by hand get).
    std::shared_ptr<const robot::Robot> robot;
    plant::CartesianOptions plant;
    plant::SensorOptions sensors;
    uint64_t sensor_seed = 1;
    int32_t run_id = 1;
    // Joint-space runs (pfr step --joint): the joint path as given, instead of converting
    // waypoints_in (which should then be its tip conversion, for the report).
    std::optional<kinematics::JointPath> joints;
};

// The robot's kinematics and plant for a spec (the null robot: cartesian, see RunSpec).
std::unique_ptr<kinematics::Kinematics> make_kinematics(const RunSpec &spec);
std::unique_ptr<plant::Arm> make_arm(const RunSpec &spec);
// The spec's path as joint waypoints. Throws kinematics::KinematicsError naming the point.
kinematics::JointPath convert_path(const RunSpec &spec);
// The model KM each waypoint carries when options.km_schedule_pose (the arm's stall
// acceleration per volt at the waypoint's pose, clamped to the firmware's range), else empty.
std::vector<JointPoint> scheduled_km(const RunSpec &spec, const plant::Arm &arm,
                                     const kinematics::JointPath &jp);
// Each waypoint's own time in servo ticks when options.max_dv_in_s > 0 (pfr::path::corner_times
// on the tip waypoints as the run executes them), else empty.
std::vector<int32_t> scheduled_ticks(const RunSpec &spec, const kinematics::JointPath &jp);
// The run's time limit in ticks: --max-time, or derived from the path (auto_max_time_s) plus
// what --max-dv's slower waypoints add (`ticks`: scheduled_ticks). Throws std::invalid_argument
// naming --max-ticks, with the estimated log and trace size, when it exceeds options.max_ticks.
uint64_t tick_limit(const RunSpec &spec, const std::vector<int32_t> &ticks);
// The spec's kinematics as JSON (summary.json's config.kinematics; a log reader rebuilds the
// conversion back to the tip from it), and back. from_json throws std::invalid_argument.
nlohmann::json kinematics_json(const RunSpec &spec);
std::unique_ptr<kinematics::Kinematics> kinematics_from_json(const nlohmann::json &j);

// The plant truth of `tick` as the run logs it (PFR_TRUTH): the state `s` before that tick's
// command (`volt_q16`, three Q15.16 volts) is applied, the tip through `kin`. Session and
// PlantReplay both build it here, so a replay's bytes are the run's.
pfr::plant_truth_t truth_message(const kinematics::Kinematics &kin, const plant::CartesianState &s,
                                 const int32_t *volt_q16, uint64_t tick, double tick_s);

// Re-simulates the plant of a run from the commands it applied, as its Session did: the same
// robot (its TOML text and overrides), start, tick and RK4 substeps, so the same truth bit for
// bit. What a commands-only log (--log commands) replays its truth from; replay_json() is what
// such a log carries (options_json's "replay").
class PlantReplay {
  public:
    // From options_json's "replay" record: {"robot_toml", "robot_file", "robot_set",
    // "start_q", "substeps"}. Throws std::invalid_argument (or robot::RobotError) naming what is
    // missing or wrong.
    PlantReplay(const nlohmann::json &replay, double tick_s);
    // The truth of `tick`, whose command carries `volt_q16`; then step() applies it.
    pfr::plant_truth_t truth(uint64_t tick, const int32_t *volt_q16) const {
        return truth_message(*kin_, state_, volt_q16, tick, tick_s_);
    }
    plant::StepStatus step(uint64_t tick, const int32_t *volt_q16);
    // The record for a run of `spec` (null when it has no robot: a hand-built spec's plant is not
    // a robot file, and its log keeps every truth).
    static nlohmann::json replay_json(const RunSpec &spec);

  private:
    std::unique_ptr<kinematics::Kinematics> kin_;
    std::unique_ptr<plant::Arm> arm_;
    std::unique_ptr<plant::Arm::Stepper> stepper_;
    plant::CartesianState state_;
    double tick_s_;
    int substeps_;
};

// Sink for every message of the run, as LCM would carry it: channel, encoded bytes, sim time.
using MessageSink = std::function<void(const std::string &channel,
                                       const std::vector<uint8_t> &bytes, int64_t utime)>;

class Session {
  public:
    explicit Session(const RunSpec &spec, double retransmit_s = 0.02);

    const RunSpec &spec() const { return spec_; }
    pfr::mcu_config_t config_message() const;
    pfr::mcu_control_t control_message(int8_t op) const;
    // The sensor state for the current tick.
    pfr::sensor_state_t state_message() const;

    void set_sink(MessageSink sink) { sink_ = std::move(sink); }
    // A second sink, e.g. the HIL plant publishing PFR_TRUTH on the bus; empty: none.
    void set_tap(MessageSink tap) { tap_ = std::move(tap); }
    // Record a message in the run log (the callers pass what they send and receive).
    template <typename Msg> void log(const std::string &channel, const Msg &m) {
        if (sink_ || tap_) {
            std::vector<uint8_t> b;
            encode(m, b);
            emit(channel, b);
        }
    }
    // The log's last event, PFR_RUN_END (run_end_t): ticks, the command hash, the log hash and
    // the outcome. run_sil and run_hil_plant write it when the run ends, however it ends.
    // Returns its encoding (HIL publishes it again).
    std::vector<uint8_t> log_end();

    void on_status(const pfr::mcu_status_t &st);
    // Returns true when the command was for the current tick and was applied (the plant moved
    // one tick); false for a stale/duplicate/foreign one (ignored, counted).
    bool on_command(const pfr::drive_command_t &cmd);
    // Waypoint chunks to send now (`now_s`: wall clock in HIL, simulated time in SIL).
    std::vector<pfr::waypoint_chunk_t> poll_chunks(double now_s) { return streamer_.poll(now_s); }
    const Streamer &streamer() const { return streamer_; }

    void fail(Outcome why, const std::string &message);
    bool finished() const { return outcome_ != Outcome::kRunning; }
    Outcome outcome() const { return outcome_; }
    const std::string &message() const { return message_; }
    int fault_code() const { return fault_code_; }

    uint64_t tick() const { return tick_; }
    double sim_time_s() const { return static_cast<double>(tick_) * spec_.options.tick_s; }
    // std::llround of the simulated time in us, without libm's call (twice a tick): us >= 0, and
    // below 2^52 us - trunc(us) is exact; above it every double is an integer.
    int64_t sim_utime() const {
        const double us = sim_time_s() * 1e6;
        if (!(us < 9.0e18)) {
            return static_cast<int64_t>(std::llround(us));
        }
        const auto t = static_cast<int64_t>(us);
        return t + (us - static_cast<double>(t) >= 0.5 ? 1 : 0);
    }
    uint64_t command_hash() const { return hash_; }
    uint64_t stale_commands() const { return stale_; }
    double completion_time_s() const { return completion_s_; }
    const Trace &trace() const { return trace_; }
    // The path as the MCU gets it (joint waypoints) and its direct conversion back to the tip.
    const kinematics::JointPath &joint_path() const { return joints_; }
    const plant::CartesianState &plant_state() const { return state_; }
    // Peak |waypoint - tip| per axis over all advances, inches (tip space: the direct
    // conversion of the waypoint against the simulated joints converted back).
    Vec3 peak_path_error_in() const;
    // Peak |joint waypoint - motor angle| per joint over all advances, rad.
    Vec3 peak_joint_error_rad() const;
    uint32_t underrun_ticks() const { return underruns_; }

    // FNV-1a 64 over the encoded bytes of each applied command and its truth (run_end_t), while
    // a sink or tap takes the messages.
    uint64_t log_hash() const { return log_hash_; }

  private:
    void record(const pfr::drive_command_t &cmd);
    template <typename Msg> static void encode(const Msg &m, std::vector<uint8_t> &b) {
        b.resize(static_cast<size_t>(m.getEncodedSize()));
        m.encode(b.data(), 0, static_cast<int>(b.size()));
    }
    void emit(const std::string &channel, const std::vector<uint8_t> &b) {
        if (sink_) {
            sink_(channel, b, sim_utime());
        }
        if (tap_) {
            tap_(channel, b, sim_utime());
        }
    }

    RunSpec spec_;
    std::unique_ptr<kinematics::Kinematics> kin_;
    std::unique_ptr<plant::Arm> arm_;
    std::unique_ptr<plant::Arm::Stepper> stepper_; // arm_'s step at the run's tick and substeps
    kinematics::JointPath joints_;
    plant::CartesianState state_;
    std::mt19937_64 rng_;
    plant::Sensors sensors_;
    Streamer streamer_;
    MessageSink sink_;
    MessageSink tap_;
    uint64_t tick_ = 0;
    uint64_t max_ticks_;
    uint64_t done_tick_ = 0;
    bool done_seen_ = false;
    uint64_t settle_ticks_;
    uint32_t next_done_ = 0;
    uint64_t hash_ = kCommandHashInit;
    uint64_t log_hash_ = kCommandHashInit;
    std::vector<uint8_t> scratch_; // record()'s encodings, reused
    uint64_t stale_ = 0;
    uint32_t underruns_ = 0;
    double completion_s_ = -1.0;
    Outcome outcome_ = Outcome::kRunning;
    std::string message_;
    int fault_code_ = 0;
    Trace trace_;
    uint64_t trace_stride_ = 1;
};

} // namespace pfr::run
