// PTOS servo profile (firmware/core/servo.c): fixed point vs a double reference, the linear-zone
// edge, parameter ranges, KM scheduling, a double-integrator closed loop, the RAMP rate feed.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "pfr/common/fixq.hpp"
extern "C" {
#include "ctl.h"
}

namespace {

using pfr::fixq::from_double;
using pfr::fixq::to_double;

__extension__ typedef unsigned __int128 u128; // exact reference integers (floor of a 2^66 ratio)

constexpr double kTwo16 = 65536.0;
constexpr uint64_t kSeed = 0x5054'4f53'1987'0001ull; // "PTOS", the thesis' year

double q(q16_t v) {
    return to_double(v);
}

// The PTOS law in double, evaluated from the real values of the raw integers the firmware holds
// (KM = km_raw / 2^16 etc.), so the comparison measures the arithmetic, not the quantisation of
// the parameters. a = KM*VSAT, h = sqrt(alpha/2):
//   yl = a/omega^2, lin_g = omega*h, voff = a*h/omega, K2' = omega/(KM*h)
//   f(E) = lin_g*|E| for |E| <= yl, else sqrt(2*alpha*a*|E|) - voff
//   X' = sign(E)*f(E) + rd,  V = LIMIT(+-VSAT, K2'*(X' - C'))
// K2' is taken saturated at Q16_MAX (32768 V per rad/s), as ptos_of documents: the gain is a q16.
struct Rig {
    std::string name;
    ctl_config_t cfg{};
    servo_consts_t k{};
    servo_t s{};
    q16_t km_raw = 0, vsat_raw = 0, alpha_raw = 0, omega_raw = 0;
    double km = 0, vsat = 0, alpha = 0, omega = 0, a = 0, h = 0, big_a = 0;
    double yl = 0, lin_g = 0, voff = 0, k2 = 0; // k2: saturated as above
    double dk2_raw = 0;                         // bound on |p_k2 - K2'| in LSB (below)
};

// ---- Error bounds, in LSB of q16 (2^-16 of the unit). eps = 2^-16. ----
//
// Constants (servo_consts_init, ptos_of, ak1_of), each rounded or truncated once:
//   h_raw      = round(sqrt(alpha_raw * 2^15)) : |h_raw - h*2^16| <= 1/2
//   lin_g_raw  = round(omega_raw * h_raw / 2^16) : |lin_g_raw - omega*h*2^16| <= omega/2 + 1/2
//   K1_raw     = q16_sqrt(alpha) : |K1_raw - sqrt(alpha)*2^16| <= 1/2
//   A20        = round(sqrt(2*KM*VSAT * 2^40)) : |A20 - A*2^20| <= 1/2, A = sqrt(2a)
//   ak1 (Q.20) = round(A20 * K1_raw / 2^16) : |ak1 - A*sqrt(alpha)*2^20| <= Dak1 =
//                8*A + sqrt(alpha)/2 + 2^-18 + 1/2 (the 8*A is K1's half LSB times A*2^20*2^-16)
//   p_yl       = floor(floor(km*vsat*2^16 / om) / om) = floor(yl*2^16) exactly (nested floors of
//                an integer quotient), saturated: so |E| <= yl <=> |E_raw| <= p_yl for integer
//                |E_raw|, and the linear/nonlinear choice is the real one (a double yl can still
//                disagree at a tie by its own rounding; then the continuity term below applies)
//   voff_raw   = round(floor(a/omega * 2^16) * h_raw / 2^16) : |voff_raw - voff*2^16| <= Bvoff =
//                (a/omega)/2 + h + 2^-17 + 1/2 (h's half LSB times a/omega; the truncation of
//                a/omega, < 1 LSB, times h_raw/2^16; the rounding)
//   p_k2       = floor(om * 2^16 / round(km_raw * h_raw / 2^16)), saturated: the divisor is
//                KM*h*2^16 within KM/2 + 1/2, so p_k2 lies in [Q/(m + d) - 1, Q/(m - d)] with
//                Q = om*2^16, m = KM*h*2^16, d = KM/2 + 1/2, each end saturated; dk2_raw is the
//                larger distance of those ends from the (saturated) exact K2'*2^16.
// Per state, X' (the sign and rd are exact; |X'| < 9100 rad/s never saturates):
//   linear zone:    f = round(lin_g_raw * |E_raw| / 2^16) : Blin = (omega + 1)*|E|/2 + 1/2
//   nonlinear zone: mag = round(ak1 * sq24 / 2^28), |sq24 - sqrt|E|*2^24| < 1/2 :
//                   Bmag = Dak1*(sqrt|E|/16 + 2^-29) + A*sqrt(alpha)/512 + 1/2;
//                   f = max(mag - voff_raw, 0) (max(.,0) is 1-Lipschitz and the real f >= 0):
//                   Bnl = Bmag + Bvoff
//   branch differs from the double's (only at a double tie, see p_yl): + |f_lin(E) - f_nl(E)|,
//                   which the continuity of f at yl (value and slope) makes
//                   voff*(1 - sqrt(|E|/yl))^2: one LSB from the edge at most omega*h/yl_lsb LSB
//                   (about a quarter of that), with yl_lsb = yl*2^16.
// V: L = p_k2*XE/2^16 against K2'*XE_ref: |dL| <= (p_k2/2^16)*BX + (dk2_raw/2^16)*|XE_ref| (both
//   in LSB, XE exact in C'), + 1/2 for the rounding; LIMIT(+-VSAT) is 1-Lipschitz.
// Each bound adds kSlack for the double evaluation itself (relative 1e-12 of the value, < 0.001
// LSB at the largest |X'| of 6e8 LSB).
constexpr double kSlackAbs = 1e-3;
constexpr double kSlackRel = 1e-12;

double dak1_q20(const Rig &g) {
    return 8.0 * g.big_a + 0.5 * std::sqrt(g.alpha) + std::ldexp(1.0, -18) + 0.5;
}
double bvoff_lsb(const Rig &g) {
    return (g.a / g.omega) / 2.0 + g.h + std::ldexp(1.0, -17) + 0.5;
}
double blin_lsb(const Rig &g, double ae) {
    return (g.omega + 1.0) * ae / 2.0 + 0.5;
}
double bnl_lsb(const Rig &g, double ae) {
    const double bmag = dak1_q20(g) * (std::sqrt(ae) / 16.0 + std::ldexp(1.0, -29)) +
                        g.big_a * std::sqrt(g.alpha) / 512.0 + 0.5;
    return bmag + bvoff_lsb(g);
}

// The same bounds with the roundings the firmware's constants actually carry (|lin_g_raw - omega*h
// *2^16|, |ak1 - A*sqrt(alpha)*2^20|, |voff_raw - voff*2^16|, measured against their exact values)
// in place of their worst cases: a tighter bound for one parameter set.
double blin_actual_lsb(const Rig &g, double ae) {
    return std::fabs(g.k.lin_g - g.lin_g * kTwo16) * ae + 0.5;
}
double bnl_actual_lsb(const Rig &g, double ae) {
    const double dak1 =
        std::fabs(static_cast<double>(g.s.ak1_q20) - g.big_a * std::sqrt(g.alpha) * 1048576.0);
    return dak1 * (std::sqrt(ae) / 16.0 + std::ldexp(1.0, -29)) +
           g.big_a * std::sqrt(g.alpha) / 512.0 + 0.5 +
           std::fabs(static_cast<double>(g.s.p_voff) - g.voff * kTwo16);
}

// f in double, both branches (rad/s).
double f_lin(const Rig &g, double ae) {
    return g.lin_g * ae;
}
double f_nl(const Rig &g, double ae) {
    return std::sqrt(2.0 * g.alpha * g.a * ae) - g.voff;
}

Rig make_rig(const std::string &name, q16_t km, q16_t vsat, q16_t alpha, q16_t omega,
             uint32_t tick_ns = 50000u) {
    Rig g;
    g.name = name;
    ctl_config_default(&g.cfg);
    g.cfg.profile = static_cast<uint32_t>(SERVO_PROFILE_PTOS);
    g.cfg.tick_ns = tick_ns;
    servo_params_t &p = g.cfg.joint[0];
    p.km = km;
    p.vsat = vsat;
    p.alpha = alpha;
    p.omega = omega;
    EXPECT_TRUE(servo_consts_init(&g.k, &p, &g.cfg)) << name;
    servo_reset(&g.s, &g.k, km, 0, 0);
    g.km_raw = km;
    g.vsat_raw = vsat;
    g.alpha_raw = alpha;
    g.omega_raw = omega;
    g.km = q(km);
    g.vsat = q(vsat);
    g.alpha = q(alpha);
    g.omega = q(omega);
    g.a = g.km * g.vsat;
    g.h = std::sqrt(g.alpha / 2.0);
    g.big_a = std::sqrt(2.0 * g.a);
    g.yl = g.a / (g.omega * g.omega);
    g.lin_g = g.omega * g.h;
    g.voff = g.a * g.h / g.omega;
    const double kmax = static_cast<double>(Q16_MAX);
    const double q_num = static_cast<double>(omega) * kTwo16; // om * 2^16
    const double m = static_cast<double>(km) * g.h;           // KM*h*2^16
    const double d = g.km / 2.0 + 0.5;
    const double k2_exact = std::min(q_num / m, kmax);
    const double p_hi = (m - d > 0.0) ? std::min(q_num / (m - d), kmax) : kmax;
    const double p_lo = std::min(q_num / (m + d) - 1.0, kmax);
    g.k2 = k2_exact / kTwo16;
    g.dk2_raw = std::max(p_hi - k2_exact, k2_exact - p_lo) * (1.0 + kSlackRel) + kSlackAbs;
    return g;
}

Rig listing_rig(uint32_t j) {
    ctl_config_t def;
    ctl_config_default(&def);
    const servo_params_t &p = def.joint[j];
    return make_rig("listing joint " + std::to_string(j + 1) + " (alpha 0.9, omega 2000)", p.km,
                    p.vsat, Q16_RATIO(9, 10), 2000 * Q16_ONE);
}

// The constants against their exact values within the single roundings stated above; the per-state
// bounds rest on these.
void check_constants(const Rig &g) {
    SCOPED_TRACE(g.name);
    const double h_exact = std::sqrt(static_cast<double>(g.alpha_raw) * 32768.0);
    EXPECT_LE(std::fabs(g.k.h - h_exact), 0.5);
    EXPECT_LE(std::fabs(g.k.lin_g - g.lin_g * kTwo16), (g.omega + 1.0) / 2.0 + kSlackAbs);
    EXPECT_LE(
        std::fabs(static_cast<double>(g.s.ak1_q20) - g.big_a * std::sqrt(g.alpha) * 1048576.0),
        dak1_q20(g) + kSlackAbs);
    // p_yl = floor(KM*VSAT*2^16 / omega^2) in q16 units, exactly: km*vsat*2^16 / om^2 in raws.
    const u128 num =
        static_cast<u128>(static_cast<uint64_t>(g.km_raw) * static_cast<uint64_t>(g.vsat_raw))
        << 16;
    const u128 den =
        static_cast<u128>(static_cast<uint64_t>(g.omega_raw) * static_cast<uint64_t>(g.omega_raw));
    const u128 yl = num / den;
    const q16_t yl_exact = yl > static_cast<u128>(Q16_MAX) ? Q16_MAX : static_cast<q16_t>(yl);
    EXPECT_EQ(g.s.p_yl, yl_exact);
    if (g.voff * kTwo16 < static_cast<double>(Q16_MAX)) {
        EXPECT_LE(std::fabs(static_cast<double>(g.s.p_voff) - g.voff * kTwo16),
                  bvoff_lsb(g) + kSlackAbs);
    }
    EXPECT_LE(std::fabs(g.s.p_k2 - g.k2 * kTwo16), g.dk2_raw);
}

struct Stats {
    long cases = 0, lin_zone = 0, nl_zone = 0, branch_diff = 0, v_band = 0, v_sat_checked = 0;
    long failures = 0;
    double max_dxd = 0, max_dxd_ratio = 0, max_dv = 0, max_dv_ratio = 0, max_dv_band = 0;
    double max_bxd = 0;
};

// One drive from the state (C, C') toward R = C + E with rd fed forward, against the reference.
void check_state(Rig &g, q16_t c, q16_t e, q16_t cd, q16_t rd, Stats *st) {
    g.s.c = c;
    g.s.cd = cd;
    servo_out_t out{};
    servo_drive_ff(&g.s, &g.k, c + e, rd, &out);
    st->cases++;
    std::string why;
    if (out.e != e) {
        why += " E not exact;";
    }
    const double ae = std::fabs(q(e));
    const bool ref_lin = ae <= g.yl;
    const bool fx_lin = q16_abs_sat(e) <= g.s.p_yl;
    const double f = ref_lin ? f_lin(g, ae) : f_nl(g, ae);
    const double xd = (e < 0 ? -f : f) + q(rd);
    double bxd = fx_lin ? blin_lsb(g, ae) : bnl_lsb(g, ae);
    if (fx_lin != ref_lin) {
        st->branch_diff++;
        bxd += std::fabs(f_lin(g, ae) - f_nl(g, ae)) * kTwo16;
    }
    bxd += kSlackAbs + kSlackRel * std::fabs(xd) * kTwo16;
    (ref_lin ? st->lin_zone : st->nl_zone)++;
    const double dxd = std::fabs(static_cast<double>(out.xd) - xd * kTwo16);
    st->max_dxd = std::max(st->max_dxd, dxd);
    st->max_dxd_ratio = std::max(st->max_dxd_ratio, dxd / bxd);
    st->max_bxd = std::max(st->max_bxd, bxd);
    if (dxd > bxd) {
        why += " X' beyond bound;";
    }
    const double xe_lsb = (xd - q(cd)) * kTwo16;
    const double vlin_lsb = g.k2 * xe_lsb;
    const double vsat_lsb = static_cast<double>(g.vsat_raw);
    const double vref_lsb = std::clamp(vlin_lsb, -vsat_lsb, vsat_lsb);
    const double bv = (g.s.p_k2 / kTwo16) * bxd + (g.dk2_raw / kTwo16) * std::fabs(xe_lsb) + 0.5 +
                      kSlackAbs + kSlackRel * std::fabs(vlin_lsb);
    const double dv = std::fabs(static_cast<double>(out.v) - vref_lsb);
    st->max_dv = std::max(st->max_dv, dv);
    st->max_dv_ratio = std::max(st->max_dv_ratio, dv / bv);
    if (dv > bv) {
        why += " V beyond bound;";
    }
    if (std::fabs(vlin_lsb) < vsat_lsb) {
        st->v_band++;
        st->max_dv_band = std::max(st->max_dv_band, dv);
    }
    if (std::fabs(vlin_lsb) > vsat_lsb + bv) {
        st->v_sat_checked++;
        if (out.v != (vlin_lsb > 0 ? g.vsat_raw : -g.vsat_raw)) {
            why += " V not exactly +-VSAT;";
        }
    }
    if (!why.empty()) {
        if (++st->failures <= 20) {
            ADD_FAILURE() << g.name << ": C_raw " << c << " E_raw " << e << " C'_raw " << cd
                          << " rd_raw " << rd << ":" << why << " X' " << out.xd << " ref "
                          << xd * kTwo16 << " (bound " << bxd << "), V " << out.v << " ref "
                          << vref_lsb << " (bound " << bv << ")";
        }
    }
}

q16_t uniform_raw(std::mt19937_64 &rng, double lo, double hi) {
    std::uniform_real_distribution<double> u(lo, hi);
    return from_double(u(rng));
}
double log_uniform(std::mt19937_64 &rng, double lo, double hi) {
    std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
    return std::exp(u(rng));
}

// 10^5 states per parameter set: E uniform in +-200 rad, log-uniform in magnitude, within 64 LSB
// of the edge yl, or within 1000 LSB of 0; C' uniform in +-2000 rad/s or placed so that V is in
// or near the linear band; rd 0 or uniform in +-100 rad/s.
Stats sweep(Rig &g, std::mt19937_64 &rng, int n) {
    Stats st;
    std::uniform_int_distribution<int> pick(0, 3);
    std::uniform_int_distribution<int> coin(0, 1);
    std::uniform_int_distribution<int32_t> near_edge(-64, 64);
    std::uniform_int_distribution<int32_t> tiny(-1000, 1000);
    std::uniform_real_distribution<double> band(-2.0, 2.0);
    const q16_t emax = 200 * Q16_ONE;
    for (int i = 0; i < n; i++) {
        q16_t e = 0;
        switch (pick(rng)) {
        case 0:
            e = uniform_raw(rng, -200.0, 200.0);
            break;
        case 1:
            e = from_double(log_uniform(rng, 1.0 / kTwo16, 200.0) * (coin(rng) ? 1.0 : -1.0));
            break;
        case 2: {
            const int64_t m =
                std::clamp<int64_t>(static_cast<int64_t>(g.s.p_yl) + near_edge(rng), 0, emax);
            e = static_cast<q16_t>(coin(rng) ? m : -m);
            break;
        }
        default:
            e = tiny(rng);
            break;
        }
        const q16_t rd = coin(rng) ? 0 : uniform_raw(rng, -100.0, 100.0);
        const q16_t c = uniform_raw(rng, -100.0, 100.0);
        q16_t cd = 0;
        if (coin(rng)) {
            cd = uniform_raw(rng, -2000.0, 2000.0);
        } else {
            // Where the double puts V at +-2 VSAT at most: the band and its saturated edge.
            const double ae = std::fabs(q(e));
            const double f = ae <= g.yl ? f_lin(g, ae) : f_nl(g, ae);
            const double xd = (e < 0 ? -f : f) + q(rd);
            cd = from_double(std::clamp(xd + band(rng) * g.vsat / g.k2, -2000.0, 2000.0));
        }
        check_state(g, c, e, cd, rd, &st);
    }
    return st;
}

} // namespace

