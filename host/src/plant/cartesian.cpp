// Cartesian plant: parameter checks, per-joint inertia and load torque, and the RK4 step.
// SPDX-License-Identifier: MIT
#include "pfr/plant/cartesian.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace pfr::plant {
namespace {

// Empty string when ok, else the message naming the field.
std::string check_options(const CartesianOptions &o) {
    auto bad = [](const std::string &field, const char *why) {
        return "CartesianOptions." + field + ": " + why;
    };
    auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
    auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
    for (size_t j = 0; j < o.motors.size(); ++j) {
        const DcMotorParams &p = o.motors[j];
        const std::string m = "motors[" + std::to_string(j) + "].";
        if (!non_negative(p.kt)) {
            return bad(m + "kt", "must be finite and >= 0 (oz-in/A)");
        }
        if (!non_negative(p.j)) {
            return bad(m + "j", "must be finite and >= 0 (oz-in-s^2/rad)");
        }
        if (!non_negative(p.bm)) {
            return bad(m + "bm", "must be finite and >= 0 (oz-in-s/rad)");
        }
        if (!non_negative(p.kv)) {
            return bad(m + "kv", "must be finite and >= 0 (V-s/rad)");
        }
        if (!positive(p.l)) {
            return bad(m + "l", "must be finite and > 0 (H)");
        }
        if (!positive(p.r)) {
            return bad(m + "r", "must be finite and > 0 (ohm)");
        }
    }
    const std::pair<const char *, double> masses[] = {{"masses.m1", o.masses.m1},
                                                      {"masses.m2", o.masses.m2},
                                                      {"masses.m3", o.masses.m3},
                                                      {"masses.mm", o.masses.mm},
                                                      {"load", o.load}};
    for (const auto &[name, v] : masses) {
        if (!non_negative(v)) {
            return bad(name, "must be finite and >= 0");
        }
    }
    if (!positive(o.ro)) {
        return bad("ro", "must be finite and > 0 (in/rad)");
    }
    if (!non_negative(o.gravity_in_s2)) {
        return bad("gravity_in_s2", "must be finite and >= 0 (in/s^2)");
    }
    if (o.mass_unit != MassUnit::kOzfS2PerIn && o.mass_unit != MassUnit::kOunceWeight) {
        return bad("mass_unit", "unknown MassUnit");
    }
    if (o.z_moving_mass && !non_negative(*o.z_moving_mass)) {
        return bad("z_moving_mass", "must be finite and >= 0");
    }
    // JTOT divides: a motor with j = 0 is fine only if the arm adds inertia.
    const ArmMasses &a = o.masses;
    const double tm[kNumJoints] = {a.m1 + a.m2 + a.m3 + 2.0 * a.mm + o.load, a.m2 + o.load,
                                   a.m2 + a.m3 + a.mm + o.load};
    for (size_t j = 0; j < o.motors.size(); ++j) {
        if (!(o.motors[j].j + tm[j] * o.ro > 0.0)) {
            return bad("motors[" + std::to_string(j) + "].j",
                       "total inertia J + TM*RO of this joint is zero");
        }
    }
    return {};
}

CartesianOptions checked(CartesianOptions o) {
    const std::string err = check_options(o);
    if (!err.empty()) {
        throw std::invalid_argument(err);
    }
    return o;
}

} // namespace

CartesianModel::CartesianModel() : CartesianModel(CartesianOptions{}) {}

CartesianModel::CartesianModel(CartesianOptions options)
    : CartesianModel(checked(std::move(options)), Unchecked{}) {}

ModelResult CartesianModel::create(CartesianOptions options) {
    ModelResult r;
    r.message = check_options(options);
    if (!r.message.empty()) {
        r.status = ModelStatus::kBadParameter;
        return r;
    }
    r.model = CartesianModel(std::move(options), Unchecked{});
    return r;
}

CartesianModel::CartesianModel(CartesianOptions options, Unchecked) : opt_(std::move(options)) {
    const ArmMasses &a = opt_.masses;
    // ROBSIM2T: TM1 = M1+M2+M3+2*MM+LOAD, TM2 = M2+LOAD, TM3 = M2+M3+MM+LOAD.
    tm_ << a.m1 + a.m2 + a.m3 + 2.0 * a.mm + opt_.load, a.m2 + opt_.load,
        a.m2 + a.m3 + a.mm + opt_.load;
    for (int j = 0; j < kNumJoints; ++j) {
        const DcMotorParams &p = motor(j);
        // ROBSIM2T: JM = TM*RO, JTOT = J + JM.
        j_tot_(j) = p.j + tm_(j) * opt_.ro;
        k_.kt_j(j) = p.kt / j_tot_(j);
        k_.bm_j(j) = p.bm / j_tot_(j);
        k_.inv_j(j) = 1.0 / j_tot_(j);
        k_.inv_l(j) = 1.0 / p.l;
        k_.kv_l(j) = p.kv / p.l;
        k_.r_l(j) = p.r / p.l;
    }
    tl_gravity_.setZero();
    if (opt_.gravity_on_z) {
        const double mass = opt_.z_moving_mass.value_or(tm_(kJointZ));
        // Weight in ozf (see MassUnit), acting at the drive radius RO (in/rad) -> oz-in at the
        // motor. Positive: it opposes +Z motion (+Z is up), like every TL in eqn 3.22.
        const double weight_ozf =
            opt_.mass_unit == MassUnit::kOzfS2PerIn ? mass * opt_.gravity_in_s2 : mass;
        tl_gravity_(kJointZ) = weight_ozf * opt_.ro;
    }
    for (const TorqueProfile &d : opt_.disturbance) {
        has_disturbance_ = has_disturbance_ || static_cast<bool>(d);
    }
}

