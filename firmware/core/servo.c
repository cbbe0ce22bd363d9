/* One joint of the thesis' servo (Ch. III.B, ROBSIM2T listing): integer-only, a few ops per tick.
 */
/* SPDX-License-Identifier: MIT */
#include "servo.h"

/*
 * The switching curve. The model is a double integrator C'' = KM*V; with full drive VSAT it stops
 * from speed C' in a distance C'^2 / (2*KM*VSAT). So the fastest approach that can still stop at R
 * commands the velocity X' = sign(E) * A*K1 * sqrt(|E|), A = sqrt(2*KM*VSAT), K1 < 1 for margin:
 *
 *     C' (rad/s)
 *      ^            .  X' = +A*K1*sqrt(E)        V = +VSAT below the curve (accelerate),
 *      |        .                                V = -VSAT above it (brake);
 *      |     .                                   K2 = 10000 makes the linear band around the
 *      |   .                                     curve a few micro-rad/s wide: bang-bang.
 *      | .
 *   ---+-----------------------> E = R - C (rad)
 *
 * V = LIMIT(+-VSAT, K2*(X' - K*C')).
 *
 * Ranges and overflow (all q16 unless said; |x| means the largest magnitude over the configured
 * ranges: positions <= 2*pi*16 ~ 100.5 rad, velocities <= 2000 rad/s, KM <= 1000, VSAT <= 200 V,
 * tick <= 1 ms):
 *   E        |R - C| <= 201 rad                       -> saturating subtract, fits q16
 *   sqrt|E|  <= 14.2, taken as round(sqrt(|E_raw| * 2^32)) = sqrt|E| * 2^24 < 2^31.5, so the
 *            curve is exact to 2^-25 rad^0.5 (rounding sqrt to q16 first would cost A*K1/2 LSB);
 *            the integer square root is fix_isqrt64_fast, exactly fix_isqrt64's floor (checked
 *            for every |E_raw| in [0, 2^31) by tests/perf)
 *   A*K1     sqrt(2*1000*200) * K1 <= 633 * K1 <= 1265 (K1 <= 2), Q.20: < 2^30.3
 *   X'       A*K1 * sqrt|E|: < 2^30.3 * 2^31.5 = 2^61.8 before the shift by 28; saturated to
 *            q16 (only reachable for K1 > 1.6 at the largest KM, VSAT and E)
 *   K*C'     q16_mul_sat (K <= 10)
 *   K2*XE    int32*int32 -> int64 < 2^62, clamped to +-VSAT
 *   dV'      V * KM*tick: |V| <= 200*2^16 < 2^24, KM*tick (q32) <= 1000*1e-3*2^32 = 2^32 -> < 2^56
 *   dC       (C'0 + C'1) * tick/2: < 2^32 * 2^21 = 2^53
 * Every rounding is to nearest; C' and C carry at most 1/2 LSB of rounding per tick, which the
 * resync every T discards.
 *
 * Measured cost (`pfr-bench-sil`, ctl_tick_ns: 3 joints on the host, a 2-core Zen 5 VM, pinned,
 * median): ctl_tick ~80 ns, 938 instructions (callgrind), of which servo_drive ~188 per joint,
 * ~76 of them in fix_isqrt64_fast; with the 32-step digit recurrence it was ~170 ns and 1845.
 * On Cortex-M3 fix_isqrt64_fast is ~100 straight-line Thumb-2 instructions (UMULL, CLZ), the
 * recurrence ~800 (static counts from arm-none-eabi-objdump). With the saturation decided without
 * the square root (below; issue 15) the cartesian circle's ctl_tick is 780 x86 instructions
 * (callgrind, was 936) and 799 mean / 1368 max Cortex-M3 instructions (PIL, was 1158 / 1492).
 *
 * Deciding the saturation without the square root (servo_sat_side, used by servo_drive_v, i.e.
 * by ctl_tick). With K2 = 10000 V is +-VSAT on ~99 % of ticks, and then only the side of a
 * threshold matters, not X' itself. Notation (raw integers): ae = |E_raw|, ue = ae * 2^32,
 * y = sqrt(ue) (real), sq24 = the exact path's rounded root, ak1 = ak1_q20 (>= 0, < 2^30.3),
 * M = rshift_round(ak1*sq24, 28) >= 0, mag = min(M, Q16_MAX), xd = sg*mag with sg = -1 for E < 0
 * and +1 otherwise, kc = q16_mul_sat(K, C'), xe = sat(xd - kc), L = rshift_round(K2*xe, 16),
 * V = clamp(L, VSAT). Exactly what servo_drive computes; every step below is an equivalence.
 *  (1) V = +VSAT <=> L >= VSAT <=> K2*xe >= N, N = VSAT*2^16 - 2^15 > 0 (for K2*xe >= 0, L is
 *      floor((K2*xe + 2^15) / 2^16); for K2*xe < 0, L <= 0 < VSAT). Likewise, ties away from
 *      zero being symmetric, V = -VSAT <=> K2*xe <= -N. K2 > 0, so with XH = ceil(N/K2)
 *      (servo_consts_t.xe_sat): V = +VSAT <=> xe >= XH, V = -VSAT <=> xe <= -XH.
 *  (2) If XH > Q16_MAX no q16 xe reaches it: V never saturates, sat_fast is false, and the fast
 *      path is off. Otherwise XH in [1, Q16_MAX]. The clamp sat() to [Q16_MIN, Q16_MAX] is
 *      monotone, fixes every q16 and moves only values beyond the range, so sat(x) >= t <=>
 *      x >= t for t > Q16_MIN and sat(x) <= t <=> x <= t for t < Q16_MAX: with t = XH and t = -XH,
 *      V = +VSAT <=> xd - kc >= XH and V = -VSAT <=> xd - kc <= -XH (xd - kc exact in int64).
 * Multiplying by sg, with kcs = sg*kc (|kcs| <= 2^31): V = sg*VSAT ("toward")  <=> mag >= t1 = XH +
 * kcs, V = -sg*VSAT ("away")   <=> mag <= t2 = kcs - XH   (t2 < t1: never both). (3) mag against an
 * integer t: t1 <= 0: toward holds (mag >= 0). t1 > Q16_MAX: toward fails (mag <= Q16_MAX). Else
 * mag >= t1 <=> M >= t1 <=> ak1*sq24 + 2^27 >= t1*2^28
 *      <=> ak1*sq24 >= P1 = (2*t1 - 1)*2^27. Likewise t2 < 0: away fails; t2 >= Q16_MAX: away
 *      holds; else mag <= t2 <=> M < t2 + 1 <=> ak1*sq24 < P2 = (2*t2 + 1)*2^27.
 *  (4) sq24 rounds y to nearest (floor, +1 when ue > f^2 + f), and |sq24 - y| = 1/2 is
 *      impossible ((f + 1/2)^2 is not an integer), so y - 1/2 < sq24 < y + 1/2. Hence
 *      ak1*y >= P1 + ak1/2 implies ak1*sq24 >= P1 (strictly more when ak1 > 0; when ak1 = 0 the
 *      premise fails since P1 > 0), and ak1*y <= P2 - ak1/2 implies ak1*sq24 < P2 (for ak1 = 0:
 *      0 < P2). Both sides are >= 0, so squaring is exact: toward is certain when
 *      4*ak1^2*ue >= (2*P1 + ak1)^2, away when 2*P2 >= ak1 and 4*ak1^2*ue <= (2*P2 - ak1)^2.
 *      Neither certain: return 0 and take the square root (the linear band, plus X' within
 *      ak1/2^29 < 2.6 LSB of a threshold; for the listing's gains < 0.2 LSB).
 * Sizes: 4*ak1^2*ue = ak1^2 * ae * 2^34 < 2^60.6 * 2^31 * 2^34 = 2^125.7; 2*P1 + ak1 <
 * 2^32 * 2^28 + 2^31 < 2^60.1, squared < 2^120.2; 2*P2 < 2^60. All in fix_u128_t, from 32x32
 * products (fix_mul_u64_u32, fix_sqr_u64: three to five UMULLs on the Cortex-M3).
 *
 * What the fast path leaves stale: only s->xd (X' is not computed). Its one reader is
 * servo_sample's adaptation test, guarded by adapt_km && !sw. servo_drive_v takes the fast path
 * only when !adapt_km || sw; adapt_km is fixed at init and sw only goes false -> true between
 * servo_resets (which write xd = 0). So whenever the adaptation reads s->xd, every drive since
 * the last reset was exact and wrote it. No output carries X' (ctl_output_t has no X'; callers
 * that want it call servo_drive, which is always exact).
 */