// 1. servo_drive_ff's X' and V against the double law, within the bounds derived above.
TEST(FwPtosDrive, FixedPointMatchesDoubleWithinDerivedBounds) {
    std::printf("[ seed     ] %#" PRIx64 "\n", kSeed);
    std::mt19937_64 rng(kSeed);
    std::vector<Rig> rigs;
    for (uint32_t j = 0; j < 3; j++) {
        rigs.push_back(listing_rig(j));
    }
    const q16_t kmax = 1000 * Q16_ONE, vmax = 200 * Q16_ONE, amin = Q16_ONE / 64;
    const q16_t omax = 20000 * Q16_ONE;
    rigs.push_back(make_rig("largest a, alpha 1, omega 20000", kmax, vmax, Q16_ONE, omax));
    rigs.push_back(
        make_rig("largest a, alpha 1/64, omega 1 (all linear)", kmax, vmax, amin, Q16_ONE));
    rigs.push_back(make_rig("largest a, omega 31.6 (yl = 200 rad)", kmax, vmax, Q16_ONE / 2,
                            from_double(std::sqrt(200000.0 / 200.0))));
    rigs.push_back(
        make_rig("KM = VSAT = 1 LSB, omega 20000 (yl = 0, K2' saturated)", 1, 1, Q16_ONE, omax));
    rigs.push_back(make_rig("KM = 1 LSB, alpha 1/64, omega 1", 1, vmax, amin, Q16_ONE));
    rigs.push_back(
        make_rig("KM 1000, VSAT 1 LSB, omega 1000", kmax, 1, Q16_ONE / 2, 1000 * Q16_ONE));
    rigs.push_back(make_rig("KM 0.01, VSAT 1, alpha 1/64, omega 2000", from_double(0.01), Q16_ONE,
                            amin, 2000 * Q16_ONE));
    std::uniform_int_distribution<int32_t> alpha_d(amin, Q16_ONE);
    std::uniform_int_distribution<int> coin(0, 1);
    for (int i = 0; i < 40; i++) {
        // KM, VSAT and omega log-uniform over their ranges on even draws, uniform on odd ones.
        const bool lg = coin(rng) != 0;
        const q16_t km = std::max<q16_t>(
            1, from_double(lg ? log_uniform(rng, 1.0 / kTwo16, 1000.0)
                              : std::uniform_real_distribution<double>(0.0, 1000.0)(rng)));
        const q16_t vs = std::max<q16_t>(
            1, from_double(lg ? log_uniform(rng, 1.0 / kTwo16, 200.0)
                              : std::uniform_real_distribution<double>(0.0, 200.0)(rng)));
        const q16_t om =
            from_double(lg ? log_uniform(rng, 1.0, 20000.0)
                           : std::uniform_real_distribution<double>(1.0, 20000.0)(rng));
        rigs.push_back(make_rig("random " + std::to_string(i), std::min(km, kmax),
                                std::min(vs, vmax), alpha_d(rng), std::clamp(om, Q16_ONE, omax)));
    }
    Stats all;
    long k2_sat = 0;
    for (Rig &g : rigs) {
        check_constants(g);
        k2_sat += g.s.p_k2 == Q16_MAX;
        const Stats st = sweep(g, rng, 100000);
        std::printf("[ stats    ] %-58s yl %9.3g rad: max |dX'| %8.2f LSB (%.3f of bound, bound "
                    "<= %.0f), max |dV| %8.1f LSB (%.3f of bound), %ld in band, %ld branch diff\n",
                    g.name.c_str(), g.yl, st.max_dxd, st.max_dxd_ratio, st.max_bxd, st.max_dv,
                    st.max_dv_ratio, st.v_band, st.branch_diff);
        all.cases += st.cases;
        all.lin_zone += st.lin_zone;
        all.nl_zone += st.nl_zone;
        all.branch_diff += st.branch_diff;
        all.v_band += st.v_band;
        all.v_sat_checked += st.v_sat_checked;
        all.failures += st.failures;
        all.max_dxd_ratio = std::max(all.max_dxd_ratio, st.max_dxd_ratio);
        all.max_dv_ratio = std::max(all.max_dv_ratio, st.max_dv_ratio);
    }
    std::printf("[ stats    ] all: %ld states (%ld linear zone, %ld nonlinear, %ld branch "
                "differences), %ld with V in the band, %ld checked exactly +-VSAT; %ld sets with "
                "K2' saturated; max |dX'|/bound %.3f, max |dV|/bound %.3f\n",
                all.cases, all.lin_zone, all.nl_zone, all.branch_diff, all.v_band,
                all.v_sat_checked, k2_sat, all.max_dxd_ratio, all.max_dv_ratio);
    EXPECT_EQ(all.failures, 0);
    // The sweep reached both zones, the band, and the saturated side.
    EXPECT_GT(all.lin_zone, 100000);
    EXPECT_GT(all.nl_zone, 100000);
    EXPECT_GT(all.v_band, 100000);
    EXPECT_GT(all.v_sat_checked, 100000);
}

