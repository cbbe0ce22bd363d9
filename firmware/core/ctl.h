/* The controller: N joint servos and the waypoint sequencer behind one ctl_tick(). Pure, no I/O. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_CTL_H
#define PFR_CTL_H

#include <stdbool.h>
#include <stdint.h>
#include "config.h"
#include "seq.h"
#include "servo.h"

typedef enum {
    CTL_OK = 0,
    CTL_ERR_VERSION = 1, /* cfg->version != CTL_CONFIG_VERSION */
    CTL_ERR_JOINTS = 2,  /* num_joints outside 1..CTL_MAX_JOINTS */
    CTL_ERR_TICK = 3,    /* tick_ns or sample_divider out of range */
    CTL_ERR_GAIN = 4,    /* a servo parameter out of range */
    CTL_ERR_SEQ = 5      /* method, excitation, tv, tstep, valmin or pos_limit out of range */
} ctl_status_t;

/* Sensor state for one tick, as the MCU reads it. */
typedef struct {
    q16_t pos[CTL_MAX_JOINTS]; /* encoder: motor position, rad */
    q16_t vel[CTL_MAX_JOINTS]; /* tach: motor velocity, rad/s */
} ctl_input_t;

/* Command and telemetry for one tick. */
typedef struct {
    q16_t volt[CTL_MAX_JOINTS];      /* drive voltage, V */
    q16_t ref[CTL_MAX_JOINTS];       /* reference R, rad */
    q16_t model_pos[CTL_MAX_JOINTS]; /* model position C after the tick, rad */
    q16_t err[CTL_MAX_JOINTS];       /* E = R - C before propagation, rad */
    uint32_t tick;                   /* tick number, from 0 */
    uint32_t wp_index;               /* active waypoint index, SEQ_NONE before the first */
    uint32_t done_first;             /* waypoints completed this tick: [done_first, +done_count) */
    uint32_t done_count;
    uint32_t state; /* seq_state_t */
    uint32_t fault; /* seq_fault_t */
    bool underrun;  /* waiting on an empty FIFO this tick */
} ctl_output_t;

typedef struct {
    ctl_config_t cfg;
    servo_consts_t k[CTL_MAX_JOINTS];
    servo_t servo[CTL_MAX_JOINTS];
    seq_t seq;
    uint32_t tick;
    uint32_t phase; /* tick % cfg.sample_divider, kept by ctl_tick (a countdown, no division) */
} ctl_t;

/* Validates cfg and sets up with the motors at `initial` (rad, num_joints entries): the model and
 * the reference start there, state IDLE. On error the controller is left in FAULT/BAD_CONFIG. */
ctl_status_t ctl_init(ctl_t *c, const ctl_config_t *cfg, const q16_t *initial);
seq_status_t ctl_push_waypoint(ctl_t *c, const q16_t *wp);
/* With a scheduled model KM per joint (see seq_push_km). */
seq_status_t ctl_push_waypoint_km(ctl_t *c, const q16_t *wp, const q16_t *km);
/* With a scheduled KM (or NULL) and the waypoint's own time in ticks (see seq_push_timed). */
seq_status_t ctl_push_waypoint_timed(ctl_t *c, const q16_t *wp, const q16_t *km, uint32_t ticks);
void ctl_end_of_path(ctl_t *c);
uint32_t ctl_fifo_free(const ctl_t *c);
void ctl_start(ctl_t *c);
void ctl_fault(ctl_t *c, seq_fault_t why);
/* Clears an EXTERNAL fault (see seq_resume); the model was kept on the measured state while
 * faulted, so the drive resumes without a jump. Returns true when it resumed. */
bool ctl_resume(ctl_t *c);
void ctl_tick(ctl_t *c, const ctl_input_t *in, ctl_output_t *out);

#endif