/*
 * PTOS (profile SERVO_PROFILE_PTOS; the proximate time-optimal servo of Workman 1987, Franklin,
 * Powell and Workman, Digital Control of Dynamic Systems; not the thesis'). With a = KM*VSAT, the
 * model's full-drive acceleration, and the decel fraction alpha in [1/64, 1]:
 *
 *   f(E) = lin_g * |E|                          for |E| <= yl   (the linear zone)
 *   f(E) = sqrt(2*alpha*a*|E|) - voff           beyond          (the curve, braking at alpha*a)
 *   X'   = sign(E) * f(E) + rd                  (rd: the RAMP reference's velocity, fed forward)
 *   V    = LIMIT(+-VSAT, K2' * (X' - C'))
 *
 * The linear loop V = KM-scaled PD has natural frequency omega and damping zeta; f and its slope
 * are continuous at yl only when zeta = 1/sqrt(2*alpha), so with h = sqrt(alpha/2) = 1/(2 zeta):
 * lin_g = omega*h, K2' = omega/(KM*h) (V per rad/s), yl = a/omega^2 (where the linear drive
 * saturates), voff = a*h/omega. K2' is finite (tens of V per rad/s for the listing's joints, not
 * the thesis' K2 = 10000): near the curve the drive is linear, so the loop settles instead of
 * chattering, and braking at alpha close to 1 costs sqrt((1 + alpha)/(2 alpha)) of the optimal
 * time (1.027 at 0.9) for a double integrator. The curve's coefficient sqrt(2*alpha*a) is the
 * thesis' A*K1 with K1 = sqrt(alpha) (ak1_q20). PTOS resynchronises the model every T whatever
 * the drive (its linear zone holds a target with |V| < VALMIN, where the listing's rule would
 * leave the model uncorrected) and never takes the sqrt-free saturation path (sat_fast: it is
 * the thesis law's). Ranges: E, C', rd q16; f <= Q16_MAX by saturation; K2' * (X' - C') < 2^62;
 * the constants and their rounding in ptos_of; tests/firmware/ptos_test.cpp checks the fixed
 * point against the law in double within derived LSB bounds.
 */