// 2. f is continuous at the linear-zone edge: for the listing's joints, X' one LSB of E either side
// of p_yl, and both branches at the same E (the nonlinear one forced by lowering p_yl in a copy).
TEST(FwPtosDrive, ContinuousAtTheLinearZoneEdgeForTheListingJoints) {
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    cfg.profile = static_cast<uint32_t>(SERVO_PROFILE_PTOS);
    for (uint32_t j = 0; j < 3; j++) {
        cfg.joint[j].alpha = Q16_RATIO(9, 10);
        cfg.joint[j].omega = 2000 * Q16_ONE;
    }
    ctl_t c{};
    const q16_t zero[CTL_MAX_JOINTS] = {0, 0, 0};
    ASSERT_EQ(ctl_init(&c, &cfg, zero), CTL_OK);
    for (uint32_t j = 0; j < 3; j++) {
        const Rig g = listing_rig(j);
        SCOPED_TRACE(g.name);
        const servo_t s0 = c.servo[j];
        ASSERT_EQ(s0.p_yl, g.s.p_yl);
        // X' for E_raw = ae from rest, rd = 0, with the edge at yl_raw.
        auto xd_at = [&](q16_t ae, q16_t yl_raw) {
            servo_t s = s0;
            s.p_yl = yl_raw;
            s.cd = 0;
            servo_out_t out{};
            servo_drive_ff(&s, &c.k[j], s.c + ae, 0, &out);
            return static_cast<double>(out.xd);
        };
        const q16_t y = s0.p_yl;
        const double ay = q(y), ay1 = q(y + 1);
        // (a) The jump across the edge, less the linear zone's own slope (lin_g_raw per LSB of E,
        //     in LSB of X'): both values carry their bound, the real f rises by between
        //     f_nl(y+1) - f_lin(y) and omega*h (concave beyond yl), and lin_g_raw/2^16 differs
        //     from omega*h by (omega + 1)/2^17.
        const double jump = xd_at(y + 1, y) - xd_at(y, y) - c.k[j].lin_g / kTwo16;
        const double rise = (f_nl(g, ay1) - f_lin(g, ay)) * kTwo16;
        const double curv = (g.lin_g - rise) + (g.omega + 1.0) / 131072.0;
        const double bound_jump = blin_lsb(g, ay) + bnl_lsb(g, ay1) + curv;
        const double tight_jump = blin_actual_lsb(g, ay) + bnl_actual_lsb(g, ay1) + curv;
        // (b) Both branches at E = y: the real ones differ by voff*(1 - sqrt(y/yl))^2 < 1e-3 LSB.
        const double both = xd_at(y, y) - xd_at(y, y - 1);
        const double gap = (f_lin(g, ay) - f_nl(g, ay)) * kTwo16;
        const double bound_both = blin_lsb(g, ay) + bnl_lsb(g, ay) + gap;
        const double tight_both = blin_actual_lsb(g, ay) + bnl_actual_lsb(g, ay) + gap;
        std::printf("[ edge     ] %s: yl_raw %d (%.6f rad), X' there %.0f LSB, slope %.1f "
                    "LSB/LSB; jump less slope %+.2f LSB (bound %.2f, with the actual constants "
                    "%.2f), linear - nonlinear at yl %+.2f LSB (bound %.2f, actual constants "
                    "%.2f)\n",
                    g.name.c_str(), y, ay, xd_at(y, y), c.k[j].lin_g / kTwo16, jump, bound_jump,
                    tight_jump, both, bound_both, tight_both);
        EXPECT_LE(std::fabs(jump), tight_jump);
        EXPECT_LE(std::fabs(both), tight_both);
        EXPECT_LE(tight_jump, bound_jump);
        EXPECT_LE(tight_both, bound_both);
        // "A few LSB": at E = yl the a-priori bound is about (a/omega)*(1 + 1/omega) (h's half
        // LSB, in lin_g*yl and in voff) + A*sqrt(yl)/2 (K1's half LSB) + 1.5 + h + A/512 (the
        // roundings): 10.2 / 14.1 / 13.2 LSB for the listing's joints 1 / 2 / 3, while X' there is
        // ~2e5 LSB and one LSB of E moves it by omega*h = 1342 LSB.
        EXPECT_LE(bound_jump, 16.0);
        EXPECT_LE(bound_both, 16.0);
        // No step in the slope anywhere near the edge: every successive difference within the
        // bound of the real one.
        for (q16_t ae = std::max(0, y - 16); ae < y + 16; ae++) {
            const double d = xd_at(ae + 1, y) - xd_at(ae, y);
            const double fa = ae <= y ? f_lin(g, q(ae)) : f_nl(g, q(ae));
            const double fb = ae + 1 <= y ? f_lin(g, q(ae + 1)) : f_nl(g, q(ae + 1));
            const double b = (ae <= y ? blin_lsb(g, q(ae)) : bnl_lsb(g, q(ae))) +
                             (ae + 1 <= y ? blin_lsb(g, q(ae + 1)) : bnl_lsb(g, q(ae + 1)));
            EXPECT_LE(std::fabs(d - (fb - fa) * kTwo16), b) << "E_raw " << ae;
        }
    }
}

