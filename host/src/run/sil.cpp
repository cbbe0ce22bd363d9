// SIL runner: Session <-> firmware app in one thread; encoded messages except the per-tick pair.
// SPDX-License-Identifier: MIT
#include "pfr/run/sil.hpp"

#include "pfr/run/process.hpp"

#include <chrono>
#include <memory>
#include <string>

#include "pfr_channels.h"

extern "C" {
#include "app.h"
#include "hal_sil.h"
}

namespace pfr::run {

namespace {

// deliver_state copies these field by field; a field added to the .lcm must be added there too
// (this catches most additions; tests/perf/sil_direct_test.cpp, which compares the logged bytes
// with the encoded path's, catches all).
static_assert(sizeof(pfr::sensor_state_t) == sizeof(pfr_sensor_state_t), "sensor_state_t fields");
// The .lcm types' constants are the firmware's enumerations (seq.h), for lcm-spy and readers.
static_assert(pfr::drive_command_t::STATE_IDLE == SEQ_IDLE &&
                  pfr::drive_command_t::STATE_RUNNING == SEQ_RUNNING &&
                  pfr::drive_command_t::STATE_DONE == SEQ_DONE &&
                  pfr::drive_command_t::STATE_FAULT == SEQ_FAULT,
              "drive_command_t state constants");
static_assert(pfr::drive_command_t::FAULT_NONE == SEQ_FAULT_NONE &&
                  pfr::drive_command_t::FAULT_BAD_CONFIG == SEQ_FAULT_BAD_CONFIG &&
                  pfr::drive_command_t::FAULT_WAYPOINT_RANGE == SEQ_FAULT_WAYPOINT_RANGE &&
                  pfr::drive_command_t::FAULT_FIFO_OVERFLOW == SEQ_FAULT_FIFO_OVERFLOW &&
                  pfr::drive_command_t::FAULT_SENSOR_RANGE == SEQ_FAULT_SENSOR_RANGE &&
                  pfr::drive_command_t::FAULT_EXTERNAL == SEQ_FAULT_EXTERNAL,
              "drive_command_t fault constants");
static_assert(pfr::mcu_config_t::PROFILE_THESIS == SERVO_PROFILE_THESIS &&
                  pfr::mcu_config_t::PROFILE_PTOS == SERVO_PROFILE_PTOS,
              "mcu_config_t profile constants");
static_assert(sizeof(pfr::drive_command_t) == sizeof(pfr_drive_command_t),
              "drive_command_t fields");

class SilMcu {
  public:
    explicit SilMcu(Session &s) : s_(s), app_(std::make_unique<app_t>()) {
        hal_init();
        app_init(app_.get(), APP_WATCHDOG_US_DEFAULT);
    }

    template <typename Msg> void deliver(hal_channel_t ch, const char *channel, const Msg &m) {
        s_.log(channel, m);
        buf_.resize(static_cast<size_t>(m.getEncodedSize()));
        m.encode(buf_.data(), 0, static_cast<int>(buf_.size()));
        hal_sil_set_time_us(static_cast<uint32_t>(s_.sim_utime()));
        app_dispatch(app_.get(), ch, buf_.data(), static_cast<uint32_t>(buf_.size()),
                     static_cast<uint32_t>(s_.sim_utime()));
        collect();
    }

    // The per-tick exchange, without the byte codec: the handler app_dispatch calls after
    // decoding, with the fields copied one by one. The lcm encoding of these integer fields is
    // lossless, so the command is the one the encoded path gives (same command hash; HIL still
    // runs the codec); the log gets both messages, encoded, when there is a sink.
    void deliver_state(const pfr::sensor_state_t &m) {
        // Channel names built once, not per tick (Session::log takes a std::string).
        static const std::string kState = PFR_CH_STATE;
        static const std::string kCommand = PFR_CH_COMMAND;
        s_.log(kState, m);
        const auto now_us = static_cast<uint32_t>(s_.sim_utime());
        hal_sil_set_time_us(now_us);
        pfr_sensor_state_t in;
        in.utime = m.utime;
        in.tick = m.tick;
        in.run_id = m.run_id;
        in.num_joints = m.num_joints;
        for (int j = 0; j < 3; j++) {
            in.pos[j] = m.pos[j];
            in.vel[j] = m.vel[j];
        }
        pfr_drive_command_t out;
        if (!app_on_state(app_.get(), &in, now_us, &out)) {
            return; // what app_dispatch does: no reply
        }
        cmd_.utime = out.utime;
        cmd_.tick = out.tick;
        cmd_.run_id = out.run_id;
        cmd_.num_joints = out.num_joints;
        for (int j = 0; j < 3; j++) {
            cmd_.volt[j] = out.volt[j];
            cmd_.ref[j] = out.ref[j];
            cmd_.model_pos[j] = out.model_pos[j];
            cmd_.err[j] = out.err[j];
        }
        cmd_.wp_index = out.wp_index;
        cmd_.done_first = out.done_first;
        cmd_.done_count = out.done_count;
        cmd_.state = out.state;
        cmd_.fault = out.fault;
        cmd_.underrun = out.underrun;
        cmd_.chunk_ack = out.chunk_ack;
        cmd_.fifo_free = out.fifo_free;
        have_cmd_ = true;
        s_.log(kCommand, cmd_);
    }