static q16_t q16_clamp(int64_t v, q16_t lim) {
    if (v > (int64_t)lim) {
        return lim;
    }
    if (v < -(int64_t)lim) {
        return -lim;
    }
    return (q16_t)v;
}

/* KM*tick in q32 for a q16 KM: km_raw * tick_ns * 2^16 / 1e9 (km_raw*tick_ns < 2^26 * 2^20). */
static q32_t kmt_of(q16_t km, uint32_t tick_ns) {
    const uint64_t a = (uint64_t)(uint32_t)km * tick_ns;
    return (q32_t)fix_muldiv_u64(a, 65536u, 1000000000u);
}

/* A*K1 in Q.20 for a model KM (the listing computes A = SQRT(2*KM*VSAT) in its DERIVATIVE
 * section, so A follows KM when the adaptation changes it). km_raw*vsat_raw = KM*VSAT*2^32, times
 * 2 and 2^8 is 2*KM*VSAT*2^40 <= 2^58.6, whose square root is A*2^20. Rounded to nearest. */
static int64_t ak1_of(q16_t km, q16_t vsat, q16_t k1) {
    const uint64_t x = (2u * (uint64_t)(uint32_t)km * (uint64_t)(uint32_t)vsat) << 8;
    /* The fast square root (bit-identical to fix_isqrt64): this runs inside ctl_tick whenever KM
     * changes (scheduled per waypoint, or adapted), where the bitwise loop was ~700 Cortex-M3
     * instructions a joint (tools/pil-profile, README "PIL"). */
    uint64_t a = fix_isqrt64_fast(x);
    if (x > a * a + a) {
        a++;
    }
    return fix_rshift_round((int64_t)a * (int64_t)k1, 16u);
}

