/* The MCU application: message handling, lock-step tick answering, chunk sequencing, watchdog. */
/* SPDX-License-Identifier: MIT */
#include "app.h"

#include <string.h>

void app_init(app_t *a, uint32_t watchdog_us) {
    memset(a, 0, sizeof(*a));
    a->run_id = -1;
    a->chunk_ack = -1;
    a->watchdog_us = watchdog_us;
    a->ctl.seq.state = SEQ_IDLE;
    /* The cheapest of a few back-to-back reads is what one timing costs beyond the tick. */
    a->cycles_overhead = UINT32_MAX;
    for (int i = 0; i < 4; i++) {
        const uint32_t irq = hal_irq_save();
        const uint32_t c0 = hal_cycles();
        const uint32_t d = hal_cycles() - c0;
        hal_irq_restore(irq);
        a->cycles_overhead = d < a->cycles_overhead ? d : a->cycles_overhead;
    }
}

static int32_t clamp_i32(uint64_t v) {
    return v > (uint64_t)INT32_MAX ? INT32_MAX : (int32_t)v;
}

void app_status(const app_t *a, uint32_t now_us, pfr_mcu_status_t *st) {
    memset(st, 0, sizeof(*st));
    st->utime = (int64_t)now_us;
    st->run_id = a->run_id;
    st->configured = a->configured ? 1 : 0;
    st->config_status = a->config_status;
    st->chunk_ack = a->chunk_ack;
    st->waypoints_accepted = a->configured ? (int32_t)a->ctl.seq.pushed : 0;
    st->fifo_free = a->configured ? (int32_t)ctl_fifo_free(&a->ctl) : 0;
    st->state = (int8_t)a->ctl.seq.state;
    st->fault = (int8_t)a->ctl.seq.fault;
    st->ticks = a->next_tick;
    st->watchdog_trips = a->watchdog_trips;
    st->rx_rejected = a->rx_rejected;
    st->rx_stale = a->rx_stale;
    hal_link_stats_t ls;
    hal_link_stats(&ls);
    for (uint32_t i = 0; i < HAL_LINK_BAD_REASONS; i++) {
        st->link_bad[i] = clamp_i32(ls.bad[i]);
    }
    st->link_rx_lost = clamp_i32(ls.rx_lost);
    st->counter_hz = clamp_i32(hal_cycles_hz());
    st->tick_cycles_max = clamp_i32(a->tick_cycles_max);
    st->tick_cycles_sum = (int64_t)a->tick_cycles_sum;
    st->tick_cycles_n = (int64_t)a->tick_cycles_n;
}

void app_on_config(app_t *a, const pfr_mcu_config_t *m, pfr_mcu_status_t *status) {
    if (a->configured && m->run_id == a->run_id) {
        /* The host re-sends until it sees the ack: idempotent. */
        app_status(a, 0, status);
        return;
    }
    if (m->num_joints < 1 || m->num_joints > CTL_MAX_JOINTS || m->tick_ns <= 0 ||
        m->sample_divider <= 0 || m->tv_ticks <= 0 || m->tstep_ticks <= 0) {
        a->rx_rejected++;
        app_status(a, 0, status);
        return;
    }
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    cfg.version = (uint32_t)m->version;
    cfg.num_joints = (uint32_t)m->num_joints;
    cfg.tick_ns = (uint32_t)m->tick_ns;
    cfg.sample_divider = (uint32_t)m->sample_divider;
    cfg.method = (uint32_t)(uint8_t)m->method;
    cfg.excitation = (uint32_t)(uint8_t)m->excitation;
    cfg.tv_ticks = (uint32_t)m->tv_ticks;
    cfg.tstep_ticks = (uint32_t)m->tstep_ticks;
    cfg.adapt_km = m->adapt_km ? 1u : 0u;
    cfg.resync_always = m->resync_always ? 1u : 0u;
    cfg.profile = (uint32_t)(uint8_t)m->profile; /* ctl_init rejects one it does not know */
    cfg.valmin = m->valmin;
    cfg.pos_limit = m->pos_limit;
    for (uint32_t j = 0; j < cfg.num_joints; j++) {
        cfg.joint[j].k = m->k[j];
        cfg.joint[j].k1 = m->k1[j];
        cfg.joint[j].k2 = m->k2[j];
        cfg.joint[j].km = m->km[j];
        cfg.joint[j].vsat = m->vsat[j];
        cfg.joint[j].alpha = m->alpha[j];
        cfg.joint[j].omega = m->omega[j];
    }
    const uint32_t wd = a->watchdog_us;
    const int32_t trips = a->watchdog_trips, rej = a->rx_rejected, stale = a->rx_stale;
    app_init(a, wd);
    a->watchdog_trips = trips;
    a->rx_rejected = rej;
    a->rx_stale = stale;
    a->run_id = m->run_id;
    a->config_status = (int8_t)ctl_init(&a->ctl, &cfg, m->initial_pos);
    a->configured = a->config_status == (int8_t)CTL_OK;
    app_status(a, 0, status);
}