namespace {

ctl_status_t init_ptos(ctl_t *c, uint32_t profile, q16_t alpha, q16_t omega, uint32_t joint = 1) {
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    cfg.profile = profile;
    cfg.joint[joint].alpha = alpha;
    cfg.joint[joint].omega = omega;
    const q16_t zero[CTL_MAX_JOINTS] = {0, 0, 0};
    return ctl_init(c, &cfg, zero);
}

} // namespace

// 3. The parameter ranges of config.h, checked by ctl_init for the PTOS profile only.
TEST(FwPtosConfig, RangesAreCheckedOnlyForPtosAndUnknownProfilesAreRefused) {
    const uint32_t thesis = SERVO_PROFILE_THESIS, ptos = SERVO_PROFILE_PTOS;
    const q16_t a_ok = Q16_RATIO(9, 10), o_ok = 2000 * Q16_ONE;
    struct Case {
        const char *what;
        q16_t alpha, omega;
    };
    const Case bad[] = {
        {"alpha 1/64 - 1 LSB", Q16_ONE / 64 - 1, o_ok},
        {"alpha 0", 0, o_ok},
        {"alpha 1 + 1 LSB", Q16_ONE + 1, o_ok},
        {"alpha negative", -Q16_ONE, o_ok},
        {"omega 1 - 1 LSB", a_ok, Q16_ONE - 1},
        {"omega 0", a_ok, 0},
        {"omega 20000 + 1 LSB", a_ok, 20000 * Q16_ONE + 1},
        {"omega negative", a_ok, -2000 * Q16_ONE},
    };
    ctl_t c{};
    for (const Case &b : bad) {
        for (uint32_t j = 0; j < 3; j++) { // every joint is checked
            EXPECT_EQ(init_ptos(&c, ptos, b.alpha, b.omega, j), CTL_ERR_GAIN) << b.what << j;
            EXPECT_EQ(c.seq.state, SEQ_FAULT);
            EXPECT_EQ(c.seq.fault, SEQ_FAULT_BAD_CONFIG);
            // The thesis profile ignores alpha and omega.
            EXPECT_EQ(init_ptos(&c, thesis, b.alpha, b.omega, j), CTL_OK) << b.what << j;
        }
    }
    const Case edge[] = {{"alpha 1/64", Q16_ONE / 64, o_ok},
                         {"alpha 1", Q16_ONE, o_ok},
                         {"omega 1", a_ok, Q16_ONE},
                         {"omega 20000", a_ok, 20000 * Q16_ONE},
                         {"alpha 1/64, omega 20000", Q16_ONE / 64, 20000 * Q16_ONE},
                         {"alpha 1, omega 1", Q16_ONE, Q16_ONE}};
    for (const Case &e : edge) {
        EXPECT_EQ(init_ptos(&c, ptos, e.alpha, e.omega), CTL_OK) << e.what;
    }
    // An unknown profile, with parameters valid for both.
    EXPECT_EQ(init_ptos(&c, 2u, a_ok, o_ok), CTL_ERR_GAIN);
    EXPECT_EQ(init_ptos(&c, UINT32_MAX, a_ok, o_ok), CTL_ERR_GAIN);
    // PTOS resynchronises every T and never decides the saturation without X'; the thesis
    // profile with the listing's gains does (sat_fast) and follows resync_always (0).
    ASSERT_EQ(init_ptos(&c, thesis, a_ok, o_ok), CTL_OK);
    for (uint32_t j = 0; j < 3; j++) {
        EXPECT_FALSE(c.k[j].resync_always);
        EXPECT_TRUE(c.k[j].sat_fast);
        EXPECT_EQ(c.servo[j].p_yl, 0);
        EXPECT_EQ(c.servo[j].p_k2, 0);
    }
    ASSERT_EQ(init_ptos(&c, ptos, a_ok, o_ok), CTL_OK);
    for (uint32_t j = 0; j < 3; j++) {
        EXPECT_TRUE(c.k[j].resync_always);
        EXPECT_FALSE(c.k[j].sat_fast);
        EXPECT_EQ(servo_sat_side(&c.servo[j], &c.k[j], Q16_ONE), 0);
        EXPECT_GT(c.servo[j].p_yl, 0);
        EXPECT_GT(c.servo[j].p_k2, 0);
    }
}