bool servo_consts_init(servo_consts_t *k, const servo_params_t *p, const ctl_config_t *cfg) {
    /* K1 > 1 would ask for more deceleration than the model has; 2 leaves room to experiment. */
    if (p->km <= 0 || p->km > 1000 * Q16_ONE || p->vsat <= 0 || p->vsat > 200 * Q16_ONE ||
        p->k2 <= 0 || p->k1 <= 0 || p->k1 > 2 * Q16_ONE || p->k < 0 || p->k > 10 * Q16_ONE) {
        return false;
    }
    const bool ptos = cfg->profile == (uint32_t)SERVO_PROFILE_PTOS;
    if (cfg->profile > (uint32_t)SERVO_PROFILE_PTOS ||
        (ptos && (p->alpha < Q16_ONE / 64 || p->alpha > Q16_ONE || p->omega < Q16_ONE ||
                  p->omega > 20000 * Q16_ONE))) {
        return false;
    }
    k->profile = cfg->profile;
    k->omega = p->omega;
    /* h = sqrt(alpha/2) rounded: sqrt(alpha_raw * 2^15) = sqrt(alpha/2) * 2^16, in [0.088, 0.71].
     */
    k->h = 0;
    if (ptos) {
        const uint64_t x = (uint64_t)(uint32_t)p->alpha << 15;
        uint64_t r = fix_isqrt64(x);
        r += (x > r * r + r) ? 1u : 0u; /* to nearest (no ties: x is an integer) */
        k->h = (q16_t)r;
    }
    k->lin_g = ptos ? q16_mul_sat(p->omega, k->h) : 0; /* <= 20000 * 0.71 */
    /* The curve's coefficient is the thesis' A*K1 with K1 = sqrt(alpha) (braking at alpha*A^2/2).
     */
    k->k1 = ptos ? q16_sqrt(p->alpha) : p->k1;
    k->k = p->k;
    k->k2 = p->k2;
    k->vsat = p->vsat;
    k->half_t = (q32_t)fix_muldiv_u64(cfg->tick_ns, 1u << 31, 1000000000u);
    k->valmin = cfg->valmin;
    k->tick_ns = cfg->tick_ns;
    k->sample_ns = cfg->tick_ns * cfg->sample_divider; /* ctl_init keeps this < 2^32 */
    k->adapt_km = cfg->adapt_km != 0u;
    k->resync_always = cfg->resync_always != 0u || ptos;
    /* ceil(N / K2), N = VSAT_raw*2^16 - 2^15 in (0, 2^40): see "Deciding the saturation". */
    const int64_t n_sat = (int64_t)p->vsat * 65536 - 32768;
    const int64_t xe_sat = (n_sat + (int64_t)p->k2 - 1) / (int64_t)p->k2;
    k->sat_fast = xe_sat <= (int64_t)Q16_MAX && !ptos;
    k->xe_sat = k->sat_fast ? (q16_t)xe_sat : Q16_MAX;
    return true;
}

/* PTOS's KM-dependent constants ("PTOS" below), truncated (the divisions floor). With
 * a = KM*VSAT: x1 = km_raw*vsat_raw * 2^16 / omega_raw = (a/omega) * 2^32 (km_raw*vsat_raw <
 * 2^49.5, x1 < 2^49.5 as omega >= 1); yl = x1 / omega_raw = (a/omega^2) in q16; voff = (a/omega)*h
 * = (x1 >> 16) * h_raw >> 16 < 2^33.6 * 2^15.5: int64, kept unsaturated (ptos_v); K2' =
 * omega/(KM*h) = omega_raw * 2^16 / (KM*h)_raw, saturated (a gain beyond 32767 V per rad/s only at
 * KM*h < 0.061 with omega = 2000). */
