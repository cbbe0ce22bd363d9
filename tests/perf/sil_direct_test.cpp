// SIL's per-tick shortcut (app_on_state called directly, no byte codec) gives the run the encoded
// path gives: same commands, hash, trace and logged bytes.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "pfr/run/args.hpp"
#include "pfr/run/sil.hpp"
#include "pfr_channels.h"

extern "C" {
#include "app.h"
#include "hal_sil.h"
}

namespace pfr::run {
namespace {

// Reference: run_sil of host/src/run/sil.cpp as of commit da7854f, where every message, the
// per-tick sensor state and drive command included, went through lcm-gen encode -> app_dispatch
// -> encode -> decode. Copied verbatim but for the names.
class EncodedMcu {
  public:
    explicit EncodedMcu(Session &s) : s_(s), app_(std::make_unique<app_t>()) {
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
    std::unique_ptr<app_t> app_;
    std::vector<uint8_t> buf_;
    pfr::drive_command_t cmd_{};
    pfr::mcu_status_t status_{};
    bool have_cmd_ = false;
};

RunResult run_sil_encoded(Session &s) {
    EncodedMcu mcu(s);
    mcu.deliver(HAL_CH_CONFIG, PFR_CH_CONFIG, s.config_message());
    if (!mcu.last_status().configured) {
        s.fail(Outcome::kBadMessage, "MCU rejected the configuration (ctl_status " +
                                         std::to_string(mcu.last_status().config_status) + ")");
    }
    for (const auto &c : s.poll_chunks(s.sim_time_s())) {
        mcu.deliver(HAL_CH_WAYPOINTS, PFR_CH_WAYPOINTS, c);
    }
    mcu.deliver(HAL_CH_CONTROL, PFR_CH_CONTROL, s.control_message(pfr::mcu_control_t::OP_START));
    while (!s.finished()) {
        mcu.clear_command();
        mcu.deliver(HAL_CH_STATE, PFR_CH_STATE, s.state_message());
        const pfr::drive_command_t *cmd = mcu.last_command();
        if (cmd == nullptr) {
            s.fail(Outcome::kMcuLost, "MCU gave no command for tick " + std::to_string(s.tick()));
            break;
        }
        s.on_command(*cmd);
        for (const auto &c : s.poll_chunks(s.sim_time_s())) {
            mcu.deliver(HAL_CH_WAYPOINTS, PFR_CH_WAYPOINTS, c);
        }
    }
    s.log_end(); // the end record, as every run log has since (issue 16)
    RunResult r;
    r.outcome = s.outcome();
    r.message = s.message();
    r.ticks = s.tick();
    r.completion_time_s = s.completion_time_s();
    r.command_hash = s.command_hash();
    return r;
}

using Log = std::vector<std::tuple<std::string, std::vector<uint8_t>, int64_t>>;

struct Run {
    RunResult r;
    Log log;
    Trace trace;
};

template <typename F> Run run_with(const RunSpec &spec, F &&runner) {
    Run out;
    Session s(spec);
    s.set_sink([&out](const std::string &ch, const std::vector<uint8_t> &b, int64_t utime) {
        out.log.emplace_back(ch, b, utime);
    });
    out.r = runner(s);
    out.trace = s.trace();
    return out;
}

bool same_sample(const TraceSample &a, const TraceSample &b) {
    return a.tick == b.tick && a.t == b.t && a.ref_in == b.ref_in && a.model_in == b.model_in &&
           a.tip_in == b.tip_in && a.tip_vel_in_s == b.tip_vel_in_s && a.volt == b.volt &&
           a.current_a == b.current_a && a.wp_index == b.wp_index;
}

void expect_same_run(const RunArgs &a) {
    // GIVEN one run spec
    const RunSpec spec = make_spec(a);
    // WHEN it runs through the direct SIL path and through the old all-encoded one, logging
    const Run direct = run_with(spec, [](Session &s) { return run_sil(s); });
    const Run encoded = run_with(spec, [](Session &s) { return run_sil_encoded(s); });
    std::printf("[ sil      ] %s %s %s: %llu ticks, hash %016llx / %016llx, %zu log events\n",
                a.path.c_str(), a.method.c_str(), a.excitation.c_str(),
                static_cast<unsigned long long>(direct.r.ticks),
                static_cast<unsigned long long>(direct.r.command_hash),
                static_cast<unsigned long long>(encoded.r.command_hash), direct.log.size());
    // THEN the outcome, the command stream, every logged message (bytes, order, time) and the
    // trace are the same
    EXPECT_EQ(direct.r.outcome, Outcome::kDone) << direct.r.message;
    EXPECT_EQ(direct.r.outcome, encoded.r.outcome);
    EXPECT_EQ(direct.r.ticks, encoded.r.ticks);
    EXPECT_EQ(direct.r.completion_time_s, encoded.r.completion_time_s);
    EXPECT_EQ(direct.r.command_hash, encoded.r.command_hash);
    ASSERT_EQ(direct.log.size(), encoded.log.size());
    size_t first_diff = direct.log.size();
    for (size_t i = 0; i < direct.log.size() && first_diff == direct.log.size(); i++) {
        if (direct.log[i] != encoded.log[i]) {
            first_diff = i;
        }
    }
    EXPECT_EQ(first_diff, direct.log.size()) << "first differing log event";
    ASSERT_EQ(direct.trace.samples.size(), encoded.trace.samples.size());
    for (size_t i = 0; i < direct.trace.samples.size(); i++) {
        ASSERT_TRUE(same_sample(direct.trace.samples[i], encoded.trace.samples[i]))
            << "trace sample " << i;
    }
    EXPECT_EQ(direct.trace.advances.size(), encoded.trace.advances.size());
}

TEST(PerfSilDirect, CircleMatchesEncodedPath) {
    RunArgs a;
    a.path = "circle";
    a.run_id = 7;
    expect_same_run(a);
}

TEST(PerfSilDirect, Linear1VelocityRampMatchesEncodedPath) {
    RunArgs a;
    a.path = "linear-1";
    a.method = "velocity";
    a.excitation = "ramp";
    a.run_id = 7;
    expect_same_run(a);
}

TEST(PerfSilDirect, AdaptiveKmWithSubstepsMatchesEncodedPath) {
    RunArgs a;
    a.path = "linear-3";
    a.adapt_km = true;
    a.substeps = 3;
    a.run_id = 7;
    expect_same_run(a);
}

} // namespace
} // namespace pfr::run
