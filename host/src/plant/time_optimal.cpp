// Minimum-time rest-to-rest move of a DC motor joint: bang-bang with two switches, Newton on the
// closed-form final state (method in time_optimal.hpp).
// SPDX-License-Identifier: MIT
#include "pfr/plant/time_optimal.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace pfr::plant {
namespace {

using Vec3 = Eigen::Vector3d;
using Tau = std::array<double, 3>; // interval lengths t1, t2 - t1, T - t2, s

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

// phi1(z) = (e^z - 1)/z, phi2(z) = (e^z - 1 - z)/z^2; the series where the difference cancels.
double phi1(double z) {
    return z == 0.0 ? 1.0 : std::expm1(z) / z;
}
double phi2(double z) {
    if (std::fabs(z) < 0.5) {
        // sum z^k/(k+2)!; 20 terms leave < 0.5^20/22! of the sum.
        double term = 0.5, sum = 0.5;
        for (int k = 1; k < 20; ++k) {
            term *= z / (k + 2);
            sum += term;
        }
        return sum;
    }
    return (std::expm1(z) - z) / (z * z);
}

// The motor in deviation coordinates (from the rest that holds TL): x = (theta, w, i - i_r),
// x' = A x + b u. The poles are 0 and the roots p1 <= p2 <= 0 of the quadratic, 1/s.
struct Plant {
    double kt_lj = 0.0; // Kt/(L J)
    double bm_lj = 0.0; // Bm/(L J)
    double inv_l = 0.0; // 1/L
    double p1 = 0.0, p2 = 0.0;
};

// Unit-voltage step response from rest after tau s (f) and its time derivative (g, the impulse
// response). Theta(s) = Kt/(L J s^2 (s-p1)(s-p2)) and so on: each transfer function's inverse
// Laplace transform is a divided difference [x1, ..., xk] of exp(x tau) over its poles. For
// |p1| tau >= 1 they are built from phi-functions with divisions by p1 only (each loses at most
// a factor ~3 to cancellation there); below, where those divisions would cancel, from the series
// [p1, p2, 0, ..] = tau^(k-1) sum_m h_m(p1 tau, p2 tau) / (m + k - 1)!, h_m the complete
// homogeneous polynomial (|p tau| < 1: 30 terms leave < 31/31!). Neither needs p2 != 0 or
// p2 != p1.
struct Response {
    Vec3 f, g;
};
Response step_response(const Plant &p, double tau) {
    const double z1 = p.p1 * tau, z2 = p.p2 * tau;
    const double e_p2_0 = tau * phi1(z2);                                  // [p2, 0]
    const double e_p1_p2 = std::exp(z2) * tau * phi1((p.p1 - p.p2) * tau); // [p1, p2]
    double e_p1_p2_0 = 0.0, e_p1_p2_0_0 = 0.0; // [p1, p2, 0], [.., 0, 0]
    if (std::fabs(z1) >= 1.0) {
        const double e_p2_0_0 = tau * tau * phi2(z2); // [p2, 0, 0]
        e_p1_p2_0 = (e_p1_p2 - e_p2_0) / p.p1;
        e_p1_p2_0_0 = (e_p1_p2_0 - e_p2_0_0) / p.p1;
    } else {
        double h = 1.0, z2m = 1.0, f3 = 0.5, f4 = 1.0 / 6.0; // h_0, z2^0, 1/2!, 1/3!
        double s3 = 0.0, s4 = 0.0;
        for (int k = 0; k < 30; ++k) {
            s3 += h * f3;
            s4 += h * f4;
            z2m *= z2;
            h = z1 * h + z2m; // h_{k+1}(z1, z2)
            f3 /= k + 3;
            f4 /= k + 4;
        }
        e_p1_p2_0 = tau * tau * s3;
        e_p1_p2_0_0 = tau * tau * tau * s4;
    }
    Response r;
    r.f << p.kt_lj * e_p1_p2_0_0, p.kt_lj * e_p1_p2_0, p.inv_l * e_p1_p2 + p.bm_lj * e_p1_p2_0;
    // d/dtau [p1, p2] = L^-1 s/((s-p1)(s-p2)) = exp(p1 tau) + p2 [p1, p2].
    r.g << p.kt_lj * e_p1_p2_0, p.kt_lj * e_p1_p2,
        p.inv_l * (std::exp(z1) + p.p2 * e_p1_p2) + p.bm_lj * e_p1_p2;
    return r;
}

// The control in deviation volts (V): u_on on intervals 0 and 2, u_off on interval 1.
struct Control {
    double u_on = 0.0;  // s VSAT - V_r
    double u_off = 0.0; // -s VSAT - V_r
};

// State (and its derivative) `sigma` s into interval k of the sequence `tau`, by superposition
// of the steps switched on at the start of each interval so far. Arguments are sums of interval
// lengths, never differences of switch times, so a short last interval keeps its precision.
Response state_at(const Plant &p, const Control &c, const Tau &tau, int k, double sigma) {
    const double jump = c.u_off - c.u_on;
    Response r;
    if (k == 0) {
        const Response a = step_response(p, sigma);
        r.f = c.u_on * a.f;
        r.g = c.u_on * a.g;
    } else if (k == 1) {
        const Response a = step_response(p, tau[0] + sigma);
        const Response b = step_response(p, sigma);
        r.f = c.u_on * a.f + jump * b.f;
        r.g = c.u_on * a.g + jump * b.g;
    } else {
        const Response a = step_response(p, tau[0] + tau[1] + sigma);
        const Response b = step_response(p, tau[1] + sigma);
        const Response d = step_response(p, sigma);
        r.f = c.u_on * a.f + jump * b.f - jump * d.f;
        r.g = c.u_on * a.g + jump * b.g - jump * d.g;
    }
    return r;
}

// Final state x(T) and its Jacobian with respect to the three interval lengths.
void final_state(const Plant &p, const Control &c, const Tau &tau, Vec3 &x, Eigen::Matrix3d &jac) {
    const double jump = c.u_off - c.u_on;
    const Response a = step_response(p, tau[0] + tau[1] + tau[2]);
    const Response b = step_response(p, tau[1] + tau[2]);
    const Response d = step_response(p, tau[2]);
    x = c.u_on * a.f + jump * b.f - jump * d.f;
    jac.col(0) = c.u_on * a.g;
    jac.col(1) = c.u_on * a.g + jump * b.g;
    jac.col(2) = c.u_on * a.g + jump * b.g - jump * d.g;
}

struct Solve {
    Tau tau{};
    Vec3 residual = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    int iterations = 0;
    double scaled_norm = std::numeric_limits<double>::infinity();
};

// Damped Newton from `guess` on x(T) = (d, 0, 0). Residuals are scaled by `scale` (rad, rad/s,
// A) and the unknowns by the guessed T, so the line search and the solve see O(1) numbers.
Solve newton(const Plant &p, const Control &c, double d, const Vec3 &scale, Tau tau) {
    const Vec3 target(d, 0.0, 0.0);
    const double ts = tau[0] + tau[1] + tau[2];
    Vec3 x;
    Eigen::Matrix3d jac;
    final_state(p, c, tau, x, jac);
    Solve s;
    s.tau = tau;
    s.residual = x - target;
    s.scaled_norm = s.residual.cwiseQuotient(scale).lpNorm<Eigen::Infinity>();
    for (int it = 0; it < 100 && std::isfinite(s.scaled_norm) && s.scaled_norm > 1e-15; ++it) {
        const Eigen::Matrix3d jhat = scale.cwiseInverse().asDiagonal() * jac * ts;
        const Vec3 step = -ts * jhat.fullPivLu().solve(s.residual.cwiseQuotient(scale));
        if (!step.allFinite()) {
            break;
        }
        // Fraction to the boundary: no interval shrinks by more than 99 % in one step.
        double alpha = 1.0;
        for (int k = 0; k < 3; ++k) {
            if (step(k) < 0.0) {
                alpha = std::min(alpha, 0.99 * tau[static_cast<size_t>(k)] / -step(k));
            }
        }
        bool accepted = false;
        for (int half = 0; half < 60 && alpha > 0.0; ++half, alpha *= 0.5) {
            Tau trial;
            for (size_t k = 0; k < 3; ++k) {
                trial[k] = std::max(0.0, tau[k] + alpha * step(static_cast<Eigen::Index>(k)));
            }
            Vec3 xt;
            Eigen::Matrix3d jt;
            final_state(p, c, trial, xt, jt);
            const Vec3 rt = xt - target;
            const double nt = rt.cwiseQuotient(scale).lpNorm<Eigen::Infinity>();
            if (std::isfinite(nt) && nt < (1.0 - 1e-4 * alpha) * s.scaled_norm) {
                tau = trial;
                jac = jt;
                s.tau = trial;
                s.residual = rt;
                s.scaled_norm = nt;
                accepted = true;
                break;
            }
        }
        s.iterations = it + 1;
        if (!accepted) {
            break; // no descent left: converged to rounding, or stuck (the caller checks)
        }
    }
    return s;
}

// Residual scales: rad, rad/s (the mean speed d/T of a move of about T s), A.
Vec3 scales(double d, double t_guess, double i_scale) {
    return Vec3(d, std::max(d / t_guess, std::numeric_limits<double>::min()), i_scale);
}

// The acceptance test on the final state: 1e-10 of max(1, |d|) rad, of max(1, d/T) rad/s (the
// mean speed) and of max(1, VSAT/R) A. Newton ends near 1e-15 of those scales (worst seen over
// 160,000 random motors, loads and moves: 2e-12), so this only rejects a solve that stalled.
bool within(const Solve &s, double d, double i_scale) {
    const double t = s.tau[0] + s.tau[1] + s.tau[2];
    return std::fabs(s.residual(0)) < 1e-10 * std::max(1.0, d) &&
           std::fabs(s.residual(1)) < 1e-10 * std::max(1.0, d / t) &&
           std::fabs(s.residual(2)) < 1e-10 * std::max(1.0, i_scale) && t > 0.0 && std::isfinite(t);
}

// Continuation in |d|: solve a move short enough to be lag-dominated (T = 0.1/|p1|, where the
// plant is the triple integrator theta''' = Kt V/(L J) = b3 V, rest-to-rest optimum T =
// (32 d/b3)^(1/3) with switches at T/4 and 3T/4), then grow the distance by up to 16x per stage
// with a tangent predictor (J dtau = (dd, 0, 0)) and a Newton corrector, shrinking the stage on
// failure. The optimum depends smoothly on d (it is unique), so the path has no turning points.
// Bounded: at most 400 stages.
Solve continuation(const Plant &p, const Control &c, double sgn, double d, double i_scale,
                   double b3) {
    const double t_start = std::min(0.1 / -p.p1, std::cbrt(32.0 * d / b3));
    double dc = std::min(d, b3 * t_start * t_start * t_start / 32.0);
    Solve cur = newton(p, c, sgn * dc, scales(dc, t_start, i_scale),
                       {0.25 * t_start, 0.5 * t_start, 0.25 * t_start});
    int iterations = cur.iterations;
    double rho = 4.0;
    for (int stage = 0; stage < 400 && cur.scaled_norm < 1e-10 && dc < d; ++stage) {
        const double dn = std::min(d, dc * rho);
        Vec3 x;
        Eigen::Matrix3d jac;
        final_state(p, c, cur.tau, x, jac);
        const Vec3 dtau = jac.fullPivLu().solve(Vec3(sgn * (dn - dc), 0.0, 0.0));
        Tau pred = cur.tau;
        for (size_t k = 0; k < 3; ++k) {
            const double v = cur.tau[k] + dtau(static_cast<Eigen::Index>(k));
            pred[k] = std::isfinite(v) ? std::max(v, 0.1 * cur.tau[k]) : cur.tau[k];
        }
        Solve next = newton(p, c, sgn * dn, scales(dn, pred[0] + pred[1] + pred[2], i_scale), pred);
        iterations += next.iterations;
        if (next.scaled_norm < 1e-10) {
            cur = next;
            dc = dn;
            rho = std::min(16.0, rho * rho);
        } else {
            rho = std::sqrt(rho);
            if (rho < 1.001) {
                break;
            }
        }
    }
    cur.iterations = iterations;
    if (dc < d) {
        cur.scaled_norm = std::numeric_limits<double>::infinity(); // never reached d
        cur.residual(0) = sgn * (dc - d);
    }
    return cur;
}

// Largest |w| and |i + i_r| over the move: endpoints of each interval and, where the derivative
// changes sign inside one, the stationary point (on a constant-V interval each state is a
// constant plus two exponentials, so its derivative has at most one zero there).
void peaks(const Plant &p, const Control &c, const Tau &tau, double i_rest, double &w_pk,
           double &i_pk) {
    w_pk = 0.0;
    i_pk = std::fabs(i_rest);
    for (int k = 0; k < 3; ++k) {
        const double len = tau[static_cast<size_t>(k)];
        const Response lo = state_at(p, c, tau, k, 0.0);
        const Response hi = state_at(p, c, tau, k, len);
        for (const Response *r : {&lo, &hi}) {
            w_pk = std::max(w_pk, std::fabs(r->f(1)));
            i_pk = std::max(i_pk, std::fabs(r->f(2) + i_rest));
        }
        for (int comp = 1; comp <= 2; ++comp) {
            if (!(lo.g(comp) * hi.g(comp) < 0.0)) {
                continue;
            }
            double a = 0.0, b = len;
            const bool rising_at_a = lo.g(comp) > 0.0;
            for (int n = 0; n < 200; ++n) {
                const double m = 0.5 * (a + b);
                if (m <= a || m >= b) {
                    break;
                }
                ((state_at(p, c, tau, k, m).g(comp) > 0.0) == rising_at_a ? a : b) = m;
            }
            const double v = state_at(p, c, tau, k, 0.5 * (a + b)).f(comp);
            if (comp == 1) {
                w_pk = std::max(w_pk, std::fabs(v));
            } else {
                i_pk = std::max(i_pk, std::fabs(v + i_rest));
            }
        }
    }
}

TimeOptimalMove fail(TimeOptimalStatus status, std::string message) {
    TimeOptimalMove r;
    r.ok = false;
    r.status = status;
    r.message = std::move(message);
    return r;
}

} // namespace