static void ptos_of(servo_t *s, const servo_consts_t *k) {
    if (k->profile != (uint32_t)SERVO_PROFILE_PTOS) {
        s->p_yl = 0;
        s->p_voff = 0;
        s->p_k2 = 0;
        return;
    }
    const uint32_t om = (uint32_t)k->omega;
    const uint64_t x1 = fix_muldiv_u64((uint64_t)(uint32_t)s->km * (uint32_t)k->vsat, 65536u, om);
    const uint64_t yl = fix_muldiv_u64(x1, 1u, om);
    s->p_yl = yl > (uint64_t)Q16_MAX ? Q16_MAX : (q16_t)yl;
    s->p_voff = fix_rshift_round((int64_t)(x1 >> 16) * k->h, 16u);
    const q16_t kmh = q16_mul_sat(s->km, k->h);
    const uint64_t k2 = kmh > 0 ? fix_muldiv_u64(om, 65536u, (uint32_t)kmh) : UINT64_MAX;
    s->p_k2 = k2 > (uint64_t)Q16_MAX ? Q16_MAX : (q16_t)k2;
}

void servo_reset(servo_t *s, const servo_consts_t *k, q16_t km, q16_t pos, q16_t vel) {
    s->c = pos;
    s->cd = vel;
    s->v = 0;
    s->xd = 0;
    s->n = 0;
    s->sw = false;
    servo_set_km(s, k, km);
}

void servo_set_km(servo_t *s, const servo_consts_t *k, q16_t km) {
    s->km = km;
    s->kmt = kmt_of(km, k->tick_ns);
    s->ak1_q20 = ak1_of(km, k->vsat, k->k1);
    s->dv_sat = q16_mul_q32(k->vsat, s->kmt);
    ptos_of(s, k);
}

/* The listing's KM re-estimate KS = |2*CR| / ((N*T)^2 * V), in integers:
 *   x1 = 2|CR|*2^16 * 1e9 / NT_ns      (= 2*CR*2^32 / NT_s, as a raw 64-bit number)
 *   x2 = x1 * 1e9 / NT_ns              (= a * 2^32, a = 2*CR / NT_s^2 in rad/s^2)
 *   KS = x2 / V_raw                    (= a / V in q16)
 * fix_muldiv_u64 keeps 96-bit intermediates and saturates. |V| is used: with V < 0 the listing's
 * formula gives a negative KM, which is not a motor constant (its SW test stops negative moves
 * from adapting at once in practice). Returns false when no estimate can be made. */
static bool adapt_estimate(const servo_t *s, const servo_consts_t *k, q16_t cr, q16_t *km_out) {
    const uint64_t nt_ns = (uint64_t)s->n * k->sample_ns;
    if (nt_ns == 0u || nt_ns > UINT32_MAX || s->v == 0) {
        return false;
    }
    const uint64_t two_cr = 2u * (uint64_t)(uint32_t)q16_abs_sat(cr);
    const uint64_t x1 = fix_muldiv_u64(two_cr << 16, 1000000000u, (uint32_t)nt_ns);
    const uint64_t x2 = fix_muldiv_u64(x1, 1000000000u, (uint32_t)nt_ns);
    const uint64_t v = (uint64_t)(uint32_t)q16_abs_sat(s->v);
    uint64_t ks = x2 / v;
    if (ks > (uint64_t)(1000 * Q16_ONE)) {
        ks = (uint64_t)(1000 * Q16_ONE);
    }
    if (ks == 0u) {
        return false;
    }
    *km_out = (q16_t)ks;
    return true;
}

