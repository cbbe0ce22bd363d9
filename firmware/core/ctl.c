/* The controller: validates the configuration, then runs N joint servos and the sequencer per tick.
 */
/* SPDX-License-Identifier: MIT */
#include "ctl.h"

#include <string.h>

static ctl_status_t validate(const ctl_config_t *cfg) {
    if (cfg->version != CTL_CONFIG_VERSION) {
        return CTL_ERR_VERSION;
    }
    if (cfg->num_joints < 1u || cfg->num_joints > CTL_MAX_JOINTS) {
        return CTL_ERR_JOINTS;
    }
    if (cfg->tick_ns < 1000u || cfg->tick_ns > 1000000u || cfg->sample_divider < 1u ||
        cfg->sample_divider > 10000u ||
        (uint64_t)cfg->tick_ns * cfg->sample_divider > 1000000000u) {
        /* T = tick * divider <= 1 s, so it fits the servo's uint32 ns. */
        return CTL_ERR_TICK;
    }
    /* pos_limit <= 16000 rad keeps every difference of two positions inside int32. */
    if (cfg->method > (uint32_t)SEQ_METHOD_VELOCITY || cfg->excitation > (uint32_t)SEQ_EXC_RAMP ||
        cfg->tv_ticks < 1u || cfg->tv_ticks > 0x7FFFFFFFu || cfg->tstep_ticks < 1u ||
        cfg->valmin <= 0 || cfg->pos_limit <= 0 || cfg->pos_limit > 16000 * Q16_ONE) {
        return CTL_ERR_SEQ;
    }
    return CTL_OK;
}

ctl_status_t ctl_init(ctl_t *c, const ctl_config_t *cfg, const q16_t *initial) {
    memset(c, 0, sizeof(*c));
    c->cfg = *cfg;
    ctl_status_t st = validate(cfg);
    for (uint32_t j = 0; st == CTL_OK && j < cfg->num_joints; j++) {
        if (!servo_consts_init(&c->k[j], &cfg->joint[j], cfg)) {
            st = CTL_ERR_GAIN;
        } else if (initial[j] > cfg->pos_limit || initial[j] < -cfg->pos_limit) {
            st = CTL_ERR_SEQ;
        }
    }
    if (st != CTL_OK) {
        c->cfg.num_joints = 0u; /* nothing runs; ctl_tick drives nothing */
        c->seq.state = SEQ_FAULT;
        c->seq.fault = SEQ_FAULT_BAD_CONFIG;
        return st;
    }
    for (uint32_t j = 0; j < cfg->num_joints; j++) {
        servo_reset(&c->servo[j], &c->k[j], cfg->joint[j].km, initial[j], 0);
    }
    seq_init(&c->seq, cfg, initial);
    return CTL_OK;
}

seq_status_t ctl_push_waypoint(ctl_t *c, const q16_t *wp) {
    return seq_push(&c->seq, wp);
}
seq_status_t ctl_push_waypoint_km(ctl_t *c, const q16_t *wp, const q16_t *km) {
    return seq_push_km(&c->seq, wp, km);
}
seq_status_t ctl_push_waypoint_timed(ctl_t *c, const q16_t *wp, const q16_t *km, uint32_t ticks) {
    return seq_push_timed(&c->seq, wp, km, ticks);
}
void ctl_end_of_path(ctl_t *c) {
    seq_end_of_path(&c->seq);
}
uint32_t ctl_fifo_free(const ctl_t *c) {
    return seq_free(&c->seq);
}
void ctl_start(ctl_t *c) {
    seq_start(&c->seq);
}
void ctl_fault(ctl_t *c, seq_fault_t why) {
    seq_set_fault(&c->seq, why);
}
bool ctl_resume(ctl_t *c) {
    return seq_resume(&c->seq);
}

/* Every field of *out is written on every tick, as the memset of the whole struct that this
 * replaces left them: joints >= num_joints all 0, and in a fault volt, err, done_first, done_count
 * and underrun 0 (only padding bytes are not written: no output carries them). */
