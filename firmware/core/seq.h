/* Waypoint sequencer: bounded FIFO, position/velocity method, STEP/RAMP excitation, advance
 * reports. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_SEQ_H
#define PFR_SEQ_H

#include <stdbool.h>
#include <stdint.h>
#include "config.h"
#include "fix.h"

typedef enum {
    SEQ_IDLE = 0,    /* configured, not started: holds the initial reference */
    SEQ_RUNNING = 1, /* executing waypoints */
    SEQ_DONE = 2,    /* last waypoint (after end of path) completed: holds it */
    SEQ_FAULT = 3    /* stopped; see seq_fault_t; drive is 0 V */
} seq_state_t;

typedef enum {
    SEQ_FAULT_NONE = 0,
    SEQ_FAULT_BAD_CONFIG = 1, /* ctl_init rejected the configuration */
    SEQ_FAULT_WAYPOINT_RANGE =
        2, /* a pushed waypoint exceeds pos_limit, or its KM is outside [0, 1000] */
    SEQ_FAULT_FIFO_OVERFLOW = 3, /* a push into a full FIFO (the host broke flow control) */
    SEQ_FAULT_SENSOR_RANGE = 4,  /* a measured position exceeds pos_limit */
    SEQ_FAULT_EXTERNAL = 5       /* raised by the application (e.g. watchdog) */
} seq_fault_t;

typedef enum { SEQ_OK = 0, SEQ_ERR_FULL = 1, SEQ_ERR_RANGE = 2, SEQ_ERR_STATE = 3 } seq_status_t;

/* Per-joint RAMP generator: an exact integer line from the previous reference to the target over
 * n ticks (Bresenham: whole LSBs per tick plus a remainder accumulator), so the last step lands
 * exactly on the target without drift or a per-tick division. */
typedef struct {
    q16_t ref;     /* current reference, rad */
    int32_t q;     /* whole LSBs added per tick: delta / n, truncated */
    int32_t r;     /* |delta % n| */
    int32_t dir;   /* sign of delta % n: the extra LSB's direction */
    uint32_t n;    /* ramp length, ticks */
    uint32_t acc;  /* remainder accumulator, 0..n-1 */
    uint32_t left; /* ticks still to go; 0 once ref == target */
    q16_t rate;    /* delta / (n * tick), rad/s (0 for n = 1 and unless feed_rate) */
    q16_t vel;     /* the reference's velocity this tick: rate while it moved, else 0 */
} seq_ramp_t;

typedef struct {
    /* FIFO of waypoints in motor radians; head is the next one to execute. */
    q16_t fifo[SEQ_FIFO_LEN][CTL_MAX_JOINTS];
    /* Model KM scheduled with each waypoint, per joint; 0 = keep the one in use. */
    q16_t fifo_km[SEQ_FIFO_LEN][CTL_MAX_JOINTS];
    /* Each waypoint's own time in ticks (see seq_push_timed); 0 = the configured tstep. */
    uint32_t fifo_ticks[SEQ_FIFO_LEN];
    uint32_t head, count;
    uint32_t pushed;  /* waypoints accepted so far: the index the next push gets */
    bool end_of_path; /* no more waypoints will come */
    /* Active waypoint. */
    q16_t target[CTL_MAX_JOINTS];
    q16_t target_km[CTL_MAX_JOINTS]; /* the active waypoint's scheduled KM (0: none) */
    bool km_new;                     /* set when a waypoint with a KM became active */
    uint32_t active;                 /* index of the active waypoint; SEQ_NONE before the first */
    uint32_t elapsed;                /* ticks the active waypoint has been applied for */
    uint32_t active_tstep;           /* velocity method: ticks the active waypoint lasts */
    bool waiting;                    /* the active waypoint completed; waiting for the next one */
    seq_ramp_t ramp[CTL_MAX_JOINTS];
    seq_state_t state;
    seq_fault_t fault;
    seq_state_t before_fault; /* state to return to when an EXTERNAL fault is cleared */
    uint32_t underruns;       /* ticks spent waiting on an empty FIFO */
    /* Copy of the settings it needs. */
    uint32_t num_joints, method, excitation, tv_ticks, tstep_ticks, tick_ns;
    q16_t valmin, pos_limit;
    bool feed_rate; /* keep ramp[].rate and vel (the PTOS profile feeds them forward) */
} seq_t;

#define SEQ_NONE UINT32_MAX
/* Longest time a waypoint may ask for (seq_push_timed): 2^24 ticks, 839 s at 50 us. */
#define SEQ_MAX_WAYPOINT_TICKS 0x1000000u

/* Result of one sequencer step. */
typedef struct {
    uint32_t done_first; /* first waypoint index completed this tick */
    uint32_t done_count; /* how many completed this tick (in order), usually 0 or 1 */
    bool underrun;       /* active waypoint completed but the FIFO is empty (not end of path) */
} seq_events_t;

void seq_init(seq_t *s, const ctl_config_t *cfg, const q16_t *initial);
/* Queues a waypoint. Refused (SEQ_ERR_STATE) after end of path, when DONE, or in a final fault;
 * accepted while an EXTERNAL fault pauses the run. A full FIFO or a waypoint beyond pos_limit is
 * a final fault (FIFO_OVERFLOW, WAYPOINT_RANGE), also during a pause. */
seq_status_t seq_push(seq_t *s, const q16_t *wp);
/* The same with a model KM per joint for the servo to use from this waypoint on (NULL, or 0 for a
 * joint: keep the KM in use). A KM outside [0, 1000] is a WAYPOINT_RANGE fault. */
seq_status_t seq_push_km(seq_t *s, const q16_t *wp, const q16_t *km);
/* The same with the waypoint's own time: `ticks` replaces tstep for it (the velocity method's
 * time per waypoint) and scales its RAMP to tv * ticks / tstep ticks (at least 1), so a host can
 * slow a path down before a corner without new waypoints. 0: the configured tstep and tv. Above
 * SEQ_MAX_WAYPOINT_TICKS it is a WAYPOINT_RANGE fault. */
seq_status_t seq_push_timed(seq_t *s, const q16_t *wp, const q16_t *km, uint32_t ticks);
void seq_end_of_path(seq_t *s);
uint32_t seq_free(const seq_t *s);
void seq_start(seq_t *s);
void seq_set_fault(seq_t *s, seq_fault_t why);
/* Leaves an EXTERNAL fault (e.g. a watchdog trip) for the state held before it; any other fault
 * is final. Returns true when it resumed. */
bool seq_resume(seq_t *s);

/* One sequencer tick. abs_err[j] = |R - C| of each joint against the current reference (the
 * position method's test). Advances as the method says and writes this tick's reference per joint
 * into ref[]. */
void seq_step(seq_t *s, const q16_t *abs_err, q16_t *ref, seq_events_t *ev);

#endif
