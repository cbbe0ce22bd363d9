// Branch tests of the firmware app (issue 16, `make coverage`): firmware/app/app.c's handlers,
// watchdog and app_dispatch through the SIL mailbox HAL (the one SIL and tests/run use), and
// selftest.c. Every branch is taken by a test that asserts what it does; the expected values
// follow from app.h's and seq.h's documented behaviour. app_run and the tick timing, which need a
// HAL the test scripts, are in app_run_test.cpp.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <vector>

extern "C" {
#include "app.h"
#include "hal_sil.h"
#include "selftest.h"
}

#include "config_msg.hpp"

namespace {

constexpr int32_t kRun = 7;
constexpr uint32_t kWd = APP_WATCHDOG_US_DEFAULT;

pfr_mcu_config_t config_msg(int32_t run = kRun) {
    return default_config_msg(run);
}

// Chunk `seq` of n points from waypoint `first` on: point i is (first + i + 1) / 16 rad on every
// joint (distinct, far apart next to VALMIN, in range).
pfr_waypoint_chunk_t chunk_msg(int32_t seq, int32_t first, int n, int32_t run = kRun) {
    pfr_waypoint_chunk_t c;
    std::memset(&c, 0, sizeof(c));
    c.run_id = run;
    c.seq = seq;
    c.first_index = first;
    c.num_points = static_cast<int8_t>(n);
    c.num_joints = 3;
    for (int i = 0; i < n && i < 16; i++) {
        for (int j = 0; j < 3; j++) {
            c.points[i][j] = (first + i + 1) * 4096;
        }
    }
    return c;
}

pfr_mcu_control_t control_msg(int8_t op, int32_t run = kRun) {
    pfr_mcu_control_t c;
    std::memset(&c, 0, sizeof(c));
    c.run_id = run;
    c.op = op;
    return c;
}

pfr_sensor_state_t state_msg(int64_t tick, int32_t run = kRun) {
    pfr_sensor_state_t s;
    std::memset(&s, 0, sizeof(s));
    s.run_id = run;
    s.tick = tick;
    s.num_joints = 3;
    return s;
}

// The app behind the SIL HAL.
class FwAppBranch : public ::testing::Test {
  protected:
    void SetUp() override {
        hal_init();
        app_init(a.get(), kWd);
    }
    pfr_mcu_status_t config(const pfr_mcu_config_t &m) {
        pfr_mcu_status_t st;
        app_on_config(a.get(), &m, &st);
        return st;
    }
    pfr_mcu_status_t chunk(const pfr_waypoint_chunk_t &m) {
        pfr_mcu_status_t st;
        app_on_chunk(a.get(), &m, &st);
        return st;
    }
    pfr_mcu_status_t control(const pfr_mcu_control_t &m) {
        pfr_mcu_status_t st;
        app_on_control(a.get(), &m, &st);
        return st;
    }
    bool state(const pfr_sensor_state_t &m, pfr_drive_command_t *cmd, uint32_t now = 1000u) {
        return app_on_state(a.get(), &m, now, cmd);
    }
    pfr_mcu_status_t status() {
        pfr_mcu_status_t st;
        app_status(a.get(), 0, &st);
        return st;
    }
    // A configured app (run kRun) with chunk 0 (n points, end of path if eop) queued, started.
    void running(int n = 4, bool eop = false) {
        ASSERT_TRUE(config(config_msg()).configured);
        pfr_waypoint_chunk_t c = chunk_msg(0, 0, n);
        c.end_of_path = eop ? 1 : 0;
        ASSERT_EQ(chunk(c).chunk_ack, 0);
        ASSERT_EQ(control(control_msg(PFR_MCU_CONTROL_T_OP_START)).state, SEQ_RUNNING);
    }
    std::unique_ptr<app_t> a = std::make_unique<app_t>();
};

TEST_F(FwAppBranch, StatusBeforeAnyConfiguration) {
    const pfr_mcu_status_t st = status();
    EXPECT_EQ(st.run_id, -1);
    EXPECT_EQ(st.configured, 0);
    EXPECT_EQ(st.chunk_ack, -1);
    EXPECT_EQ(st.waypoints_accepted, 0); // not configured: 0, not the FIFO's
    EXPECT_EQ(st.fifo_free, 0);
    EXPECT_EQ(st.state, SEQ_IDLE);
    EXPECT_EQ(st.counter_hz, 0); // SIL has no cycle counter
    for (int i = 0; i < 5; i++) {
        EXPECT_EQ(st.link_bad[i], 0) << i; // no framing in SIL
    }
    EXPECT_EQ(st.link_rx_lost, 0);
}

TEST_F(FwAppBranch, ConfigRejectsEachMalformedCount) {
    const struct {
        const char *what;
        void (*mutate)(pfr_mcu_config_t &);
    } bad[] = {
        {"0 joints", [](pfr_mcu_config_t &m) { m.num_joints = 0; }},
        {"4 joints", [](pfr_mcu_config_t &m) { m.num_joints = 4; }},
        {"tick 0", [](pfr_mcu_config_t &m) { m.tick_ns = 0; }},
        {"divider 0", [](pfr_mcu_config_t &m) { m.sample_divider = 0; }},
        {"tv 0", [](pfr_mcu_config_t &m) { m.tv_ticks = 0; }},
        {"tstep -1", [](pfr_mcu_config_t &m) { m.tstep_ticks = -1; }},
    };
    int32_t rejected = 0;
    for (const auto &b : bad) {
        pfr_mcu_config_t m = config_msg();
        b.mutate(m);
        const pfr_mcu_status_t st = config(m);
        EXPECT_EQ(st.rx_rejected, ++rejected) << b.what;
        EXPECT_EQ(st.configured, 0) << b.what;
        EXPECT_EQ(st.run_id, -1) << b.what; // nothing taken from it
    }
}

TEST_F(FwAppBranch, ConfigIsIdempotentPerRunAndKeepsTheCounters) {
    pfr_mcu_status_t st = config(config_msg());
    ASSERT_EQ(st.configured, 1);
    EXPECT_EQ(st.config_status, CTL_OK);
    EXPECT_EQ(st.run_id, kRun);
    EXPECT_EQ(a->ctl.cfg.adapt_km, 0u);
    EXPECT_EQ(a->ctl.cfg.resync_always, 0u);
    ASSERT_EQ(chunk(chunk_msg(0, 0, 2)).chunk_ack, 0);
    (void)chunk(chunk_msg(5, 2, 1)); // a gap: counted stale
    // The same run again (the host re-sends until it sees the ack): nothing is reset.
    st = config(config_msg());
    EXPECT_EQ(st.chunk_ack, 0);
    EXPECT_EQ(st.waypoints_accepted, 2);
    // A new run: the app starts over, but its counters stay (rx_stale 1), and adapt_km and
    // resync_always reach the controller.
    pfr_mcu_config_t m = config_msg(kRun + 1);
    m.adapt_km = 1;
    m.resync_always = 1;
    st = config(m);
    EXPECT_EQ(st.configured, 1);
    EXPECT_EQ(st.run_id, kRun + 1);
    EXPECT_EQ(st.chunk_ack, -1);
    EXPECT_EQ(st.waypoints_accepted, 0);
    EXPECT_EQ(st.rx_stale, 1);
    EXPECT_EQ(a->ctl.cfg.adapt_km, 1u);
    EXPECT_EQ(a->ctl.cfg.resync_always, 1u);
}

TEST_F(FwAppBranch, ConfigTheControllerRefusesIsNotConfigured) {
    pfr_mcu_config_t m = config_msg();
    m.version = 2; // ctl_init: CTL_ERR_VERSION
    const pfr_mcu_status_t st = config(m);
    EXPECT_EQ(st.configured, 0);
    EXPECT_EQ(st.config_status, CTL_ERR_VERSION);
    EXPECT_EQ(st.run_id, kRun);
    EXPECT_EQ(st.state, SEQ_FAULT);
    EXPECT_EQ(st.fault, SEQ_FAULT_BAD_CONFIG);
    // Not configured: chunks and controls of its run are stale.
    EXPECT_EQ(chunk(chunk_msg(0, 0, 1)).rx_stale, 1);
    EXPECT_EQ(control(control_msg(PFR_MCU_CONTROL_T_OP_START)).rx_stale, 2);
}

TEST_F(FwAppBranch, ChunksOutOfOrderOrMalformedAreNotAcked) {
    // Before any configuration: stale.
    EXPECT_EQ(chunk(chunk_msg(0, 0, 1)).rx_stale, 1);
    ASSERT_TRUE(config(config_msg()).configured);
    EXPECT_EQ(chunk(chunk_msg(0, 0, 1, kRun + 1)).rx_stale, 2); // another run's
    EXPECT_EQ(chunk(chunk_msg(1, 0, 1)).rx_stale, 3);           // a gap (expects seq 0)
    const struct {
        const char *what;
        void (*mutate)(pfr_waypoint_chunk_t &);
    } bad[] = {
        {"-1 points", [](pfr_waypoint_chunk_t &c) { c.num_points = -1; }},
        {"17 points", [](pfr_waypoint_chunk_t &c) { c.num_points = 17; }},
        {"2 joints", [](pfr_waypoint_chunk_t &c) { c.num_joints = 2; }},
        {"first index 1", [](pfr_waypoint_chunk_t &c) { c.first_index = 1; }},
    };
    int32_t rejected = 0;
    for (const auto &b : bad) {
        pfr_waypoint_chunk_t c = chunk_msg(0, 0, 1);
        b.mutate(c);
        const pfr_mcu_status_t st = chunk(c);
        EXPECT_EQ(st.rx_rejected, ++rejected) << b.what;
        EXPECT_EQ(st.chunk_ack, -1) << b.what;
        EXPECT_EQ(st.waypoints_accepted, 0) << b.what;
    }
    // Chunk 0 in order: acked; again: a duplicate, stale, still acked (the status re-acks it).
    pfr_mcu_status_t st = chunk(chunk_msg(0, 0, 16));
    EXPECT_EQ(st.chunk_ack, 0);
    EXPECT_EQ(st.waypoints_accepted, 16);
    EXPECT_EQ(st.fifo_free, SEQ_FIFO_LEN - 16);
    st = chunk(chunk_msg(0, 0, 16));
    EXPECT_EQ(st.rx_stale, 4);
    EXPECT_EQ(st.chunk_ack, 0);
    EXPECT_EQ(st.waypoints_accepted, 16);
}

TEST_F(FwAppBranch, AChunkBeyondTheFreeSpaceWaitsForRoom) {
    ASSERT_TRUE(config(config_msg()).configured);
    for (int32_t s = 0; s < 4; s++) {
        ASSERT_EQ(chunk(chunk_msg(s, 16 * s, 16)).chunk_ack, s); // 64 points: the FIFO is full
    }
    const pfr_mcu_status_t st = chunk(chunk_msg(4, 64, 1));
    EXPECT_EQ(st.rx_stale, 1); // not acked, not a fault: it comes again
    EXPECT_EQ(st.chunk_ack, 3);
    EXPECT_EQ(st.fifo_free, 0);
    EXPECT_EQ(st.state, SEQ_IDLE);
}

TEST_F(FwAppBranch, AChunkWithKmTicksAndEndOfPath) {
    ASSERT_TRUE(config(config_msg()).configured);
    pfr_waypoint_chunk_t c = chunk_msg(0, 0, 2);
    c.has_km = 1;
    c.km[1][2] = 40 << 16; // waypoint 1, joint 2: KM 40
    c.has_ticks = 1;
    c.ticks[0] = 300;
    c.end_of_path = 1;
    const pfr_mcu_status_t st = chunk(c);
    EXPECT_EQ(st.chunk_ack, 0);
    EXPECT_TRUE(a->ctl.seq.end_of_path);
    EXPECT_EQ(a->ctl.seq.fifo_km[1][2], 40 << 16);
    EXPECT_EQ(a->ctl.seq.fifo_ticks[0], 300u);
    EXPECT_EQ(a->ctl.seq.fifo_ticks[1], 0u);
    // After end of path the controller refuses more (SEQ_ERR_STATE): rejected, not acked.
    const pfr_mcu_status_t late = chunk(chunk_msg(1, 2, 1));
    EXPECT_EQ(late.rx_rejected, 1);
    EXPECT_EQ(late.chunk_ack, 0);
}

TEST_F(FwAppBranch, APointTheControllerRefusesFaultsTheRunAndIsNotAcked) {
    ASSERT_TRUE(config(config_msg()).configured);
    pfr_waypoint_chunk_t c = chunk_msg(0, 0, 3);
    c.points[1][0] = INT32_MAX; // beyond pos_limit
    const pfr_mcu_status_t st = chunk(c);
    EXPECT_EQ(st.rx_rejected, 1);
    EXPECT_EQ(st.chunk_ack, -1);
    EXPECT_EQ(st.waypoints_accepted, 1); // the first point went in before the refusal
    EXPECT_EQ(st.state, SEQ_FAULT);
    EXPECT_EQ(st.fault, SEQ_FAULT_WAYPOINT_RANGE);
}

TEST_F(FwAppBranch, ControlOps) {
    EXPECT_EQ(control(control_msg(PFR_MCU_CONTROL_T_OP_START)).rx_stale, 1); // not configured
    ASSERT_TRUE(config(config_msg()).configured);
    EXPECT_EQ(control(control_msg(PFR_MCU_CONTROL_T_OP_START, kRun + 1)).rx_stale, 2);
    EXPECT_EQ(control(control_msg(PFR_MCU_CONTROL_T_OP_START)).state, SEQ_RUNNING);
    pfr_mcu_status_t st = control(control_msg(PFR_MCU_CONTROL_T_OP_STOP));
    EXPECT_EQ(st.state, SEQ_FAULT);
    EXPECT_EQ(st.fault, SEQ_FAULT_EXTERNAL);
    st = control(control_msg(PFR_MCU_CONTROL_T_OP_RESUME));
    EXPECT_EQ(st.state, SEQ_RUNNING);
    EXPECT_EQ(st.fault, SEQ_FAULT_NONE);
    st = control(control_msg(99));
    EXPECT_EQ(st.rx_rejected, 1);
    EXPECT_EQ(st.state, SEQ_RUNNING);
}

TEST_F(FwAppBranch, StatesOfAnotherRunOrShapeAreNotAnswered) {
    pfr_drive_command_t cmd;
    EXPECT_FALSE(state(state_msg(0), &cmd)); // not configured
    EXPECT_EQ(a->rx_stale, 1);
    ASSERT_TRUE(config(config_msg()).configured);
    EXPECT_FALSE(state(state_msg(0, kRun + 1), &cmd));
    EXPECT_EQ(a->rx_stale, 2);
    pfr_sensor_state_t m = state_msg(0);
    m.num_joints = 2;
    EXPECT_FALSE(state(m, &cmd));
    EXPECT_EQ(a->rx_rejected, 1);
    // Tick -1 before any answer: no command to repeat (have_last false), and not the next tick.
    EXPECT_FALSE(state(state_msg(-1), &cmd));
    EXPECT_FALSE(state(state_msg(1), &cmd)); // a tick ahead
    EXPECT_EQ(a->rx_stale, 4);
    EXPECT_FALSE(a->watchdog_armed);
}

TEST_F(FwAppBranch, StatesAreAnsweredInOrderAndARepeatGetsTheSameCommand) {
    ASSERT_TRUE(config(config_msg()).configured);
    pfr_drive_command_t cmd;
    // IDLE, no waypoint yet: wp_index -1, 0 V.
    ASSERT_TRUE(state(state_msg(0), &cmd));
    EXPECT_EQ(cmd.tick, 0);
    EXPECT_EQ(cmd.run_id, kRun);
    EXPECT_EQ(cmd.num_joints, 3);
    EXPECT_EQ(cmd.wp_index, -1);
    EXPECT_EQ(cmd.state, SEQ_IDLE);
    EXPECT_EQ(cmd.volt[0], 0);
    EXPECT_EQ(cmd.underrun, 0);
    EXPECT_EQ(cmd.fifo_free, SEQ_FIFO_LEN);
    EXPECT_EQ(a->next_tick, 1);
    // One waypoint (where the arm is, so it is done at once), started: waypoint 0 active, then
    // done with the FIFO empty (no end of path): an underrun.
    pfr_waypoint_chunk_t c = chunk_msg(0, 0, 1);
    c.points[0][0] = c.points[0][1] = c.points[0][2] = 0;
    ASSERT_EQ(chunk(c).chunk_ack, 0);
    ASSERT_EQ(control(control_msg(PFR_MCU_CONTROL_T_OP_START)).state, SEQ_RUNNING);
    ASSERT_TRUE(state(state_msg(1), &cmd));
    EXPECT_EQ(cmd.wp_index, 0);
    EXPECT_EQ(cmd.done_count, 1);
    EXPECT_EQ(cmd.done_first, 0);
    EXPECT_EQ(cmd.underrun, 1);
    EXPECT_EQ(cmd.chunk_ack, 0);
    // The plant lost the answer and asks again: the cached command, the controller not ticked.
    pfr_drive_command_t again;
    ASSERT_TRUE(state(state_msg(1), &again, 5000u));
    EXPECT_EQ(again.tick, 1);
    EXPECT_EQ(again.wp_index, cmd.wp_index);
    EXPECT_EQ(again.done_count, cmd.done_count);
    EXPECT_EQ(again.underrun, cmd.underrun);
    EXPECT_EQ(again.volt[0], cmd.volt[0]);
    EXPECT_EQ(a->next_tick, 2);
    EXPECT_EQ(a->ctl.tick, 2u);
    EXPECT_EQ(a->last_state_us, 5000u); // it counts as a state for the watchdog
    EXPECT_EQ(a->tick_cycles_n, 0u);    // no cycle counter in SIL: not timed
}

TEST_F(FwAppBranch, WatchdogNoneTripOrEnd) {
    pfr_mcu_status_t st;
    pfr_drive_command_t off;
    EXPECT_EQ(app_poll_watchdog(a.get(), 10 * kWd, &st, &off), APP_WD_NONE); // not armed
    running();
    pfr_drive_command_t cmd;
    ASSERT_TRUE(state(state_msg(0), &cmd, 1000u));
    ASSERT_EQ(cmd.state, SEQ_RUNNING);
    // Exactly watchdog_us later is not yet late ("before" is strict); one microsecond more is.
    EXPECT_EQ(app_poll_watchdog(a.get(), 1000u + kWd, &st, &off), APP_WD_NONE);
    ASSERT_EQ(app_poll_watchdog(a.get(), 1001u + kWd, &st, &off), APP_WD_TRIP);
    EXPECT_EQ(st.state, SEQ_FAULT);
    EXPECT_EQ(st.fault, SEQ_FAULT_EXTERNAL);
    EXPECT_EQ(st.watchdog_trips, 1);
    EXPECT_EQ(off.state, SEQ_FAULT);
    EXPECT_EQ(off.fault, SEQ_FAULT_EXTERNAL);
    EXPECT_EQ(off.tick, 0);
    for (int j = 0; j < 3; j++) {
        EXPECT_EQ(off.volt[j], 0) << j;
    }
    // Disarmed: quiet for longer says nothing new.
    EXPECT_EQ(app_poll_watchdog(a.get(), 10 * kWd, &st, &off), APP_WD_NONE);
    // A state during the fault re-arms it; quiet again in FAULT is the end, not a trip.
    ASSERT_TRUE(state(state_msg(1), &cmd, 2000u));
    EXPECT_EQ(cmd.state, SEQ_FAULT);
    st.watchdog_trips = -1;
    EXPECT_EQ(app_poll_watchdog(a.get(), 2001u + kWd, &st, &off), APP_WD_END);
    EXPECT_EQ(st.watchdog_trips, -1); // *status is not filled on END
    EXPECT_EQ(off.state, SEQ_FAULT);
    EXPECT_EQ(off.tick, 1);
    EXPECT_EQ(a->watchdog_trips, 1);
}

TEST_F(FwAppBranch, WatchdogAfterDoneIsTheEnd) {
    // One waypoint where the arm is, end of path: DONE on the first tick.
    ASSERT_TRUE(config(config_msg()).configured);
    pfr_waypoint_chunk_t c = chunk_msg(0, 0, 1);
    c.points[0][0] = c.points[0][1] = c.points[0][2] = 0;
    c.end_of_path = 1;
    ASSERT_EQ(chunk(c).chunk_ack, 0);
    ASSERT_EQ(control(control_msg(PFR_MCU_CONTROL_T_OP_START)).state, SEQ_RUNNING);
    pfr_drive_command_t cmd;
    ASSERT_TRUE(state(state_msg(0), &cmd, 1000u));
    ASSERT_EQ(cmd.state, SEQ_DONE);
    pfr_mcu_status_t st;
    pfr_drive_command_t off;
    EXPECT_EQ(app_poll_watchdog(a.get(), 1001u + kWd, &st, &off), APP_WD_END);
    EXPECT_EQ(off.state, SEQ_DONE);
    EXPECT_EQ(a->ctl.seq.state, SEQ_DONE);
    EXPECT_EQ(a->watchdog_trips, 0);
}

// app_dispatch: the bytes a port received, decoded by channel.
class FwAppBranchDispatch : public FwAppBranch {
  protected:
    template <typename Enc> void send(hal_channel_t ch, Enc encode, const void *msg) {
        std::vector<uint8_t> buf(512);
        const int n = encode(buf.data(), 0, static_cast<int>(buf.size()), msg);
        ASSERT_GT(n, 0);
        app_dispatch(a.get(), ch, buf.data(), static_cast<uint32_t>(n), now);
    }
    void garbage(hal_channel_t ch) {
        const uint8_t junk[4] = {1, 2, 3, 4};
        app_dispatch(a.get(), ch, junk, sizeof(junk), now);
    }
    // The replies in the SIL outbox: how many on each channel; the last status decoded.
    struct Replies {
        int status = 0, command = 0;
        pfr_mcu_status_t st{};
        pfr_drive_command_t cmd{};
    };
    Replies take() {
        Replies r;
        hal_sil_msg_t out[HAL_SIL_OUTBOX];
        const uint32_t n = hal_sil_take(out, HAL_SIL_OUTBOX);
        for (uint32_t i = 0; i < n; i++) {
            const int len = static_cast<int>(out[i].len);
            if (out[i].ch == HAL_CH_STATUS) {
                r.status++;
                EXPECT_EQ(pfr_mcu_status_t_decode(out[i].data, 0, len, &r.st), len);
            } else if (out[i].ch == HAL_CH_COMMAND) {
                r.command++;
                EXPECT_EQ(pfr_drive_command_t_decode(out[i].data, 0, len, &r.cmd), len);
            }
        }
        return r;
    }
    uint32_t now = 4242u;
};

int enc_config(void *b, int o, int n, const void *m) {
    return pfr_mcu_config_t_encode(b, o, n, static_cast<const pfr_mcu_config_t *>(m));
}
int enc_chunk(void *b, int o, int n, const void *m) {
    return pfr_waypoint_chunk_t_encode(b, o, n, static_cast<const pfr_waypoint_chunk_t *>(m));
}
int enc_control(void *b, int o, int n, const void *m) {
    return pfr_mcu_control_t_encode(b, o, n, static_cast<const pfr_mcu_control_t *>(m));
}
int enc_state(void *b, int o, int n, const void *m) {
    return pfr_sensor_state_t_encode(b, o, n, static_cast<const pfr_sensor_state_t *>(m));
}

TEST_F(FwAppBranchDispatch, EachChannelIsDecodedHandledAndAnswered) {
    const pfr_mcu_config_t cfg = config_msg();
    send(HAL_CH_CONFIG, enc_config, &cfg);
    Replies r = take();
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(r.st.configured, 1);
    EXPECT_EQ(r.st.utime, now); // the reply carries the receive time
    const pfr_waypoint_chunk_t c = chunk_msg(0, 0, 3);
    send(HAL_CH_WAYPOINTS, enc_chunk, &c);
    r = take();
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(r.st.chunk_ack, 0);
    const pfr_mcu_control_t go = control_msg(PFR_MCU_CONTROL_T_OP_START);
    send(HAL_CH_CONTROL, enc_control, &go);
    r = take();
    EXPECT_EQ(r.st.state, SEQ_RUNNING);
    const pfr_sensor_state_t s0 = state_msg(0);
    send(HAL_CH_STATE, enc_state, &s0);
    r = take();
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(r.command, 1);
    EXPECT_EQ(r.cmd.tick, 0);
    EXPECT_EQ(r.cmd.wp_index, 0);
    EXPECT_EQ(r.cmd.volt[0], 150 << 16); // 1/16 rad away at rest: +VSAT
    // A state that is not answered (a tick ahead) sends nothing.
    const pfr_sensor_state_t s5 = state_msg(5);
    send(HAL_CH_STATE, enc_state, &s5);
    r = take();
    EXPECT_EQ(r.command, 0);
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(a->rx_stale, 1);
    EXPECT_EQ(a->rx_rejected, 0);
}

TEST_F(FwAppBranchDispatch, UndecodableAndOutputChannelsAreRejected) {
    int32_t rejected = 0;
    for (hal_channel_t ch : {HAL_CH_STATE, HAL_CH_CONFIG, HAL_CH_WAYPOINTS, HAL_CH_CONTROL,
                             HAL_CH_COMMAND, HAL_CH_STATUS, HAL_CH_COUNT}) {
        garbage(ch);
        EXPECT_EQ(a->rx_rejected, ++rejected) << ch;
        const Replies r = take();
        EXPECT_EQ(r.status + r.command, 0) << ch; // nothing answered
    }
    // A channel number no port delivers (the link drops bad channels before): rejected.
    garbage(static_cast<hal_channel_t>(7));
    EXPECT_EQ(a->rx_rejected, ++rejected);
    // A well-formed message on an input channel of another type is undecodable there too.
    const pfr_mcu_control_t go = control_msg(PFR_MCU_CONTROL_T_OP_START);
    send(HAL_CH_CONFIG, enc_control, &go);
    EXPECT_EQ(a->rx_rejected, ++rejected);
    EXPECT_FALSE(a->configured);
}

TEST(FwAppBranchSelftest, FixedPointChecksAllPass) {
    EXPECT_EQ(selftest_fix(), 0u);
}

TEST(FwAppBranchSelftest, TheClosedLoopScenarioReachesDoneAndIsRepeatable) {
    // The scenario ends DONE (a nonzero hash) before the 40000-tick cap (the loop's early
    // exit), and the same inputs give the same hash.
    uint32_t ticks = 0, ticks2 = 0;
    const uint32_t h = selftest_ctl_hash(&ticks);
    EXPECT_NE(h, 0u);
    EXPECT_GT(ticks, 0u);
    EXPECT_LT(ticks, 40000u);
    EXPECT_EQ(selftest_ctl_hash(&ticks2), h);
    EXPECT_EQ(ticks2, ticks);
}

} // namespace