TimeOptimalMove time_optimal_move(const DcMotorParams &m, double j_tot, double vsat,
                                  double distance_rad, double load_torque) {
    if (!std::isfinite(distance_rad) || distance_rad == 0.0) {
        return fail(TimeOptimalStatus::kBadInput, "distance_rad: must be finite and nonzero (rad)");
    }
    if (!std::isfinite(vsat) || !(vsat > 0.0)) {
        return fail(TimeOptimalStatus::kBadInput, "vsat: must be finite and > 0 (V)");
    }
    if (!std::isfinite(j_tot) || !(j_tot > 0.0)) {
        return fail(TimeOptimalStatus::kBadInput, "j_tot: must be finite and > 0 (oz-in-s^2/rad)");
    }
    const std::string why = check_motor(m, false);
    if (!why.empty()) {
        return fail(TimeOptimalStatus::kBadInput, "motor." + why);
    }
    if (!(m.kt > 0.0)) {
        return fail(TimeOptimalStatus::kBadInput,
                    "motor.kt: must be > 0 to move the joint (oz-in/A)");
    }
    if (!std::isfinite(load_torque)) {
        return fail(TimeOptimalStatus::kBadInput, "load_torque: must be finite (oz-in)");
    }
    const double i_rest = load_torque / m.kt;
    const double v_rest = m.r * i_rest;
    if (!(std::fabs(v_rest) < vsat)) {
        return fail(TimeOptimalStatus::kBadInput,
                    "load_torque: holding " + num(load_torque) + " oz-in takes R*TL/Kt = " +
                        num(v_rest) + " V, which must be below vsat = " + num(vsat) + " V");
    }

    // Poles: L J s^2 + (R J + L Bm) s + (R Bm + Kt Kv), discriminant written without the
    // cancellation of b^2 - 4ac.
    const double qa = m.l * j_tot;
    const double qb = m.r * j_tot + m.l * m.bm;
    const double qc = m.r * m.bm + m.kt * m.kv;
    const double disc =
        (m.r * j_tot - m.l * m.bm) * (m.r * j_tot - m.l * m.bm) - 4.0 * qa * m.kt * m.kv;
    if (!(disc >= 0.0)) {
        return fail(
            TimeOptimalStatus::kComplexPoles,
            "motor: complex poles ((R J - L Bm)^2 < 4 L J Kt Kv with j_tot = " + num(j_tot) +
                "): the two-switch bang-bang bound needs real poles (Feldbaum)");
    }
    Plant p;
    p.kt_lj = m.kt / qa;
    p.bm_lj = m.bm / qa;
    p.inv_l = 1.0 / m.l;
    const double q = -0.5 * (qb + std::sqrt(disc));
    p.p1 = q / qa; // the fast pole (the electrical one for the thesis' motors)
    p.p2 = qc / q; // the slow pole, 0 when R Bm + Kt Kv = 0

    const double sgn = distance_rad > 0.0 ? 1.0 : -1.0;
    const double d = std::fabs(distance_rad);
    Control c;
    c.u_on = sgn * vsat - v_rest;
    c.u_off = -sgn * vsat - v_rest;

    // First the brief's start: the double integrator with the stall acceleration a = Kt VSAT/(R J),
    // t1 = sqrt(d/a), T = 2 t1, the last interval (L/R) ln 2. It converges for every move of the
    // thesis' arm; where it does not (moves much longer than the mechanical time constant under a
    // heavy load, or much shorter than L/R), continuation takes over.
    const double acc = m.kt * vsat / (m.r * j_tot);
    const double t1 = std::sqrt(d / acc);
    const double small = std::min(m.l / m.r * std::log(2.0), 0.25 * t1);
    Solve best = newton(p, c, sgn * d, scales(d, 2.0 * t1, vsat / m.r), {t1, t1 - small, small});
    if (!within(best, d, vsat / m.r)) {
        Solve cont = continuation(p, c, sgn, d, vsat / m.r, m.kt * vsat / qa);
        cont.iterations += best.iterations;
        if (within(cont, d, vsat / m.r) || cont.scaled_norm < best.scaled_norm) {
            best = cont;
        }
    }

    TimeOptimalMove r;
    r.t1_s = best.tau[0];
    r.t2_s = best.tau[0] + best.tau[1];
    r.time_s = r.t2_s + best.tau[2];
    r.newton_iterations = best.iterations;
    if (best.residual.allFinite()) {
        peaks(p, c, best.tau, i_rest, r.peak_speed_rad_s, r.peak_current_a);
    }
    if (!within(best, d, vsat / m.r)) {
        return fail(
            TimeOptimalStatus::kNoConvergence,
            "time_optimal_move: Newton did not converge for distance_rad = " + num(distance_rad) +
                " (best: T = " + num(r.time_s) + " s = " + num(r.time_s / (m.l / m.r)) +
                " L/R, residual theta " + num(best.residual(0)) + " rad, w " +
                num(best.residual(1)) + " rad/s, i " + num(best.residual(2)) + " A after " +
                std::to_string(best.iterations) + " iterations)");
    }
    r.ok = true;
    r.status = TimeOptimalStatus::kOk;
    return r;
}

TimeOptimalMove time_optimal_move(const CartesianModel &model, int joint, double vsat,
                                  double distance_rad) {
    if (joint < 0 || joint >= kNumJoints) {
        return fail(TimeOptimalStatus::kBadInput,
                    "joint: must be 0, 1 or 2 (X, Y, Z), got " + std::to_string(joint));
    }
    return time_optimal_move(model.motor(joint), model.j_tot()(joint), vsat, distance_rad,
                             model.gravity_torque()(joint));
}

} // namespace pfr::plant