// 4. servo_set_km recomputes the KM-dependent PTOS constants: doubling KM doubles yl and voff and
// halves K2', within the roundings (yl: floor(2x) - 2*floor(x) in {0, 1}; voff: the floor of
// a/omega gains at most 1 LSB, times h <= 0.71, and three roundings of 1/2: |dv| < 2.21, so <= 2;
// K2': the divisor round(2*KM*h) is 2*round(KM*h) within 1, so |p_k2(2KM) - p_k2(KM)/2| <
// 1 + Q/(2m(2m - 1)) with Q = om*2^16, m = round(KM*h*2^16)).
TEST(FwPtosKm, SetKmRecomputesTheLinearZoneAndTheGain) {
    std::mt19937_64 rng(kSeed + 4);
    std::printf("[ seed     ] %#" PRIx64 "\n", kSeed + 4);
    std::vector<q16_t> kms;
    ctl_config_t def;
    ctl_config_default(&def);
    for (uint32_t j = 0; j < 3; j++) {
        kms.push_back(def.joint[j].km);
    }
    std::uniform_int_distribution<q16_t> km_d(Q16_ONE, 500 * Q16_ONE);
    for (int i = 0; i < 200; i++) {
        kms.push_back(km_d(rng));
    }
    const q16_t omegas[] = {Q16_ONE, 2000 * Q16_ONE, 20000 * Q16_ONE};
    const q16_t alphas[] = {Q16_ONE / 64, Q16_RATIO(9, 10), Q16_ONE};
    for (const q16_t om : omegas) {
        for (const q16_t al : alphas) {
            for (const q16_t km : kms) {
                Rig g = make_rig("KM " + std::to_string(q(km)), km, def.joint[0].vsat, al, om);
                SCOPED_TRACE(g.name + ", alpha " + std::to_string(q(al)) + ", omega " +
                             std::to_string(q(om)));
                const servo_t s1 = g.s;
                // The scheduled KM keeps position and velocity and recomputes every constant as
                // a fresh reset with that KM would.
                g.s.c = Q16_ONE;
                g.s.cd = -Q16_ONE;
                servo_set_km(&g.s, &g.k, 2 * km);
                servo_t fresh{};
                servo_reset(&fresh, &g.k, 2 * km, 0, 0);
                EXPECT_EQ(g.s.c, Q16_ONE);
                EXPECT_EQ(g.s.cd, -Q16_ONE);
                EXPECT_EQ(g.s.km, 2 * km);
                EXPECT_EQ(g.s.ak1_q20, fresh.ak1_q20);
                EXPECT_EQ(g.s.p_yl, fresh.p_yl);
                EXPECT_EQ(g.s.p_voff, fresh.p_voff);
                EXPECT_EQ(g.s.p_k2, fresh.p_k2);
                check_constants(make_rig(g.name + " x2", 2 * km, def.joint[0].vsat, al, om));
                if (s1.p_yl < Q16_MAX / 2) {
                    const int64_t dyl = int64_t{g.s.p_yl} - 2 * int64_t{s1.p_yl};
                    EXPECT_TRUE(dyl == 0 || dyl == 1) << dyl;
                }
                if (s1.p_voff < Q16_MAX / 2) {
                    EXPECT_LE(std::abs(int64_t{g.s.p_voff} - 2 * int64_t{s1.p_voff}), 2);
                }
                if (s1.p_k2 < Q16_MAX) {
                    const double m = std::round(km * g.h); // round(KM*h*2^16), as the firmware
                    const double qn = static_cast<double>(om) * kTwo16;
                    EXPECT_LE(std::fabs(g.s.p_k2 - s1.p_k2 / 2.0), 1.0 + qn / (2 * m * (2 * m - 1)))
                        << s1.p_k2 << " -> " << g.s.p_k2;
                }
            }
        }
    }
}

