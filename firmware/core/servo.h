/* One joint of the thesis' servo: bang-bang drive on a parabolic switching curve, with model
 * resync. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_SERVO_H
#define PFR_SERVO_H

#include <stdbool.h>
#include <stdint.h>
#include "config.h"
#include "fix.h"

/* Constants derived once from the configuration (ctl_init), so the tick is a few integer ops. */
typedef struct {
    q16_t k1;     /* K1 */
    q16_t k;      /* K */
    q16_t k2;     /* K2, V per rad/s */
    q16_t vsat;   /* V */
    q32_t half_t; /* tick/2 in s, q32 (trapezoid position update) */
    q16_t valmin; /* rad (also the listing's |V| threshold in SAMPLE, see servo.c) */
    uint32_t tick_ns;
    uint32_t sample_ns; /* T = tick * sample_divider, ns */
    bool adapt_km;
    bool resync_always; /* resync every T, not only while |V| >= VALMIN */
    /* The saturation thresholds of X'E = X' - K*C' (servo.c, "Deciding the saturation"):
     * V = +VSAT exactly when X'E >= xe_sat, V = -VSAT exactly when X'E <= -xe_sat;
     * xe_sat = ceil((VSAT_raw * 2^16 - 2^15) / K2_raw). sat_fast: xe_sat <= Q16_MAX (X'E is a
     * q16, so otherwise V never saturates) and servo_drive_v may decide V without sqrt|E|. */
    q16_t xe_sat;
    bool sat_fast;
    /* The profile (servo_profile_t) and PTOS's constants (servo.c, "PTOS"): */
    uint32_t profile;
    q16_t omega; /* linear-zone natural frequency, rad/s */
    q16_t h;     /* sqrt(alpha/2) = 1/(2*zeta) */
    q16_t lin_g; /* omega*h, 1/s: X' = lin_g * E in the linear zone */
} servo_consts_t;

/* Mutable state of one joint's computer model. */
typedef struct {
    q16_t c;         /* model position C, rad */
    q16_t cd;        /* model velocity C', rad/s */
    q16_t v;         /* last drive voltage, V */
    q16_t xd;        /* last commanded velocity X', rad/s (the adaptation's stop test) */
    q16_t km;        /* model KM in use (changes with the adaptation and with a scheduled KM; the
                        adaptation may overwrite a scheduled one at its next sample), rad/s^2 per V */
    q32_t kmt;       /* KM*tick: velocity change per volt per tick, (rad/s)/V; follows km */
    int64_t ak1_q20; /* A*K1 = sqrt(2*KM*VSAT)*K1 in Q.20; follows km (the listing's A does) */
    q16_t dv_sat;    /* q16_mul_q32(VSAT, kmt): C' change of a tick at V = +VSAT; follows km
                        (servo_drive_v's saturated ticks; kmt, ak1_q20 and dv_sat are set
                        together by servo_reset and servo_set_km only) */
    /* PTOS, following km like ak1_q20 (whose K1 is then sqrt(alpha)): */
    q16_t p_yl;     /* linear-zone half-width KM*VSAT/omega^2, rad */
    int64_t p_voff; /* curve offset KM*VSAT*h/omega, rad/s in q16, not saturated (< 2^49: beyond
                       Q16_MAX when omega is small, and the curve minus it still reaches f) */
    q16_t p_k2;     /* velocity-loop gain omega/(KM*h), V per rad/s */
    uint32_t n;     /* samples taken (listing N) */
    bool sw;        /* adaptation finished (listing SW) */
} servo_t;

/* What one tick computed, for telemetry. */
typedef struct {
    q16_t e;  /* E = R - C, rad */
    q16_t xd; /* commanded velocity X', rad/s */
    q16_t v;  /* drive voltage, V */
} servo_out_t;

/* Fails (returns false) when the parameters are outside the ranges documented in config.h. */
bool servo_consts_init(servo_consts_t *k, const servo_params_t *p, const ctl_config_t *cfg);
void servo_reset(servo_t *s, const servo_consts_t *k, q16_t km, q16_t pos, q16_t vel);
/* A new model KM (a scheduled one: the host knows the arm's inertia at the next waypoint), in
 * (0, 1000]; KM*tick and A*K1 follow it as with the adaptation. Position and velocity are kept. */
void servo_set_km(servo_t *s, const servo_consts_t *k, q16_t km);

/* The three parts of one tick, in the order ctl_tick calls them (so the position method can test
 * E against the current reference and apply a new waypoint in the same tick, as the listing's
 * ENDRUN/CONTIN does):
 *   servo_sample: on sample ticks, resynchronise the model to the measured motor state (cr, crd)
 *                 as in the listing's SAMPLE section (with the optional KM adaptation);
 *   servo_error:  E = R - C for a reference r (saturated), no state change;
 *   servo_drive:  X', V = LIMIT(+-VSAT, K2*(X' - K*C')), then the model C'' = KM*V propagated
 *                 over one tick with V held. */
void servo_sample(servo_t *s, const servo_consts_t *k, q16_t cr, q16_t crd);
static inline q16_t servo_error(const servo_t *s, q16_t r) {
    return q16_sub_sat(r, s->c);
}
void servo_drive(servo_t *s, const servo_consts_t *k, q16_t r, servo_out_t *out);
/* servo_drive with the reference's velocity rd (rad/s) over this tick fed forward: PTOS adds rd
 * to X'; the thesis profile ignores it (servo_drive is servo_drive_ff with rd = 0). */
void servo_drive_ff(servo_t *s, const servo_consts_t *k, q16_t r, q16_t rd, servo_out_t *out);

/* The same tick as servo_drive_ff for a caller that needs E and V only (ctl_tick): returns V,
 * writes E to *e_out, and leaves s exactly as servo_drive_ff would, except (thesis profile) s->xd
 * when the saturation was decided without X' (servo_sat_side != 0; never while the KM adaptation
 * runs, the only reader of s->xd; see servo.c). Every output (E, V, C, C', s->v) equals
 * servo_drive's bit for bit. */
q16_t servo_drive_v(servo_t *s, const servo_consts_t *k, q16_t r, q16_t rd, q16_t *e_out);

/* Which way servo_drive's V saturates for the error e = R - C and the model state in s, decided
 * from products (no square root): +1 when it is +VSAT, -1 when -VSAT, 0 when this cannot tell
 * (V in the linear band, or X' within half an LSB of sqrt|E| of a threshold). Never wrong: a
 * nonzero answer is servo_drive's V (proof in servo.c; tests/firmware/sat_decision_test.cpp). */
int servo_sat_side(const servo_t *s, const servo_consts_t *k, q16_t e);

#endif
