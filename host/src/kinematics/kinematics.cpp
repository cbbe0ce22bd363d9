// Whole-path conversions: the cartesian robot (q = tip / RO) and the articulated arm (limiting,
// scaling, CARSP, SPART, the CP1 unwrap, the keep-out check). SPDX-License-Identifier: MIT
#include "pfr/kinematics/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace pfr::kinematics {

namespace {
constexpr double kPi = 3.14159265358979323846;

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string vec(const Vec3 &p) {
    return "(" + num(p[0]) + ", " + num(p[1]) + ", " + num(p[2]) + ")";
}

// Point k of the combined path (0: the start, k: waypoint k - 1) as the error index.
std::size_t index_of(std::size_t k) {
    return k == 0 ? KinematicsError::kStart : k - 1;
}

// Start and waypoints as one path; throws for non-finite coordinates.
std::vector<Vec3> combined(const Vec3 &start, const std::vector<Vec3> &tip) {
    std::vector<Vec3> p;
    p.reserve(tip.size() + 1);
    p.push_back(start);
    p.insert(p.end(), tip.begin(), tip.end());
    for (std::size_t k = 0; k < p.size(); ++k) {
        if (!p[k].allFinite()) {
            throw KinematicsError(index_of(k), p[k], "non-finite coordinate");
        }
    }
    return p;
}

// Fills q/tip/steps of `out` from the joints of the combined path.
void fill_steps(JointPath &out, const std::vector<Vec3> &q) {
    out.start_q = q.front();
    out.q.assign(q.begin() + 1, q.end());
    for (std::size_t k = 1; k < q.size(); ++k) {
        for (int j = 0; j < 3; ++j) {
            const double d = std::abs(q[k][j] - q[k - 1][j]);
            if (d > out.max_joint_step[j]) {
                out.max_joint_step[j] = d;
                out.max_step_index[j] = k - 1;
            }
        }
    }
}

void check_positive(const char *name, double v) {
    if (!(std::isfinite(v) && v > 0.0)) {
        throw std::invalid_argument(std::string(name) + ": must be finite and > 0, got " + num(v));
    }
}
void check_scale(const char *name, double v) {
    if (!(std::isfinite(v) && v >= 0.0)) {
        throw std::invalid_argument(std::string(name) + ": must be finite and > 0 (0 = off), got " +
                                    num(v));
    }
}
void check_non_negative(const char *name, double v) {
    if (!(std::isfinite(v) && v >= 0.0)) {
        throw std::invalid_argument(std::string(name) + ": must be finite and >= 0, got " + num(v));
    }
}
} // namespace

std::string describe_point(std::size_t index, const Vec3 &point) {
    return (index == KinematicsError::kStart ? std::string("start")
                                             : "waypoint " + std::to_string(index + 1)) +
           " " + vec(point);
}

KinematicsError::KinematicsError(std::size_t i, const Vec3 &p, const std::string &why)
    : std::runtime_error(describe_point(i, p) + ": " + why), index(i), point(p), reason(why) {}

void validate(const ConversionOptions &o) {
    check_scale("--car-scale", o.car_scale);
    check_non_negative("--car-scale-max", o.car_scale_max);
    check_scale("--sph-scale", o.sph_scale);
    check_non_negative("--sph-scale-max", o.sph_scale_max);
    check_positive("--usp-scale", o.usp_scale);
    if (!(o.keep_out >= 0.0 && o.keep_out < kReach)) {
        throw std::invalid_argument("--keep-out: must be in [0, 0.5) (0 = off), got " +
                                    num(o.keep_out));
    }
    if (o.elbow != Elbow::kUp && o.elbow != Elbow::kDown) {
        throw std::invalid_argument("--elbow: must be up or down");
    }
}

// --- cartesian ----------------------------------------------------------------------------------

CartesianKinematics::CartesianKinematics(double ro) : ro_(ro) {
    check_positive("ro", ro);
}

JointPath CartesianKinematics::to_joints(const Vec3 &start, const std::vector<Vec3> &tip) const {
    const std::vector<Vec3> p = combined(start, tip);
    std::vector<Vec3> q(p.size());
    JointPath out;
    out.tip.reserve(tip.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
        q[k] = p[k] / ro_;
        const Vec3 back = to_tip(q[k]);
        out.roundtrip_error = std::max(out.roundtrip_error, (back - p[k]).norm());
        if (k == 0) {
            out.start_tip = back;
        } else {
            out.tip.push_back(back);
        }
    }
    fill_steps(out, q);
    return out;
}

// --- articulated --------------------------------------------------------------------------------

ArticulatedKinematics::ArticulatedKinematics(ConversionOptions o) : o_(o) {
    validate(o_);
}