void app_on_chunk(app_t *a, const pfr_waypoint_chunk_t *m, pfr_mcu_status_t *status) {
    if (!a->configured || m->run_id != a->run_id) {
        a->rx_stale++;
    } else if (m->seq <= a->chunk_ack) {
        a->rx_stale++; /* duplicate: the status re-acks it */
    } else if (m->seq != a->chunk_ack + 1) {
        a->rx_stale++; /* a gap: wait for the missing chunk to be re-sent */
    } else if (m->num_points < 0 || m->num_points > 16 ||
               m->num_joints != (int8_t)a->ctl.cfg.num_joints ||
               m->first_index != (int32_t)a->ctl.seq.pushed) {
        a->rx_rejected++;
    } else if ((uint32_t)m->num_points > ctl_fifo_free(&a->ctl)) {
        a->rx_stale++; /* no room (a retransmit raced the drain): not acked, comes again */
    } else {
        int n = 0;
        while (n < m->num_points &&
               ctl_push_waypoint_timed(&a->ctl, m->points[n], m->has_km ? m->km[n] : NULL,
                                       m->has_ticks ? (uint32_t)m->ticks[n] : 0u) == SEQ_OK) {
            n++;
        }
        if (n == m->num_points) {
            if (m->end_of_path) {
                ctl_end_of_path(&a->ctl);
            }
            a->chunk_ack = m->seq; /* acked only when every point is in the FIFO */
        } else {
            a->rx_rejected++; /* the controller refused a point and faulted; it says why */
        }
    }
    app_status(a, 0, status);
}

void app_on_control(app_t *a, const pfr_mcu_control_t *m, pfr_mcu_status_t *status) {
    if (!a->configured || m->run_id != a->run_id) {
        a->rx_stale++;
    } else if (m->op == PFR_MCU_CONTROL_T_OP_START) {
        ctl_start(&a->ctl);
    } else if (m->op == PFR_MCU_CONTROL_T_OP_RESUME) {
        (void)ctl_resume(&a->ctl);
    } else if (m->op == PFR_MCU_CONTROL_T_OP_STOP) {
        ctl_fault(&a->ctl, SEQ_FAULT_EXTERNAL);
    } else {
        a->rx_rejected++;
    }
    app_status(a, 0, status);
}

static void fill_command(const app_t *a, const pfr_sensor_state_t *m, const ctl_output_t *o,
                         pfr_drive_command_t *cmd) {
    memset(cmd, 0, sizeof(*cmd));
    cmd->utime = m->utime;
    cmd->tick = m->tick;
    cmd->run_id = a->run_id;
    cmd->num_joints = (int8_t)a->ctl.cfg.num_joints;
    for (uint32_t j = 0; j < a->ctl.cfg.num_joints; j++) {
        cmd->volt[j] = o->volt[j];
        cmd->ref[j] = o->ref[j];
        cmd->model_pos[j] = o->model_pos[j];
        cmd->err[j] = o->err[j];
    }
    cmd->wp_index = (o->wp_index == SEQ_NONE) ? -1 : (int32_t)o->wp_index;
    cmd->done_first = (int32_t)o->done_first;
    cmd->done_count = (int32_t)o->done_count;
    cmd->state = (int8_t)o->state;
    cmd->fault = (int8_t)o->fault;
    cmd->underrun = o->underrun ? 1 : 0;
    cmd->chunk_ack = a->chunk_ack;
    cmd->fifo_free = (int32_t)ctl_fifo_free(&a->ctl);
}

