// Branch tests of the firmware app's main loop and tick timing (issue 16, `make coverage`):
// app_run over the scripted HAL of hal_script.h (receive results, clock and cycle counter set by
// the test), app_init's measurement of the counter's own cost, the timed ctl_tick of
// app_on_state and the clamping of the status's 32-bit counters.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <vector>

#include "hal_script.h"

#include "config_msg.hpp"

namespace {

constexpr int32_t kRun = 3;
constexpr uint32_t kWd = APP_WATCHDOG_US_DEFAULT;

pfr_mcu_config_t config_msg() {
    return default_config_msg(kRun);
}

pfr_waypoint_chunk_t chunk_msg() { // 4 waypoints, 1/4 rad apart, no end of path
    pfr_waypoint_chunk_t c;
    std::memset(&c, 0, sizeof(c));
    c.run_id = kRun;
    c.num_points = 4;
    c.num_joints = 3;
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 3; j++) {
            c.points[i][j] = (i + 1) * 16384;
        }
    }
    return c;
}

pfr_mcu_control_t start_msg() {
    pfr_mcu_control_t c;
    std::memset(&c, 0, sizeof(c));
    c.run_id = kRun;
    c.op = PFR_MCU_CONTROL_T_OP_START;
    return c;
}

pfr_sensor_state_t state_msg(int64_t tick) {
    pfr_sensor_state_t s;
    std::memset(&s, 0, sizeof(s));
    s.run_id = kRun;
    s.tick = tick;
    s.num_joints = 3;
    return s;
}

// Queues message m on channel ch, received at now_us.
template <typename Msg>
void recv(hal_channel_t ch, const Msg &m, int (*encode)(void *, int, int, const Msg *),
          uint32_t now_us) {
    std::vector<uint8_t> buf(HAL_SCRIPT_MSG);
    const int n = encode(buf.data(), 0, static_cast<int>(buf.size()), &m);
    ASSERT_GT(n, 0);
    hal_script_recv(n, ch, buf.data(), static_cast<uint32_t>(n), now_us);
}

struct Sent {
    std::vector<hal_channel_t> ch;
    std::vector<pfr_mcu_status_t> status;
    std::vector<pfr_drive_command_t> command;
};

Sent take() {
    Sent s;
    std::vector<hal_script_msg_t> out(HAL_SCRIPT_SENT);
    const uint32_t n = hal_script_take(out.data(), HAL_SCRIPT_SENT);
    for (uint32_t i = 0; i < n; i++) {
        const int len = static_cast<int>(out[i].len);
        s.ch.push_back(out[i].ch);
        if (out[i].ch == HAL_CH_STATUS) {
            pfr_mcu_status_t st;
            EXPECT_EQ(pfr_mcu_status_t_decode(out[i].data, 0, len, &st), len);
            s.status.push_back(st);
        } else if (out[i].ch == HAL_CH_COMMAND) {
            pfr_drive_command_t c;
            EXPECT_EQ(pfr_drive_command_t_decode(out[i].data, 0, len, &c), len);
            s.command.push_back(c);
        }
    }
    return s;
}

class FwAppBranchRun : public ::testing::Test {
  protected:
    void SetUp() override { hal_script_reset(); }
    std::unique_ptr<app_t> a = std::make_unique<app_t>();
};

TEST_F(FwAppBranchRun, InitTakesTheCheapestOfFourCounterReadsAsTheOverhead) {
    // Four back-to-back pairs: 13 - 10, 22 - 20, 35 - 30, 41 - 40 = 3, 2, 5, 1: the cheapest, 1.
    const uint32_t c[] = {10, 13, 20, 22, 30, 35, 40, 41};
    hal_script_cycles(c, 8, 1000000u);
    app_init(a.get(), kWd);
    EXPECT_EQ(a->cycles_overhead, 1u);
    EXPECT_EQ(hal_script_irq_depth(), 0); // every masked section was restored
    EXPECT_EQ(a->run_id, -1);
    EXPECT_EQ(a->chunk_ack, -1);
    EXPECT_EQ(a->watchdog_us, kWd);
}

TEST_F(FwAppBranchRun, EachTickIsTimedLessTheOverheadAndTheStatusClampsTo32Bits) {
    app_init(a.get(), kWd);
    // The configuration's app_init measures the overhead (1, as above); then the first tick
    // costs 150 - 100 - 1 = 49, the second 201 - 200 = 1, not more than the overhead: 0.
    const uint32_t c[] = {10, 13, 20, 22, 30, 35, 40, 41, 100, 150, 200, 201};
    hal_script_cycles(c, 12, 3000000000u);
    pfr_mcu_status_t st;
    const pfr_mcu_config_t cfg = config_msg();
    app_on_config(a.get(), &cfg, &st);
    ASSERT_EQ(st.configured, 1);
    ASSERT_EQ(a->cycles_overhead, 1u);
    pfr_drive_command_t cmd;
    const pfr_sensor_state_t s0 = state_msg(0), s1 = state_msg(1);
    ASSERT_TRUE(app_on_state(a.get(), &s0, 0, &cmd));
    EXPECT_EQ(a->tick_cycles_max, 49u);
    ASSERT_TRUE(app_on_state(a.get(), &s1, 0, &cmd));
    EXPECT_EQ(a->tick_cycles_max, 49u);
    EXPECT_EQ(a->tick_cycles_sum, 49u);
    EXPECT_EQ(a->tick_cycles_n, 2u);
    EXPECT_EQ(hal_script_irq_depth(), 0);
    // Counters beyond INT32_MAX are sent as INT32_MAX (the status's fields are int32).
    hal_link_stats_t ls;
    std::memset(&ls, 0, sizeof(ls));
    ls.bad[0] = UINT32_MAX;
    ls.bad[3] = 7u;
    ls.rx_lost = 0x80000000u;
    hal_script_link_stats(&ls);
    app_status(a.get(), 5u, &st);
    EXPECT_EQ(st.counter_hz, INT32_MAX); // 3 GHz
    EXPECT_EQ(st.link_bad[0], INT32_MAX);
    EXPECT_EQ(st.link_bad[3], 7);
    EXPECT_EQ(st.link_rx_lost, INT32_MAX);
    EXPECT_EQ(st.tick_cycles_max, 49);
    EXPECT_EQ(st.tick_cycles_sum, 49);
    EXPECT_EQ(st.tick_cycles_n, 2);
    EXPECT_EQ(st.utime, 5);
}