Eigen::Array3d CartesianModel::disturbance(double t) const {
    Eigen::Array3d d = Eigen::Array3d::Zero();
    if (has_disturbance_) {
        for (int j = 0; j < kNumJoints; ++j) {
            const TorqueProfile &f = opt_.disturbance[static_cast<size_t>(j)];
            if (f) {
                d(j) = f(t);
            }
        }
    }
    return d;
}

Eigen::Vector3d CartesianModel::load_torque(double t, const Eigen::Vector3d &tl_input) const {
    return tl_gravity_ + tl_input + disturbance(t).matrix();
}

Eigen::Vector3d motor_torque(const CartesianModel &m, const CartesianState &s) {
    Eigen::Vector3d mt;
    for (int j = 0; j < kNumJoints; ++j) {
        mt(j) = m.motor(j).kt * s.current(j);
    }
    return mt;
}

Eigen::Vector3d back_emf(const CartesianModel &m, const CartesianState &s) {
    Eigen::Vector3d e;
    for (int j = 0; j < kNumJoints; ++j) {
        e(j) = m.motor(j).kv * s.omega(j);
    }
    return e;
}

namespace detail {

// Classic RK4 on the 9 states (3 per joint; the joints are uncoupled on the cartesian arm). The
// voltage is constant over the call; TL is constant too unless a disturbance profile is set, in
// which case it is sampled at each stage time. theta does not feed back, so only w and i need
// stage values.
StepStatus step_impl(const CartesianModel &model, CartesianState &state,
                     const Eigen::Vector3d &volts, const Eigen::Vector3d &tl_input, double dt,
                     double t, int substeps) {
    if (!(std::isfinite(dt) && dt > 0.0)) {
        return StepStatus::kBadDt;
    }
    if (substeps < 1) {
        return StepStatus::kBadSubsteps;
    }
    if (!(volts.allFinite() && tl_input.allFinite() && std::isfinite(t))) {
        return StepStatus::kNonFinite;
    }
    const CartesianModel::Coeffs &k = model.coeffs();
    const double h = dt / static_cast<double>(substeps);
    const double h2 = 0.5 * h;
    const double h6 = h / 6.0;
    const bool dist = model.has_disturbance();

    const Eigen::Array3d v_l = volts.array() * k.inv_l;
    const Eigen::Array3d tl_fixed = model.gravity_torque().array() + tl_input.array();
    // Torque-load acceleration -TL/J at the three stage times of a sub-step.
    Eigen::Array3d a_load0 = -k.inv_j * tl_fixed;
    Eigen::Array3d a_load_mid = a_load0;
    Eigen::Array3d a_load1 = a_load0;

    Eigen::Array3d th = state.theta.array();
    Eigen::Array3d w = state.omega.array();
    Eigen::Array3d i = state.current.array();
    for (int s = 0; s < substeps; ++s) {
        if (dist) {
            const double t0 = t + static_cast<double>(s) * h;
            a_load0 = -k.inv_j * (tl_fixed + model.disturbance(t0));
            a_load_mid = -k.inv_j * (tl_fixed + model.disturbance(t0 + h2));
            a_load1 = -k.inv_j * (tl_fixed + model.disturbance(t0 + h));
        }
        const Eigen::Array3d dw1 = k.kt_j * i - k.bm_j * w + a_load0;
        const Eigen::Array3d di1 = v_l - k.kv_l * w - k.r_l * i;

        const Eigen::Array3d w2 = w + h2 * dw1;
        const Eigen::Array3d i2 = i + h2 * di1;
        const Eigen::Array3d dw2 = k.kt_j * i2 - k.bm_j * w2 + a_load_mid;
        const Eigen::Array3d di2 = v_l - k.kv_l * w2 - k.r_l * i2;

        const Eigen::Array3d w3 = w + h2 * dw2;
        const Eigen::Array3d i3 = i + h2 * di2;
        const Eigen::Array3d dw3 = k.kt_j * i3 - k.bm_j * w3 + a_load_mid;
        const Eigen::Array3d di3 = v_l - k.kv_l * w3 - k.r_l * i3;

        const Eigen::Array3d w4 = w + h * dw3;
        const Eigen::Array3d i4 = i + h * di3;
        const Eigen::Array3d dw4 = k.kt_j * i4 - k.bm_j * w4 + a_load1;
        const Eigen::Array3d di4 = v_l - k.kv_l * w4 - k.r_l * i4;

        th += h6 * (w + 2.0 * w2 + 2.0 * w3 + w4);
        w += h6 * (dw1 + 2.0 * dw2 + 2.0 * dw3 + dw4);
        i += h6 * (di1 + 2.0 * di2 + 2.0 * di3 + di4);
    }
    state.theta = th.matrix();
    state.omega = w.matrix();
    state.current = i.matrix();
    state.volts = volts;
    state.load_torque = tl_fixed.matrix();
    if (dist) {
        state.load_torque += model.disturbance(t + dt).matrix();
    }
    if (!(th.allFinite() && w.allFinite() && i.allFinite())) {
        return StepStatus::kNonFinite;
    }
    return StepStatus::kOk;
}

} // namespace detail
} // namespace pfr::plant