    const pfr::drive_command_t *last_command() const { return have_cmd_ ? &cmd_ : nullptr; }
    const pfr::mcu_status_t &last_status() const { return status_; }
    void clear_command() { have_cmd_ = false; }

  private:
    void collect() {
        hal_sil_msg_t out[HAL_SIL_OUTBOX];
        const uint32_t n = hal_sil_take(out, HAL_SIL_OUTBOX);
        for (uint32_t i = 0; i < n; i++) {
            const auto &m = out[i];
            const int len = static_cast<int>(m.len);
            if (m.ch == HAL_CH_COMMAND && cmd_.decode(m.data, 0, len) >= 0) {
                have_cmd_ = true;
                s_.log(PFR_CH_COMMAND, cmd_);
            } else if (m.ch == HAL_CH_STATUS && status_.decode(m.data, 0, len) >= 0) {
                s_.log(PFR_CH_STATUS, status_);
                s_.on_status(status_);
            }
        }
    }

    Session &s_;
    std::unique_ptr<app_t> app_; // ~2 KiB; keep it off the stack
    std::vector<uint8_t> buf_;
    pfr::drive_command_t cmd_{};
    pfr::mcu_status_t status_{};
    bool have_cmd_ = false;
};

} // namespace

RunResult run_sil(Session &s, const std::function<void(const pfr::drive_command_t &)> &on_tick) {
    const auto t0 = std::chrono::steady_clock::now();
    SilMcu mcu(s);
    mcu.deliver(HAL_CH_CONFIG, PFR_CH_CONFIG, s.config_message());
    if (!mcu.last_status().configured) {
        s.fail(Outcome::kBadMessage, "MCU rejected the configuration (ctl_status " +
                                         std::to_string(mcu.last_status().config_status) + ")");
    }
    // Initial fill, then start: the same order the plant node uses over LCM.
    for (const auto &c : s.poll_chunks(s.sim_time_s())) {
        mcu.deliver(HAL_CH_WAYPOINTS, PFR_CH_WAYPOINTS, c);
    }
    mcu.deliver(HAL_CH_CONTROL, PFR_CH_CONTROL, s.control_message(pfr::mcu_control_t::OP_START));
    while (!s.finished()) {
        if (stop_requested()) {
            s.fail(Outcome::kInterrupted, stop_message());
            break;
        }
        mcu.clear_command();
        mcu.deliver_state(s.state_message());
        const pfr::drive_command_t *cmd = mcu.last_command();
        if (cmd == nullptr) {
            s.fail(Outcome::kMcuLost, "MCU gave no command for tick " + std::to_string(s.tick()));
            break;
        }
        if (on_tick) {
            on_tick(*cmd);
        }
        s.on_command(*cmd);
        for (const auto &c : s.poll_chunks(s.sim_time_s())) {
            mcu.deliver(HAL_CH_WAYPOINTS, PFR_CH_WAYPOINTS, c);
        }
    }
    s.log_end();
    return result_of(s,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

RunResult result_of(const Session &s, double wall_time_s) {
    RunResult r;
    r.outcome = s.outcome();
    r.message = s.message();
    r.ticks = s.tick();
    r.completion_time_s = s.completion_time_s();
    r.command_hash = s.command_hash();
    r.wall_time_s = wall_time_s;
    return r;
}

LogContents sil_contents(const Session &s, const pfr::run_info_t &info,
                         const std::string &final_state) {
    LogContents out;
    out.info = info;
    out.trace = s.trace();
    out.ticks = s.tick();
    out.command_hash = s.command_hash();
    for (const auto &a : out.trace.advances) {
        out.done_order.push_back(a.index);
    }
    out.final_state = final_state;
    return out;
}

} // namespace pfr::run