JointPath ArticulatedKinematics::to_joints(const Vec3 &start, const std::vector<Vec3> &tip) const {
    std::vector<Vec3> p = combined(start, tip);
    const std::size_t n = p.size();
    std::vector<char> moved(n, 0);
    std::vector<char> car_changed(n, 0);

    // Cartesian limiting and scaling (CARLI, CARSC, CARLI as TRANSFOR's main program).
    const auto car_limit = [&] {
        const std::vector<Vec3> before = p;
        carli(p);
        for (std::size_t k = 0; k < n; ++k) {
            if (p[k] != before[k]) {
                moved[k] = car_changed[k] = 1;
            }
        }
    };
    if (o_.car_limit) {
        car_limit();
    }
    if (o_.car_scale > 0.0) {
        const double k = carsc(p, o_.car_scale, o_.car_scale_max);
        if (k != 1.0) {
            std::fill(car_changed.begin(), car_changed.end(), 1);
        }
    }
    if (o_.car_limit) {
        car_limit();
    }

    // Spherical, then limiting and scaling of rho (SPHLI, SPHSC, SPHLI).
    std::vector<Vec3> sph(n);
    std::transform(p.begin(), p.end(), sph.begin(), [](const Vec3 &v) { return carsp(v); });
    const std::vector<Vec3> sph_in = sph;
    const auto sph_limit = [&] {
        for (std::size_t k = 0; k < n; ++k) {
            if (sph[k][0] > kReach) {
                if (sph[k][0] > kReach + kReachTolerance) {
                    moved[k] = 1;
                }
                sph[k][0] = kReach;
            }
        }
    };
    if (o_.sph_limit) {
        sph_limit();
    }
    if (o_.sph_scale > 0.0) {
        sphsc(sph, o_.sph_scale, o_.sph_scale_max);
    }
    if (o_.sph_limit) {
        sph_limit();
    }

    JointPath out;
    out.closest_approach = std::numeric_limits<double>::infinity();
    // The commanded points: the cartesian point after CARLI/CARSC, moved radially to the new rho
    // when spherical limiting or scaling changed it (exactly what SPCAR of the new spherical
    // point means, without its round-off: the round-trip error then measures the whole chain).
    std::vector<Vec3> cmd(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double rho = sph[k][0];
        const double rho_in = sph_in[k][0];
        const Vec3 &given = k == 0 ? start : tip[k - 1];
        if (!(rho <= kReach + kReachTolerance)) {
            std::string why = "rho " + num(rho) + " > 0.5";
            if (car_changed[k] != 0) {
                why += " after cartesian limiting/scaling";
            }
            if (o_.sph_scale > 0.0) {
                why += " after spherical scaling (--sph-scale " + num(o_.sph_scale) +
                       "): outside the reach sphere; use --sph-scale <= 1 or spherical limiting "
                       "(--sph-limit)";
            } else {
                why += ": outside the reach sphere; use spherical limiting (--sph-limit) or "
                       "scaling (--sph-scale)";
            }
            throw KinematicsError(index_of(k), given, why);
        }
        cmd[k] = (rho == rho_in || rho_in == 0.0)
                     ? p[k]
                     : Vec3(kCentre + (p[k] - kCentre) * (rho / rho_in));
        if (rho < o_.keep_out) {
            std::string why = num(rho) +
                              " in from the arm's centre (0.5, 0.5, 0.5): inside the "
                              "keep-out sphere of radius " +
                              num(o_.keep_out) + " in (--keep-out)";
            if (cmd[k] != given) {
                why += "; commanded as " + vec(cmd[k]) + " after limiting/scaling";
            }
            throw KinematicsError(index_of(k), given, why);
        }
        out.closest_approach = std::min(out.closest_approach, rho);
    }

    // Joints. CP1 is unwrapped along the path (start first) so it never jumps by 2 pi (the
    // listing's PICRO fix, made continuous); on the vertical axis through the centre (b = 0) the
    // base angle is arbitrary (CARSP says 0) and the previous CP1 is kept, so touching the axis
    // does not whip the base round.
    std::vector<Vec3> q(n);
    out.tip.reserve(n - 1);
    for (std::size_t k = 0; k < n; ++k) {
        q[k] = spart(sph[k], o_.elbow);
        const bool on_axis = sph[k][2] == 0.0 || sph[k][2] == kPi;
        if (k > 0) {
            q[k][0] = on_axis ? q[k - 1][0] : unwrap_near(q[k][0], q[k - 1][0]);
        }
        const Vec3 back = spcar(artsp(q[k], o_.elbow));
        out.roundtrip_error = std::max(out.roundtrip_error, (back - cmd[k]).norm());
        const Vec3 t = to_tip(q[k]);
        if (k == 0) {
            out.start_tip = t;
        } else {
            out.tip.push_back(t);
        }
        out.limited += moved[k] != 0 ? 1 : 0;
    }
    fill_steps(out, q);
    return out;
}

Vec3 ArticulatedKinematics::to_tip(const Vec3 &q) const {
    Vec3 s = artsp(q, o_.elbow);
    s[0] *= o_.usp_scale;
    return spcar(s);
}

// tip = c + k rho(CP3) u(theta, phi), theta = CP1, phi = pi - CP2 +- a, a = (pi - CP3) / 2,
// rho = .5 cos(a), k = USPSC's SF, u = (sin phi cos theta, sin phi sin theta, cos phi).
Vec3 ArticulatedKinematics::tip_velocity(const Vec3 &q, const Vec3 &qdot) const {
    const double sgn = o_.elbow == Elbow::kUp ? 1.0 : -1.0;
    const Vec3 s = artsp(q, o_.elbow);
    const double rho = s[0], th = s[1], ph = s[2];
    const double a = 0.5 * (kPi - q[2]);
    const double st = std::sin(th), ct = std::cos(th), sp = std::sin(ph), cp = std::cos(ph);
    const Vec3 u(sp * ct, sp * st, cp);
    const Vec3 du_dth(-sp * st, sp * ct, 0.0);
    const Vec3 du_dph(cp * ct, cp * st, -sp);
    const double drho_dq3 = 0.25 * std::sin(a); // d(.5 cos a)/dCP3, da/dCP3 = -1/2
    const double dph_dq2 = -1.0;
    const double dph_dq3 = -0.5 * sgn;
    const Vec3 v = rho * du_dth * qdot[0] + rho * du_dph * (dph_dq2 * qdot[1]) +
                   (drho_dq3 * u + rho * dph_dq3 * du_dph) * qdot[2];
    return o_.usp_scale * v;
}

} // namespace pfr::kinematics