/* The tick for nj joints. */
static inline __attribute__((always_inline)) void tick_joints(ctl_t *c, const ctl_input_t *in,
                                                              ctl_output_t *out, uint32_t nj) {
    const q16_t lim = c->cfg.pos_limit;
    out->tick = c->tick;

    /* |pos| > lim as one unsigned compare: lim <= 16000 * 2^16 < 2^30 (validate), so pos + lim
     * (mod 2^32) is in [0, 2*lim] exactly when pos is in [-lim, lim], and otherwise above 2*lim
     * (pos > lim) or at least 2^31 + lim (pos < -lim, wrapped). */
    const uint32_t span = 2u * (uint32_t)lim;
    uint32_t out_of_range = 0u;
    for (uint32_t j = 0; j < nj; j++) {
        out_of_range |= ((uint32_t)in->pos[j] + (uint32_t)lim > span) ? 1u : 0u;
    }
    if (out_of_range != 0u) {
        seq_set_fault(&c->seq, SEQ_FAULT_SENSOR_RANGE); /* no-op when already faulted */
    }

    if (c->seq.state == SEQ_FAULT) {
        /* Drive off. Keep the model on the measured state so nothing jumps if the app resumes. */
        for (uint32_t j = 0; j < nj; j++) {
            c->servo[j].c = in->pos[j];
            c->servo[j].cd = in->vel[j];
            c->servo[j].v = 0;
            out->volt[j] = 0;
            out->ref[j] = c->seq.ramp[j].ref;
            out->model_pos[j] = in->pos[j];
            out->err[j] = 0;
        }
        out->done_first = 0u;
        out->done_count = 0u;
        out->underrun = false;
    } else {
        const bool sample = c->phase == 0u;
        q16_t abs_err[CTL_MAX_JOINTS] = {0};
        for (uint32_t j = 0; j < nj; j++) {
            servo_t *s = &c->servo[j];
            if (sample) {
                servo_sample(s, &c->k[j], in->pos[j], in->vel[j]);
            }
            abs_err[j] = q16_abs_sat(servo_error(s, c->seq.ramp[j].ref));
        }
        seq_events_t ev;
        seq_step(&c->seq, abs_err, out->ref, &ev);
        if (c->seq.km_new) {
            /* A waypoint with a scheduled KM became active: the model uses it from this tick. */
            c->seq.km_new = false;
            for (uint32_t j = 0; j < nj; j++) {
                if (c->seq.target_km[j] != 0) {
                    servo_set_km(&c->servo[j], &c->k[j], c->seq.target_km[j]);
                }
            }
        }
        for (uint32_t j = 0; j < nj; j++) {
            servo_t *s = &c->servo[j];
            out->volt[j] =
                servo_drive_v(s, &c->k[j], out->ref[j], c->seq.ramp[j].vel, &out->err[j]);
            out->model_pos[j] = s->c;
        }
        out->done_first = ev.done_first;
        out->done_count = ev.done_count;
        out->underrun = ev.underrun;
    }
    if (nj < CTL_MAX_JOINTS) { /* (the compiler makes this memsets: skip them when all run) */
        for (uint32_t j = nj; j < CTL_MAX_JOINTS; j++) {
            out->volt[j] = 0;
            out->ref[j] = 0;
            out->model_pos[j] = 0;
            out->err[j] = 0;
        }
    }
    out->wp_index = c->seq.active;
    out->state = (uint32_t)c->seq.state;
    out->fault = (uint32_t)c->seq.fault;
    c->tick++;
    /* phase == tick % sample_divider: +1 mod the divider, and 0 again when tick wraps at 2^32. */
    c->phase = (c->phase + 1u == c->cfg.sample_divider || c->tick == 0u) ? 0u : c->phase + 1u;
}

/* In the native build the core is one translation unit (core/CMakeLists.txt, PFR_FW_ONE_TU):
 * flatten inlines what the tick calls (the servo's drive and sample, the sequencer's step) into
 * it, and the usual 3 joints get their own copy with the joint loops unrolled. On the Cortex-M3
 * (-Os) one copy, calls kept: less text, and the inlining measured no better there. */
#if defined(PFR_FW_ONE_TU)
__attribute__((flatten)) void ctl_tick(ctl_t *c, const ctl_input_t *in, ctl_output_t *out) {
    if (c->cfg.num_joints == CTL_MAX_JOINTS) {
        tick_joints(c, in, out, CTL_MAX_JOINTS);
    } else {
        tick_joints(c, in, out, c->cfg.num_joints);
    }
}
#else
void ctl_tick(ctl_t *c, const ctl_input_t *in, ctl_output_t *out) {
    tick_joints(c, in, out, c->cfg.num_joints);
}
#endif
