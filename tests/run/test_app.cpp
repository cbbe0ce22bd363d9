// The MCU application's message handling around a pause (watchdog trip or STOP, then RESUME):
// waypoints that arrive while paused are kept and acked, none is acked and dropped.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "pfr/run/args.hpp"
#include "pfr/run/session.hpp"

extern "C" {
#include "app.h"
#include "hal_sil.h"
}

namespace pfr::run {
namespace {

// The firmware app behind the SIL mailbox HAL, fed encoded messages as a port would.
class App {
  public:
    App() : app_(std::make_unique<app_t>()) {
        hal_init();
        app_init(app_.get(), APP_WATCHDOG_US_DEFAULT);
    }
    template <typename Msg> pfr::mcu_status_t send(hal_channel_t ch, const Msg &m) {
        std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
        m.encode(buf.data(), 0, static_cast<int>(buf.size()));
        app_dispatch(app_.get(), ch, buf.data(), static_cast<uint32_t>(buf.size()), now_us_);
        pfr::mcu_status_t st{};
        hal_sil_msg_t out[HAL_SIL_OUTBOX];
        const uint32_t n = hal_sil_take(out, HAL_SIL_OUTBOX);
        for (uint32_t i = 0; i < n; i++) {
            if (out[i].ch == HAL_CH_STATUS) {
                EXPECT_GE(st.decode(out[i].data, 0, static_cast<int>(out[i].len)), 0);
            }
        }
        return st;
    }
    // The drive command the app answers state m with (fails the test if it sends none).
    pfr::drive_command_t answer(const pfr::sensor_state_t &m) {
        std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
        m.encode(buf.data(), 0, static_cast<int>(buf.size()));
        app_dispatch(app_.get(), HAL_CH_STATE, buf.data(), static_cast<uint32_t>(buf.size()),
                     now_us_);
        return take_command();
    }
    pfr::drive_command_t take_command() {
        pfr::drive_command_t cmd{};
        int commands = 0;
        hal_sil_msg_t out[HAL_SIL_OUTBOX];
        const uint32_t n = hal_sil_take(out, HAL_SIL_OUTBOX);
        for (uint32_t i = 0; i < n; i++) {
            if (out[i].ch == HAL_CH_COMMAND) {
                EXPECT_GE(cmd.decode(out[i].data, 0, static_cast<int>(out[i].len)), 0);
                commands++;
            }
        }
        EXPECT_EQ(commands, 1);
        return cmd;
    }
    // Lets the watchdog time pass; what the watchdog then says, and the command it fills.
    app_watchdog_t quiet(pfr_mcu_status_t *st, pfr_drive_command_t *off) {
        now_us_ += 10 * APP_WATCHDOG_US_DEFAULT;
        return app_poll_watchdog(app_.get(), now_us_, st, off);
    }
    pfr::mcu_status_t trip_watchdog() {
        pfr_mcu_status_t st;
        pfr_drive_command_t off;
        EXPECT_EQ(quiet(&st, &off), APP_WD_TRIP);
        pfr::mcu_status_t s{};
        s.state = st.state;
        s.fault = st.fault;
        return s;
    }
    app_t &raw() { return *app_; }

  private:
    std::unique_ptr<app_t> app_;
    uint32_t now_us_ = 1000;
};

pfr::waypoint_chunk_t chunk(const Session &s, int32_t seq, int32_t first, int n) {
    pfr::waypoint_chunk_t c{};
    c.run_id = s.spec().run_id;
    c.seq = seq;
    c.first_index = first;
    c.num_points = static_cast<int8_t>(n);
    c.num_joints = 3;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < 3; j++) {
            // Any in-range joint positions do: the app and the sequencer only queue them here.
            c.points[i][j] = (first + i) * 64 + j;
        }
    }
    return c;
}

// A configured app and the session (circle) whose messages it gets.
class AppPause : public ::testing::Test {
  protected:
    static RunSpec circle() {
        RunArgs a;
        a.path = "circle";
        return make_spec(a);
    }
    RunSpec spec = circle();
    Session s{spec};
    App app;
};

TEST_F(AppPause, ChunksDuringAWatchdogPauseAreKeptAndLaterOnesAccepted) {
    // GIVEN a configured, started MCU with chunk 0 (16 points) queued and one tick run
    ASSERT_TRUE(app.send(HAL_CH_CONFIG, s.config_message()).configured);
    auto st = app.send(HAL_CH_WAYPOINTS, chunk(s, 0, 0, 16));
    ASSERT_EQ(st.chunk_ack, 0);
    st = app.send(HAL_CH_CONTROL, s.control_message(pfr::mcu_control_t::OP_START));
    ASSERT_EQ(st.state, SEQ_RUNNING);
    (void)app.send(HAL_CH_STATE, s.state_message());
    const auto free_before = static_cast<int32_t>(ctl_fifo_free(&app.raw().ctl));
    // WHEN the watchdog trips (the plant went quiet) and chunk 1 arrives during the pause
    st = app.trip_watchdog();
    ASSERT_EQ(st.state, SEQ_FAULT);
    ASSERT_EQ(st.fault, SEQ_FAULT_EXTERNAL);
    st = app.send(HAL_CH_WAYPOINTS, chunk(s, 1, 16, 16));
    // THEN it is acked and its 16 points are in the FIFO, nothing rejected
    EXPECT_EQ(st.chunk_ack, 1);
    EXPECT_EQ(st.waypoints_accepted, 32);
    EXPECT_EQ(st.fifo_free, free_before - 16);
    EXPECT_EQ(st.rx_rejected, 0);
    // WHEN the host resumes and sends chunk 2
    st = app.send(HAL_CH_CONTROL, s.control_message(pfr::mcu_control_t::OP_RESUME));
    EXPECT_EQ(st.state, SEQ_RUNNING);
    st = app.send(HAL_CH_WAYPOINTS, chunk(s, 2, 32, 16));
    // THEN it is accepted too: 48 points queued in order, none lost
    EXPECT_EQ(st.chunk_ack, 2);
    EXPECT_EQ(st.waypoints_accepted, 48);
    EXPECT_EQ(st.rx_rejected, 0);
    EXPECT_EQ(app.raw().ctl.seq.pushed, 48u);
}