bool app_on_state(app_t *a, const pfr_sensor_state_t *m, uint32_t now_us,
                  pfr_drive_command_t *cmd) {
    if (!a->configured || m->run_id != a->run_id) {
        a->rx_stale++;
        return false;
    }
    if (m->num_joints != (int8_t)a->ctl.cfg.num_joints) {
        a->rx_rejected++;
        return false;
    }
    if (a->have_last && m->tick == a->next_tick - 1) {
        *cmd = a->last_cmd; /* our command was lost: the plant asks again */
        a->last_state_us = now_us;
        return true;
    }
    if (m->tick != a->next_tick) {
        a->rx_stale++;
        return false;
    }
    ctl_input_t in;
    memset(&in, 0, sizeof(in));
    for (uint32_t j = 0; j < a->ctl.cfg.num_joints; j++) {
        in.pos[j] = m->pos[j];
        in.vel[j] = m->vel[j];
    }
    ctl_output_t o;
    if (hal_cycles_hz() != 0u) {
        const uint32_t irq = hal_irq_save();
        const uint32_t c0 = hal_cycles();
        ctl_tick(&a->ctl, &in, &o);
        const uint32_t d = hal_cycles() - c0;
        hal_irq_restore(irq);
        const uint32_t c = d > a->cycles_overhead ? d - a->cycles_overhead : 0u;
        a->tick_cycles_max = c > a->tick_cycles_max ? c : a->tick_cycles_max;
        a->tick_cycles_sum += c;
        a->tick_cycles_n++;
    } else {
        ctl_tick(&a->ctl, &in, &o);
    }
    fill_command(a, m, &o, cmd);
    a->last_cmd = *cmd;
    a->have_last = true;
    a->next_tick++;
    a->last_state_us = now_us;
    a->watchdog_armed = true;
    return true;
}

app_watchdog_t app_poll_watchdog(app_t *a, uint32_t now_us, pfr_mcu_status_t *status,
                                 pfr_drive_command_t *off) {
    if (!a->watchdog_armed || !hal_time_before(a->last_state_us + a->watchdog_us, now_us)) {
        return APP_WD_NONE;
    }
    a->watchdog_armed = false;
    *off = a->last_cmd;
    memset(off->volt, 0, sizeof(off->volt));
    const seq_state_t state = a->ctl.seq.state;
    if (state == SEQ_DONE || state == SEQ_FAULT) {
        /* Nothing is going: the plant stops sending states after the last tick. A FAULT drives
         * 0 V already; DONE held the last waypoint, and with no state to servo on, holds 0 V. */
        return APP_WD_END;
    }
    a->watchdog_trips++;
    ctl_fault(&a->ctl, SEQ_FAULT_EXTERNAL);
    app_status(a, now_us, status);
    off->state = (int8_t)SEQ_FAULT;
    off->fault = (int8_t)SEQ_FAULT_EXTERNAL;
    return APP_WD_TRIP;
}

/* Encode-and-send helpers, into the app's own buffer (so several apps can run in one process). */
static void send_status(app_t *a, const pfr_mcu_status_t *st) {
    const int n = pfr_mcu_status_t_encode(a->tx_buf, 0, (int)sizeof(a->tx_buf), st);
    /* Defensive: an encoding fails only in a buffer too small, and tx_buf holds the largest
     * message (481 B), so n > 0 is never false (make coverage does not count it). */
    if (n > 0) { /* GCOVR_EXCL_BR_LINE */
        (void)hal_send(HAL_CH_STATUS, a->tx_buf, (uint32_t)n);
    }
}