// ... and a KM scheduled with a waypoint (ctl_push_waypoint_km) reaches the PTOS constants in the
// tick the waypoint becomes active.
TEST(FwPtosKm, ScheduledKmReachesThePtosConstants) {
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    cfg.profile = static_cast<uint32_t>(SERVO_PROFILE_PTOS);
    ctl_t c{};
    const q16_t zero[CTL_MAX_JOINTS] = {0, 0, 0};
    ASSERT_EQ(ctl_init(&c, &cfg, zero), CTL_OK);
    const q16_t wp[CTL_MAX_JOINTS] = {Q16_ONE, Q16_ONE, Q16_ONE};
    const q16_t km[CTL_MAX_JOINTS] = {2 * cfg.joint[0].km, cfg.joint[1].km / 2, 0};
    ASSERT_EQ(ctl_push_waypoint_km(&c, wp, km), SEQ_OK);
    const servo_t before2 = c.servo[2];
    ctl_start(&c);
    ctl_input_t in{};
    ctl_output_t out{};
    ctl_tick(&c, &in, &out);
    for (uint32_t j = 0; j < 2; j++) {
        servo_t fresh{};
        servo_reset(&fresh, &c.k[j], km[j], 0, 0);
        EXPECT_EQ(c.servo[j].km, km[j]);
        EXPECT_EQ(c.servo[j].p_yl, fresh.p_yl) << j;
        EXPECT_EQ(c.servo[j].p_voff, fresh.p_voff) << j;
        EXPECT_EQ(c.servo[j].p_k2, fresh.p_k2) << j;
    }
    EXPECT_EQ(c.servo[2].p_yl, before2.p_yl); // KM 0: kept
    EXPECT_EQ(c.servo[2].p_k2, before2.p_k2);
}