void servo_sample(servo_t *s, const servo_consts_t *k, q16_t cr, q16_t crd) {
    /* The listing compares the drive voltage with VALMIN here ("IF(ABS(V1).LT.VALMIN) GOTO 112"):
     * while the drive is off there is no resync and N does not count. */
    if (!k->resync_always && q16_abs_sat(s->v) < k->valmin) {
        return;
    }
    if (s->n == 0u) { /* first sample: count only */
        s->n = 1u;
        return;
    }
    if (k->adapt_km && !s->sw) {
        if (s->cd > s->xd) {
            s->sw = true;
        } else {
            q16_t km;
            if (adapt_estimate(s, k, cr, &km)) {
                servo_set_km(s, k, km);
            }
        }
    }
    s->c = cr;
    s->cd = crd;
    s->n++;
}

/* The model C'' = KM*V over one tick with V held, given dv = q16_mul_q32(V, KM*tick). */
static inline void propagate_dv(servo_t *s, const servo_consts_t *k, q16_t v, q16_t dv) {
    const q16_t cd1 = q16_add_sat(s->cd, dv);
    const int64_t dc = fix_rshift_round(((int64_t)s->cd + (int64_t)cd1) * k->half_t, 32u);
    s->c = q16_sat64((int64_t)s->c + dc);
    s->cd = cd1;
    s->v = v;
}

/* V for E = e, the exact way (through sqrt|E|), and X'; no state change. */
static inline q16_t exact_v(const servo_t *s, const servo_consts_t *k, q16_t e, q16_t *xd_out) {
    const uint64_t ue = (uint64_t)(uint32_t)q16_abs_sat(e) << 32;
    uint64_t sq24 = fix_isqrt64_fast(ue); /* sqrt|E| * 2^24, rounded to nearest below */
    if (ue > sq24 * sq24 + sq24) {
        sq24++;
    }
    const q16_t mag = q16_sat64(fix_rshift_round(s->ak1_q20 * (int64_t)sq24, 28u));
    const q16_t xd = (e < 0) ? -mag : mag; /* mag >= 0 and <= Q16_MAX: negation is safe */
    const q16_t xe = q16_sub_sat(xd, q16_mul_sat(k->k, s->cd));
    *xd_out = xd;
    return q16_clamp(fix_rshift_round((int64_t)k->k2 * (int64_t)xe, 16u), k->vsat);
}

/* PTOS's V for E = e with the reference moving at rd, and X'; no state change. */
static inline q16_t ptos_v(const servo_t *s, const servo_consts_t *k, q16_t e, q16_t rd,
                           q16_t *xd_out) {
    const q16_t ae = q16_abs_sat(e);
    q16_t f;
    if (ae <= s->p_yl) {
        f = q16_mul_sat(k->lin_g, ae); /* the linear zone */
    } else {
        const uint64_t ue = (uint64_t)(uint32_t)ae << 32;
        uint64_t sq24 = fix_isqrt64_fast(ue);
        if (ue > sq24 * sq24 + sq24) {
            sq24++;
        }
        /* The curve and the offset unsaturated (each < 2^50), then their difference saturated:
         * saturating each first gave f = Q16_MAX - Q16_MAX = 0 (no drive) far beyond the linear
         * zone when both exceed Q16_MAX (KM 1000, VSAT 200, omega 4, E = 13000 rad). */
        const int64_t mag = fix_rshift_round(s->ak1_q20 * (int64_t)sq24, 28u);
        f = mag > s->p_voff ? q16_sat64(mag - s->p_voff) : 0;
    }
    const q16_t xd = q16_add_sat((e < 0) ? -f : f, rd); /* f >= 0: negation is safe */
    const q16_t xe = q16_sub_sat(xd, s->cd);
    *xd_out = xd;
    /* p_k2 * xe: both below 2^31 in magnitude, so the product is below 2^62. */
    return q16_clamp(fix_rshift_round((int64_t)s->p_k2 * (int64_t)xe, 16u), k->vsat);
}

void servo_drive_ff(servo_t *s, const servo_consts_t *k, q16_t r, q16_t rd, servo_out_t *out) {
    const q16_t e = q16_sub_sat(r, s->c);
    q16_t xd;
    const q16_t v = (k->profile == (uint32_t)SERVO_PROFILE_PTOS) ? ptos_v(s, k, e, rd, &xd)
                                                                 : exact_v(s, k, e, &xd);
    propagate_dv(s, k, v, q16_mul_q32(v, s->kmt));
    s->xd = xd;
    out->e = e;
    out->xd = xd;
    out->v = v;
}

