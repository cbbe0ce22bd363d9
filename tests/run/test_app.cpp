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
    pfr::mcu_status_t trip_watchdog() {
        now_us_ += 10 * APP_WATCHDOG_US_DEFAULT;
        pfr_mcu_status_t st;
        EXPECT_TRUE(app_poll_watchdog(app_.get(), now_us_, &st));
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

} // namespace
} // namespace pfr::run
