/* Waypoint sequencer: FIFO, position/velocity method, STEP/RAMP excitation, advance reports. */
/* SPDX-License-Identifier: MIT */
#include "seq.h"

#include <string.h>

/*
 * State machine (one seq_step per servo tick):
 *
 *   IDLE --seq_start--> RUNNING --last waypoint done and end_of_path--> DONE
 *                        |   ^
 *          active done,  |   | a waypoint arrives
 *          FIFO empty    v   |
 *                      (waiting: hold the reference, count underrun ticks)
 *   any --seq_set_fault--> FAULT (drive 0 V)
 *
 * "Done" for the active waypoint:
 *   position method: its ramp has finished and every joint's |E| < VALMIN (ROBSIM2T);
 *   velocity method: it has been applied for tstep ticks (ROBSIM2V, "TIME >= (H+1)*TSTEP").
 * A waypoint equal to the one just reached is done at once, in the same tick (the thesis inserts
 * such repeats; NEXPT skips them), and reported like any other.
 */

void seq_init(seq_t *s, const ctl_config_t *cfg, const q16_t *initial) {
    memset(s, 0, sizeof(*s));
    s->num_joints = cfg->num_joints;
    s->method = cfg->method;
    s->excitation = cfg->excitation;
    s->tv_ticks = cfg->tv_ticks;
    s->tstep_ticks = cfg->tstep_ticks;
    s->tick_ns = cfg->tick_ns;
    s->feed_rate = cfg->profile == (uint32_t)SERVO_PROFILE_PTOS;
    s->valmin = cfg->valmin;
    s->pos_limit = cfg->pos_limit;
    s->active = SEQ_NONE;
    s->waiting = true; /* nothing active yet: take the first waypoint as soon as it runs */
    s->state = SEQ_IDLE;
    for (uint32_t j = 0; j < s->num_joints; j++) {
        s->target[j] = initial[j];
        s->ramp[j].ref = initial[j];
    }
}

/* An EXTERNAL fault (watchdog, STOP) is a pause: seq_resume continues from it, so the FIFO keeps
 * taking waypoints meanwhile (the host may have sent them before it saw the stop). */
static bool paused(const seq_t *s) {
    return s->state == SEQ_FAULT && s->fault == SEQ_FAULT_EXTERNAL;
}

/* A fault that ends the run, also during a pause (which seq_resume would otherwise clear). */
static void fault_final(seq_t *s, seq_fault_t why) {
    if (paused(s)) {
        s->fault = why;
    } else {
        seq_set_fault(s, why);
    }
}

seq_status_t seq_push(seq_t *s, const q16_t *wp) {
    return seq_push_km(s, wp, NULL);
}

seq_status_t seq_push_km(seq_t *s, const q16_t *wp, const q16_t *km) {
    return seq_push_timed(s, wp, km, 0u);
}

seq_status_t seq_push_timed(seq_t *s, const q16_t *wp, const q16_t *km, uint32_t ticks) {
    if ((s->state == SEQ_FAULT && !paused(s)) || s->state == SEQ_DONE || s->end_of_path) {
        return SEQ_ERR_STATE;
    }
    if (s->count >= SEQ_FIFO_LEN) {
        /* The host broke flow control: the waypoint would be lost, so the run cannot go on. */
        fault_final(s, SEQ_FAULT_FIFO_OVERFLOW);
        return SEQ_ERR_FULL;
    }
    if (ticks > SEQ_MAX_WAYPOINT_TICKS) {
        fault_final(s, SEQ_FAULT_WAYPOINT_RANGE);
        return SEQ_ERR_RANGE;
    }
    for (uint32_t j = 0; j < s->num_joints; j++) {
        if (wp[j] > s->pos_limit || wp[j] < -s->pos_limit ||
            (km != NULL && (km[j] < 0 || km[j] > 1000 * Q16_ONE))) {
            fault_final(s, SEQ_FAULT_WAYPOINT_RANGE);
            return SEQ_ERR_RANGE;
        }
    }
    uint32_t tail = s->head + s->count;
    if (tail >= SEQ_FIFO_LEN) {
        tail -= SEQ_FIFO_LEN;
    }
    memcpy(s->fifo[tail], wp, sizeof(q16_t) * s->num_joints);
    if (km != NULL) {
        memcpy(s->fifo_km[tail], km, sizeof(q16_t) * s->num_joints);
    } else {
        memset(s->fifo_km[tail], 0, sizeof(q16_t) * s->num_joints);
    }
    s->fifo_ticks[tail] = ticks;
    s->count++;
    s->pushed++;
    return SEQ_OK;
}

void seq_end_of_path(seq_t *s) {
    s->end_of_path = true;
}

uint32_t seq_free(const seq_t *s) {
    return SEQ_FIFO_LEN - s->count;
}

void seq_start(seq_t *s) {
    if (s->state == SEQ_IDLE) {
        s->state = SEQ_RUNNING;
    }
}

void seq_set_fault(seq_t *s, seq_fault_t why) {
    if (s->state != SEQ_FAULT) {
        s->before_fault = s->state;
        s->state = SEQ_FAULT;
        s->fault = why;
    }
}

bool seq_resume(seq_t *s) {
    if (s->state != SEQ_FAULT || s->fault != SEQ_FAULT_EXTERNAL) {
        return false;
    }
    s->state = s->before_fault;
    s->fault = SEQ_FAULT_NONE;
    return true;
}