static void send_command(app_t *a, const pfr_drive_command_t *cmd) {
    const int n = pfr_drive_command_t_encode(a->tx_buf, 0, (int)sizeof(a->tx_buf), cmd);
    if (n > 0) { /* GCOVR_EXCL_BR_LINE: never false, as in send_status */
        (void)hal_send(HAL_CH_COMMAND, a->tx_buf, (uint32_t)n);
    }
}

void app_dispatch(app_t *a, hal_channel_t ch, const uint8_t *buf, uint32_t len, uint32_t now_us) {
    const int n = (int)len;
    pfr_mcu_status_t st;
    switch (ch) {
    case HAL_CH_STATE: {
        pfr_sensor_state_t m;
        if (pfr_sensor_state_t_decode(buf, 0, n, &m) < 0) {
            break;
        }
        pfr_drive_command_t cmd;
        if (app_on_state(a, &m, now_us, &cmd)) {
            send_command(a, &cmd);
        }
        return;
    }
    case HAL_CH_CONFIG: {
        pfr_mcu_config_t m;
        if (pfr_mcu_config_t_decode(buf, 0, n, &m) < 0) {
            break;
        }
        app_on_config(a, &m, &st);
        st.utime = (int64_t)now_us;
        send_status(a, &st);
        return;
    }
    case HAL_CH_WAYPOINTS: {
        pfr_waypoint_chunk_t m;
        if (pfr_waypoint_chunk_t_decode(buf, 0, n, &m) < 0) {
            break;
        }
        app_on_chunk(a, &m, &st);
        st.utime = (int64_t)now_us;
        send_status(a, &st);
        return;
    }
    case HAL_CH_CONTROL: {
        pfr_mcu_control_t m;
        if (pfr_mcu_control_t_decode(buf, 0, n, &m) < 0) {
            break;
        }
        app_on_control(a, &m, &st);
        st.utime = (int64_t)now_us;
        send_status(a, &st);
        return;
    }
    case HAL_CH_COMMAND: /* our own outputs are never inputs */
    case HAL_CH_STATUS:
    case HAL_CH_COUNT:
        break;
    }
    a->rx_rejected++;
}

void app_service(app_t *a, uint32_t now_us, uint32_t *last_status_us) {
    pfr_mcu_status_t st;
    pfr_drive_command_t off;
    const app_watchdog_t wd = app_poll_watchdog(a, now_us, &st, &off);
    if (wd == APP_WD_TRIP) {
        hal_console("pfr-mcu: watchdog: no sensor state within the watchdog time; drive 0 V, "
                    "fault EXTERNAL (resume with control op 2)");
        send_status(a, &st);
    }
    if (wd != APP_WD_NONE) {
        send_command(a, &off);
    }
    if (!hal_time_before(now_us, *last_status_us + 100000u)) {
        /* A heartbeat while idle or waiting, so the host sees acks even if one was lost. */
        app_status(a, now_us, &st);
        send_status(a, &st);
        *last_status_us = now_us;
    }
}

void app_run(app_t *a) {
    /* The largest message is a waypoint chunk, 481 B (tests/link checks LINK_MAX_PAYLOAD is it). */
    static uint8_t rx_buf[512];
    uint32_t last_status_us = hal_time_us();
    for (;;) {
        hal_channel_t ch = HAL_CH_COUNT;
        const int32_t n = hal_recv(&ch, rx_buf, (uint32_t)sizeof(rx_buf), 20000u);
        const uint32_t now = hal_time_us();
        if (n < 0) {
            a->rx_rejected++;
            continue;
        }
        if (n > 0 || ch != HAL_CH_COUNT) {
            app_dispatch(a, ch, rx_buf, (uint32_t)n, now);
        }
        app_service(a, now, &last_status_us);
    }
}
