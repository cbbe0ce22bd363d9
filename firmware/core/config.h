/* Controller configuration: one versioned struct holding every runtime gain and setting. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_CONFIG_H
#define PFR_CONFIG_H

#include <stdint.h>
#include "fix.h"

/* Number of joints compiled in. Default 3 (cartesian X/Y/Z; the articulated arm also has 3). Range
 * 1..6. */
#define CTL_MAX_JOINTS 3

/* Waypoint FIFO length in entries. Default 64 (3 joints * 4 B * 64 = 768 B of RAM). Range 2..1024,
 * a power of two is not required. */
#define SEQ_FIFO_LEN 64

/* Bump when ctl_config_t changes layout or meaning; ctl_init rejects any other version.
 * 2: resync_always. 3: profile, and alpha, omega per joint. */
#define CTL_CONFIG_VERSION 3u

typedef enum { SEQ_METHOD_POSITION = 0, SEQ_METHOD_VELOCITY = 1 } seq_method_t;
typedef enum { SEQ_EXC_STEP = 0, SEQ_EXC_RAMP = 1 } seq_excitation_t;
/* The servo's velocity profile (servo.c): the thesis' bang-bang on K1's parabola, or the
 * proximate time-optimal servo (PTOS: a parabola at the decel fraction alpha far from the target, a
 * linear loop of natural frequency omega near it). */
typedef enum { SERVO_PROFILE_THESIS = 0, SERVO_PROFILE_PTOS = 1 } servo_profile_t;

/* Per-joint servo gains (the thesis' computer model, Ch. III.B). */
typedef struct {
    q16_t k;  /* velocity-loop feedback gain K, dimensionless; default 1.0 */
    q16_t k1; /* curve scaling constant K1, dimensionless; default 0.6; (0, 2] */
    q16_t k2; /* amplifier gain K2, V per rad/s; default 10000 */
    q16_t km; /* model motor constant KM, rad/s^2 per V; default 59.29 / 90.25 / 77.44; (0, 1000] */
    q16_t vsat; /* amplifier saturation VSAT, V; default 150; (0, 200] */
    /* PTOS only (the thesis profile ignores them): */
    q16_t alpha; /* decel fraction: the curve brakes at alpha*KM*VSAT; default 0.9; [1/64, 1] */
    q16_t omega; /* linear-zone natural frequency, rad/s; default 2000; [1, 20000] */
} servo_params_t;

typedef struct {
    uint32_t version;        /* CTL_CONFIG_VERSION */
    uint32_t num_joints;     /* joints in use, 1..CTL_MAX_JOINTS; default 3 */
    uint32_t tick_ns;        /* servo tick, ns; default 50000 (50 us); range 1000..1000000 */
    uint32_t sample_divider; /* model resync every this many ticks; T = tick * divider <= 1 s;
                                default 5 */
    uint32_t method;         /* seq_method_t; default position */
    uint32_t excitation;     /* seq_excitation_t; default step */
    uint32_t tv_ticks;       /* RAMP rise time TV in ticks; default 150 (7.5 ms); >= 1 */
    uint32_t tstep_ticks;    /* velocity method: ticks per waypoint; default 160 (8 ms); >= 1 */
    uint32_t adapt_km;       /* 1: the listing's KM re-estimation in SAMPLE; default 0 (off) */
    uint32_t profile;        /* servo_profile_t; default thesis. PTOS resynchronises the model
                                every T whatever resync_always says (its linear zone holds a target
                                with |V| < VALMIN) and feeds a RAMP's rate forward */
    uint32_t resync_always;  /* 1: resynchronise the model every T whatever the drive; default 0:
                                the listing, no resync while |V| < VALMIN (a model at rest on its
                                target is then never corrected: fine for the decoupled cartesian
                                axes, not for an arm whose joints push each other) */
    q16_t valmin;    /* position method: advance when every |E| < VALMIN, rad; default 0.001 */
    q16_t pos_limit; /* |waypoint| and |measured position| limit, rad; default 2*pi*16 */
    servo_params_t joint[CTL_MAX_JOINTS];
} ctl_config_t;

/* Fills cfg with the defaults of the ROBSIM2T listing (App. C): K=1, K1=0.6, K2=10000,
 * KM=59.29/90.25/77.44, VSAT=150 V, VALMIN=0.001, TV=0.0075 s at a 50 us tick, T=250 us; the
 * thesis profile (PTOS's alpha 0.9, omega 2000 rad/s set but unused). */
void ctl_config_default(ctl_config_t *cfg);

#endif