namespace {

// The plant the model assumes, exactly: C'' = KM*V with V held over the tick, in double.
struct DoubleIntegrator {
    double km = 0, x = 0, w = 0;
    void advance(double v, double dt) {
        const double acc = km * v;
        x += w * dt + 0.5 * acc * dt * dt;
        w += acc * dt;
    }
};

struct StepRun {
    double settle_s = -1;  // first time after which |x - target| <= VALMIN to the end of the run
    double overshoot = 0;  // travel past the target, rad
    double err_end = 0;    // |x - target| at the end, rad
    q16_t v_end = 0;       // the drive on the last tick, raw
    int flips_last = 0;    // drive sign changes through +-1.5 V over the last 20 ms
    int flips_any = 0;     // the same through 0 (no band), for the report
    double max_v_last = 0; // max |V| over the last 20 ms, V
    uint32_t state = 0;
};

constexpr uint32_t kRunTicks = 8000; // 0.4 s at 50 us
constexpr uint32_t kLastTicks = 400; // 20 ms

// One joint (the listing's joint `joint`, PTOS alpha 0.9, omega 2000), position method, STEP, one
// waypoint at `step` from 0; the model KM is the plant's times num/den (raw, so 1/2 truncates).
StepRun run_step(uint32_t joint, double step, int num, int den) {
    ctl_config_t def;
    ctl_config_default(&def);
    ctl_config_t cfg = def;
    cfg.profile = static_cast<uint32_t>(SERVO_PROFILE_PTOS);
    cfg.num_joints = 1;
    cfg.joint[0] = def.joint[joint];
    cfg.joint[0].alpha = Q16_RATIO(9, 10);
    cfg.joint[0].omega = 2000 * Q16_ONE;
    const q16_t km_plant = def.joint[joint].km;
    cfg.joint[0].km = km_plant * num / den;
    ctl_t c{};
    const q16_t zero[CTL_MAX_JOINTS] = {0, 0, 0};
    StepRun r;
    EXPECT_EQ(ctl_init(&c, &cfg, zero), CTL_OK);
    const q16_t wp[CTL_MAX_JOINTS] = {from_double(step), 0, 0};
    const double target = q(wp[0]);
    const double valmin = q(cfg.valmin);
    const double dt = cfg.tick_ns * 1e-9;
    EXPECT_EQ(ctl_push_waypoint(&c, wp), SEQ_OK);
    ctl_end_of_path(&c);
    ctl_start(&c);
    DoubleIntegrator p;
    p.km = q(km_plant);
    const double dir = step >= 0 ? 1.0 : -1.0;
    uint32_t last_out = 0; // ticks completed when |x - target| was last > VALMIN
    int side = 0, last_sign = 0;
    for (uint32_t t = 0; t < kRunTicks; t++) {
        ctl_input_t in{};
        in.pos[0] = from_double(p.x);
        in.vel[0] = from_double(p.w);
        ctl_output_t out{};
        ctl_tick(&c, &in, &out);
        const double v = q(out.volt[0]);
        p.advance(v, dt);
        if (std::fabs(p.x - target) > valmin) {
            last_out = t + 1;
        }
        r.overshoot = std::max(r.overshoot, dir * (p.x - target));
        if (t >= kRunTicks - kLastTicks) {
            r.max_v_last = std::max(r.max_v_last, std::fabs(v));
            const int now = v > 1.5 ? 1 : (v < -1.5 ? -1 : 0);
            if (now != 0 && side != 0 && now != side) {
                r.flips_last++;
            }
            if (now != 0) {
                side = now;
            }
            const int sg = (out.volt[0] > 0) - (out.volt[0] < 0);
            if (sg != 0 && last_sign != 0 && sg != last_sign) {
                r.flips_any++;
            }
            if (sg != 0) {
                last_sign = sg;
            }
        }
        r.v_end = out.volt[0];
        r.state = out.state;
    }
    r.settle_s = last_out * dt;
    r.err_end = std::fabs(p.x - target);
    return r;
}

} // namespace