/* rate = delta / (n * tick) in q16 rad/s: delta_raw * 1e9 / (n * tick_ns); |delta_raw| < 2^31,
 * so the product is below 2^61; n * tick_ns < 2^31 * 2^20. One division per waypoint, only for
 * the PTOS profile (feed_rate) and n > 1 (a ramp; n = 1 is a step, whose rate is an impulse). */
static void ramp_begin(seq_ramp_t *r, q16_t to, uint32_t n, uint32_t tick_ns, bool feed_rate) {
    const int32_t delta = to - r->ref; /* both within +-pos_limit < 2^23: no overflow */
    r->rate = 0;
    if (feed_rate && n > 1u) {
        r->rate = q16_sat64((int64_t)delta * 1000000000 / (int64_t)((uint64_t)n * tick_ns));
    }
    r->n = n;
    r->q = delta / (int32_t)n;
    const int32_t rem = delta % (int32_t)n;
    r->r = rem < 0 ? -rem : rem;
    r->dir = rem < 0 ? -1 : 1;
    r->acc = 0;
    r->left = n;
}

static void ramp_tick(seq_ramp_t *r, q16_t target) {
    if (r->left == 0u) {
        r->vel = 0;
        return;
    }
    r->vel = r->rate;
    r->ref += r->q;
    r->acc += (uint32_t)r->r;
    if (r->acc >= r->n) {
        r->acc -= r->n;
        r->ref += r->dir;
    }
    if (--r->left == 0u) {
        r->ref = target; /* exact by construction; this makes it evident */
    }
}

static bool active_done(const seq_t *s, const q16_t *abs_err) {
    if (s->method == (uint32_t)SEQ_METHOD_VELOCITY) {
        return s->elapsed >= s->active_tstep;
    }
    for (uint32_t j = 0; j < s->num_joints; j++) {
        if (s->ramp[j].left != 0u || abs_err[j] >= s->valmin) {
            return false;
        }
    }
    return true;
}

static bool same_as_target(const seq_t *s, const q16_t *wp) {
    for (uint32_t j = 0; j < s->num_joints; j++) {
        if (wp[j] != s->target[j]) {
            return false;
        }
    }
    return true;
}

static void note_done(seq_events_t *ev, uint32_t index) {
    if (ev->done_count == 0u) {
        ev->done_first = index;
    }
    ev->done_count++;
}

/* Takes waypoints from the FIFO until one that moves is applied, the FIFO is empty, or the path
 * is over. Repeats of the current target are done at once. Bounded by SEQ_FIFO_LEN iterations. */
static void take_next(seq_t *s, seq_events_t *ev) {
    while (s->count > 0u) {
        const q16_t *wp = s->fifo[s->head];
        const q16_t *km = s->fifo_km[s->head];
        const uint32_t ticks = s->fifo_ticks[s->head];
        s->head = (s->head + 1u == SEQ_FIFO_LEN) ? 0u : s->head + 1u;
        s->count--;
        s->active = (s->active == SEQ_NONE) ? 0u : s->active + 1u;
        if (same_as_target(s, wp)) {
            note_done(ev, s->active);
            continue;
        }
        uint32_t n = (s->excitation == (uint32_t)SEQ_EXC_RAMP) ? s->tv_ticks : 1u;
        s->active_tstep = s->tstep_ticks;
        if (ticks != 0u) {
            /* A timed waypoint: its own time, and its RAMP scaled alike. tv < 2^31 and ticks <=
             * 2^24, so the product is below 2^55; the quotient is clamped to the ramp's int32
             * range. One division per waypoint, only for timed ones. */
            s->active_tstep = ticks;
            if (n > 1u) {
                const uint64_t m = (uint64_t)s->tv_ticks * ticks / s->tstep_ticks;
                n = m < 1u ? 1u : (m > 0x7FFFFFFFu ? 0x7FFFFFFFu : (uint32_t)m);
            }
        }
        for (uint32_t j = 0; j < s->num_joints; j++) {
            s->target[j] = wp[j];
            ramp_begin(&s->ramp[j], wp[j], n, s->tick_ns, s->feed_rate);
            s->target_km[j] = km[j];
            s->km_new = s->km_new || km[j] != 0;
        }
        s->elapsed = 0u;
        s->waiting = false;
        return;
    }
    s->waiting = true;
    if (s->end_of_path) {
        s->state = SEQ_DONE;
    } else {
        ev->underrun = true;
        s->underruns++;
    }
}

void seq_step(seq_t *s, const q16_t *abs_err, q16_t *ref, seq_events_t *ev) {
    ev->done_first = 0u;
    ev->done_count = 0u;
    ev->underrun = false;
    if (s->state == SEQ_DONE) {
        /* A velocity-method waypoint can be done before its RAMP has risen: finish the rise, so
         * DONE holds the last waypoint itself. */
        for (uint32_t j = 0; j < s->num_joints; j++) {
            ramp_tick(&s->ramp[j], s->target[j]);
        }
    } else if (s->state == SEQ_RUNNING) {
        if (!s->waiting && active_done(s, abs_err)) {
            note_done(ev, s->active);
            s->waiting = true;
        }
        if (s->waiting) {
            take_next(s, ev);
        }
        for (uint32_t j = 0; j < s->num_joints; j++) {
            ramp_tick(&s->ramp[j], s->target[j]);
        }
        if (!s->waiting) {
            s->elapsed++;
        }
    }
    for (uint32_t j = 0; j < s->num_joints; j++) {
        ref[j] = s->ramp[j].ref;
    }
}