void servo_drive(servo_t *s, const servo_consts_t *k, q16_t r, servo_out_t *out) {
    servo_drive_ff(s, k, r, 0, out);
}

int servo_sat_side(const servo_t *s, const servo_consts_t *k, q16_t e) {
    if (!k->sat_fast) {
        return 0;
    }
    /* Steps (2)-(4) of "Deciding the saturation" above; sg = sign(E), kcs = sg*K*C'. */
    const int sg = (e < 0) ? -1 : 1;
    const int64_t kc = q16_mul_sat(k->k, s->cd);
    const int64_t kcs = (e < 0) ? -kc : kc;
    const int64_t t1 = (int64_t)k->xe_sat + kcs; /* V = sg*VSAT  <=>  mag >= t1 */
    const int64_t t2 = kcs - (int64_t)k->xe_sat; /* V = -sg*VSAT  <=>  mag <= t2 */
    if (t1 <= 0) {
        return sg;
    }
    if (t2 >= (int64_t)Q16_MAX) {
        return -sg;
    }
    const uint32_t ak1 = (uint32_t)s->ak1_q20; /* < 2^30.3 */
    const fix_u128_t lhs = /* 4 * ak1^2 * ue = ak1^2 * |E_raw| * 2^34 < 2^125.7 */
        fix_u128_shl(fix_mul_u64_u32((uint64_t)ak1 * ak1, (uint32_t)q16_abs_sat(e)), 34u);
    /* toward: t1 in [1, Q16_MAX], 2*P1 + ak1 < 2^60.1. away: t2 in [0, Q16_MAX - 1], 2*P2 < 2^60,
     * certain only when 2*P2 >= ak1. The two are exclusive, so their order does not matter.
     * (Trying first the side V took last tick measured no better: the drive chatters.) */
    if (t1 <= (int64_t)Q16_MAX &&
        !fix_u128_lt(lhs, fix_sqr_u64(((uint64_t)(2 * t1 - 1) << 28) + ak1))) {
        return sg;
    }
    if (t2 < 0) {
        return 0; /* mag >= 0 > t2, and not surely >= t1: the linear band (or undecided) */
    }
    const uint64_t p2 = (uint64_t)(2 * t2 + 1) << 28;
    if (p2 >= ak1 && !fix_u128_lt(fix_sqr_u64(p2 - ak1), lhs)) {
        return -sg;
    }
    return 0;
}

q16_t servo_drive_v(servo_t *s, const servo_consts_t *k, q16_t r, q16_t rd, q16_t *e_out) {
    if (k->profile == (uint32_t)SERVO_PROFILE_PTOS) {
        servo_out_t o;
        servo_drive_ff(s, k, r, rd, &o);
        *e_out = o.e;
        return o.v;
    }
    const q16_t e = q16_sub_sat(r, s->c);
    /* s->xd is read only by servo_sample's adaptation while it runs (adapt_km && !sw): then X' is
     * always computed, so a stale s->xd never reaches it ("What the fast path leaves stale"). */
    const int side = (!k->adapt_km || s->sw) ? servo_sat_side(s, k, e) : 0;
    q16_t v, dv;
    if (side != 0) {
        /* dv = q16_mul_q32(+-VSAT, kmt) = +-dv_sat: rounding ties away from zero is odd, and
         * |VSAT * kmt| >> 32 < 2^24 never saturates. */
        v = (side > 0) ? k->vsat : -k->vsat;
        dv = (side > 0) ? s->dv_sat : -s->dv_sat;
    } else {
        q16_t xd;
        v = exact_v(s, k, e, &xd);
        dv = q16_mul_q32(v, s->kmt);
        s->xd = xd;
    }
    propagate_dv(s, k, v, dv);
    *e_out = e;
    return v;
}