// 5. GIVEN the plant the model assumes (C'' = KM*V exactly, measured to the nearest q16)
//    WHEN the PTOS servo steps one joint by 0.01 .. 2 rad (either way)
//    THEN it settles within VALMIN with overshoot <= VALMIN, the drive ends at 0 V and does not
//    chatter; with the model KM at half or twice the plant's it still settles without a limit
//    cycle.
TEST(FwPtosClosedLoop, StepsSettleOnADoubleIntegrator) {
    const double steps[] = {0.01, 0.1, 1.0, 2.0};
    struct Scale {
        int num, den;
    };
    const Scale scales[] = {{1, 1}, {1, 2}, {2, 1}};
    ctl_config_t def;
    ctl_config_default(&def);
    const double valmin = q(def.valmin);
    for (const Scale &sc : scales) {
        const double scale = static_cast<double>(sc.num) / sc.den;
        const bool nominal = sc.num == sc.den;
        for (uint32_t j = 0; j < 3; j++) {
            for (const double s0 : steps) {
                for (const double step : {s0, -s0}) {
                    const StepRun r = run_step(j, step, sc.num, sc.den);
                    std::printf("[ step     ] joint %u KM %.2f, model KM x%.1f, step %+5.2f rad: "
                                "settled %7.2f ms, overshoot %.2e rad, end |err| %.1e rad, end V "
                                "%d LSB, last 20 ms: max |V| %.4f V, %d flips (%d through 0 V)\n",
                                j + 1, q(def.joint[j].km), scale, step, r.settle_s * 1e3,
                                r.overshoot, r.err_end, r.v_end, r.max_v_last, r.flips_last,
                                r.flips_any);
                    SCOPED_TRACE("joint " + std::to_string(j + 1) + " step " +
                                 std::to_string(step) + " model KM x" + std::to_string(scale));
                    EXPECT_LE(r.settle_s, (kRunTicks - kLastTicks) * 50e-6);
                    EXPECT_LE(r.err_end, valmin);
                    EXPECT_EQ(r.flips_last, 0);
                    EXPECT_EQ(r.state, static_cast<uint32_t>(SEQ_DONE));
                    if (nominal) {
                        EXPECT_LE(r.overshoot, valmin);
                        EXPECT_EQ(r.v_end, 0);
                        EXPECT_EQ(r.max_v_last, 0.0); // at rest: exactly 0 V for 20 ms
                    }
                }
            }
        }
    }
}

namespace {

// Runs three joints through two RAMP waypoints (TV = 100 ticks) on double integrators and checks
// seq's ramp[j].vel on every tick: delta/(TV*tick) within 1 LSB (the division truncates) for the
// TV ticks each ramp moves, 0 otherwise; always 0 when `ptos` is false.
void check_ramp_feed(bool ptos, uint32_t tick_ns) {
    SCOPED_TRACE(std::string(ptos ? "PTOS" : "thesis") + ", tick " + std::to_string(tick_ns) +
                 " ns");
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    cfg.profile = ptos ? static_cast<uint32_t>(SERVO_PROFILE_PTOS)
                       : static_cast<uint32_t>(SERVO_PROFILE_THESIS);
    cfg.excitation = static_cast<uint32_t>(SEQ_EXC_RAMP);
    cfg.tv_ticks = 100u;
    cfg.tick_ns = tick_ns;
    ctl_t c{};
    const q16_t zero[CTL_MAX_JOINTS] = {0, 0, 0};
    ASSERT_EQ(ctl_init(&c, &cfg, zero), CTL_OK);
    // Deltas of either sign, one below TV LSB (66 LSB over 100 ticks: most ticks add nothing).
    const q16_t wp[2][CTL_MAX_JOINTS] = {{Q16_ONE, from_double(-0.37), 66},
                                         {from_double(-0.25), from_double(0.5), -Q16_ONE}};
    ASSERT_EQ(ctl_push_waypoint(&c, wp[0]), SEQ_OK);
    ASSERT_EQ(ctl_push_waypoint(&c, wp[1]), SEQ_OK);
    ctl_end_of_path(&c);
    ctl_start(&c);
    DoubleIntegrator p[CTL_MAX_JOINTS];
    for (uint32_t j = 0; j < 3; j++) {
        p[j].km = q(cfg.joint[j].km);
    }
    const double dt = tick_ns * 1e-9;
    q16_t from[CTL_MAX_JOINTS] = {0, 0, 0};
    double rate[CTL_MAX_JOINTS] = {0, 0, 0}; // expected delta/(TV*tick), q16 raw (LSB of rad/s)
    uint32_t started = 0, active = SEQ_NONE, moving_ticks = 0, seen = 0;
    for (uint32_t t = 0; t < 20000u && c.seq.state != SEQ_DONE; t++) {
        ctl_input_t in{};
        for (uint32_t j = 0; j < 3; j++) {
            in.pos[j] = from_double(p[j].x);
            in.vel[j] = from_double(p[j].w);
        }
        ctl_output_t out{};
        ctl_tick(&c, &in, &out);
        if (out.wp_index != active) { // a waypoint became active this tick (its ramp's first)
            active = out.wp_index;
            started = t;
            seen++;
            for (uint32_t j = 0; j < 3; j++) {
                const q16_t to = wp[active][j];
                rate[j] = static_cast<double>(to - from[j]) * 1e9 / (100.0 * tick_ns);
                from[j] = to;
            }
        }
        const bool moving = active != SEQ_NONE && t - started < 100u;
        moving_ticks += moving;
        for (uint32_t j = 0; j < 3; j++) {
            const double want = (ptos && moving) ? rate[j] : 0.0;
            EXPECT_LE(std::fabs(c.seq.ramp[j].vel - want), ptos && moving ? 1.0 : 0.0)
                << "tick " << t << " joint " << j << " (waypoint " << active << ")";
        }
        for (uint32_t j = 0; j < 3; j++) {
            p[j].advance(q(out.volt[j]), dt);
        }
    }
    EXPECT_EQ(c.seq.state, SEQ_DONE);
    EXPECT_EQ(seen, 2u);
    EXPECT_EQ(moving_ticks, 200u);
    for (uint32_t j = 0; j < 3; j++) {
        EXPECT_EQ(c.seq.ramp[j].vel, 0);
    }
}

} // namespace

// 6. With PTOS the RAMP reference's velocity is fed forward: seq's ramp[].vel is delta/(TV*tick)
// while the ramp moves and 0 after; the thesis profile never sets it.
TEST(FwPtosRamp, RampRateIsFedOnlyWhileTheRampMovesAndOnlyForPtos) {
    check_ramp_feed(true, 50000u);  // rate_raw = delta_raw * 200: exact
    check_ramp_feed(true, 33333u);  // delta_raw * 300.003: truncated
    check_ramp_feed(false, 50000u); // thesis: 0 throughout
}