TEST_F(AppPause, AChunkBeyondTheLimitDuringAPauseEndsTheRunAndIsNotAcked) {
    // GIVEN a started MCU paused by STOP
    ASSERT_TRUE(app.send(HAL_CH_CONFIG, s.config_message()).configured);
    (void)app.send(HAL_CH_CONTROL, s.control_message(pfr::mcu_control_t::OP_START));
    auto st = app.send(HAL_CH_CONTROL, s.control_message(pfr::mcu_control_t::OP_STOP));
    ASSERT_EQ(st.fault, SEQ_FAULT_EXTERNAL);
    // WHEN a chunk with a waypoint beyond the position limit arrives
    auto c = chunk(s, 0, 0, 4);
    c.points[2][1] = INT32_MAX;
    st = app.send(HAL_CH_WAYPOINTS, c);
    // THEN it is not acked, counted as rejected, the fault is final (WAYPOINT_RANGE) ...
    EXPECT_EQ(st.chunk_ack, -1);
    EXPECT_EQ(st.rx_rejected, 1);
    EXPECT_EQ(st.fault, SEQ_FAULT_WAYPOINT_RANGE);
    // ... and RESUME does not clear it
    st = app.send(HAL_CH_CONTROL, s.control_message(pfr::mcu_control_t::OP_RESUME));
    EXPECT_EQ(st.state, SEQ_FAULT);
    EXPECT_EQ(st.fault, SEQ_FAULT_WAYPOINT_RANGE);
}

// GIVEN a run that reached DONE (one waypoint where the arm stands, end of path) WHEN the plant
// goes quiet, as it does after the last tick while it writes its outputs THEN the watchdog ends
// the drive (0 V) without a trip or a fault: the run stays DONE, and app_run says nothing (a
// trip here made `pfr run -q` print the watchdog line when the plant was slow, issue 16).
TEST_F(AppPause, AQuietPlantAfterDoneIsTheEndOfTheRunNotATrip) {
    ASSERT_TRUE(app.send(HAL_CH_CONFIG, s.config_message()).configured);
    pfr::sensor_state_t m = s.state_message();
    auto c = chunk(s, 0, 0, 1);
    for (int j = 0; j < 3; j++) {
        c.points[0][j] = m.pos[j];
    }
    c.end_of_path = 1;
    ASSERT_EQ(app.send(HAL_CH_WAYPOINTS, c).chunk_ack, 0);
    ASSERT_EQ(app.send(HAL_CH_CONTROL, s.control_message(pfr::mcu_control_t::OP_START)).state,
              SEQ_RUNNING);
    pfr::drive_command_t cmd{};
    for (int k = 0; k < 100000 && cmd.state != SEQ_DONE; k++) {
        m.tick = k;
        cmd = app.answer(m);
        ASSERT_NE(cmd.state, SEQ_FAULT) << "tick " << k;
    }
    ASSERT_EQ(cmd.state, SEQ_DONE);
    pfr_mcu_status_t st;
    pfr_drive_command_t off;
    EXPECT_EQ(app.quiet(&st, &off), APP_WD_END);
    EXPECT_EQ(off.state, SEQ_DONE);
    EXPECT_EQ(off.tick, cmd.tick);
    for (int j = 0; j < 3; j++) {
        EXPECT_EQ(off.volt[j], 0) << "joint " << j;
    }
    const auto after = app.send(HAL_CH_CONTROL, s.control_message(99)); // any reply: a status
    EXPECT_EQ(after.state, SEQ_DONE);
    EXPECT_EQ(after.watchdog_trips, 0);
    // ... and it fires once: quiet for longer is nothing new
    EXPECT_EQ(app.quiet(&st, &off), APP_WD_NONE);
}

// GIVEN a run going WHEN the plant goes quiet THEN the watchdog trips (counted, fault EXTERNAL)
// and the command it gives is 0 V marked FAULT.
TEST_F(AppPause, AQuietPlantMidRunTripsTheWatchdog) {
    ASSERT_TRUE(app.send(HAL_CH_CONFIG, s.config_message()).configured);
    ASSERT_EQ(app.send(HAL_CH_WAYPOINTS, chunk(s, 0, 0, 16)).chunk_ack, 0);
    (void)app.send(HAL_CH_CONTROL, s.control_message(pfr::mcu_control_t::OP_START));
    const auto cmd = app.answer(s.state_message());
    ASSERT_EQ(cmd.state, SEQ_RUNNING);
    pfr_mcu_status_t st;
    pfr_drive_command_t off;
    ASSERT_EQ(app.quiet(&st, &off), APP_WD_TRIP);
    EXPECT_EQ(st.state, SEQ_FAULT);
    EXPECT_EQ(st.fault, SEQ_FAULT_EXTERNAL);
    EXPECT_EQ(st.watchdog_trips, 1);
    EXPECT_EQ(off.state, SEQ_FAULT);
    EXPECT_EQ(off.fault, SEQ_FAULT_EXTERNAL);
    EXPECT_EQ(off.tick, cmd.tick);
    for (int j = 0; j < 3; j++) {
        EXPECT_EQ(off.volt[j], 0) << "joint " << j;
    }
}

} // namespace
} // namespace pfr::run