TEST_F(FwAppBranchRun, TheMainLoopDispatchesTimesOutTripsEndsAndBeatsEvery100Ms) {
    app_init(a.get(), kWd);
    hal_script_set_time_us(0); // app_run's first heartbeat is due at 100 ms
    hal_script_recv(-1, HAL_CH_COUNT, nullptr, 0, 1000);  // 1: transport error
    hal_script_recv(0, HAL_CH_COUNT, nullptr, 0, 2000);   // 2: timeout
    hal_script_recv(0, HAL_CH_CONTROL, nullptr, 0, 3000); // 3: empty message: undecodable
    recv(HAL_CH_CONFIG, config_msg(), pfr_mcu_config_t_encode, 4000);       // 4
    recv(HAL_CH_WAYPOINTS, chunk_msg(), pfr_waypoint_chunk_t_encode, 5000); // 5
    recv(HAL_CH_CONTROL, start_msg(), pfr_mcu_control_t_encode, 6000);      // 6
    recv(HAL_CH_STATE, state_msg(0), pfr_sensor_state_t_encode, 10000);     // 7
    // 8: quiet past the watchdog mid-run: a trip (console, status, 0 V), and the heartbeat.
    hal_script_recv(0, HAL_CH_COUNT, nullptr, 0, 10001 + kWd);
    recv(HAL_CH_STATE, state_msg(1), pfr_sensor_state_t_encode, 220000); // 9: in FAULT, 0 V
    // 10: quiet again, the run over (FAULT): the end, 0 V only; the heartbeat is due again.
    hal_script_recv(0, HAL_CH_COUNT, nullptr, 0, 220001 + kWd);
    hal_script_recv(0, HAL_CH_COUNT, nullptr, 0, 430000); // 11: nothing (beat 9.9 ms ago)
    EXPECT_EQ(hal_script_run(a.get()), 11u);

    const Sent s = take();
    const std::vector<hal_channel_t> want = {
        HAL_CH_STATUS,  HAL_CH_STATUS,  HAL_CH_STATUS, // config, chunk, start
        HAL_CH_COMMAND,                                // tick 0
        HAL_CH_STATUS,  HAL_CH_COMMAND, HAL_CH_STATUS, // trip: status, 0 V; heartbeat
        HAL_CH_COMMAND,                                // tick 1
        HAL_CH_COMMAND, HAL_CH_STATUS,                 // end: 0 V; heartbeat
    };
    ASSERT_EQ(s.ch, want);
    EXPECT_EQ(hal_script_console_lines(), 1u); // the trip's line only
    ASSERT_EQ(s.status.size(), 6u);
    EXPECT_EQ(s.status[0].configured, 1);
    EXPECT_EQ(s.status[0].utime, 4000);
    EXPECT_EQ(s.status[1].chunk_ack, 0);
    EXPECT_EQ(s.status[2].state, SEQ_RUNNING);
    EXPECT_EQ(s.status[3].state, SEQ_FAULT); // the trip
    EXPECT_EQ(s.status[3].fault, SEQ_FAULT_EXTERNAL);
    EXPECT_EQ(s.status[3].watchdog_trips, 1);
    EXPECT_EQ(s.status[4].utime, 10001 + kWd); // the heartbeat, at the loop's time
    EXPECT_EQ(s.status[4].rx_rejected, 2);     // the transport error and the empty message
    EXPECT_EQ(s.status[5].utime, 220001 + kWd);
    EXPECT_EQ(s.status[5].watchdog_trips, 1); // the end is not a trip
    ASSERT_EQ(s.command.size(), 4u);
    EXPECT_EQ(s.command[0].tick, 0);
    EXPECT_EQ(s.command[0].volt[0], 150 << 16); // 1/4 rad away at rest: +VSAT
    EXPECT_EQ(s.command[1].tick, 0);            // the trip's 0 V: the last command, zeroed
    EXPECT_EQ(s.command[1].volt[0], 0);
    EXPECT_EQ(s.command[1].state, SEQ_FAULT);
    EXPECT_EQ(s.command[1].fault, SEQ_FAULT_EXTERNAL);
    EXPECT_EQ(s.command[2].tick, 1);
    EXPECT_EQ(s.command[2].volt[0], 0); // FAULT drives 0 V
    EXPECT_EQ(s.command[3].tick, 1);    // the end's 0 V
    EXPECT_EQ(s.command[3].state, SEQ_FAULT);
    EXPECT_EQ(s.command[3].volt[0], 0);
}

} // namespace
