// Cartesian plant: parameter checks, per-joint inertia and load torque, and the RK4 step (as
// precomputed matrices when the inputs are constant over the step).
// SPDX-License-Identifier: MIT
#include "pfr/plant/cartesian.hpp"

#include <atomic>
#include <cmath>
#include <cstring>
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
        const std::string why = check_motor(o.motors[j], false);
        if (!why.empty()) {
            return "CartesianOptions.motors[" + std::to_string(j) + "]." + why;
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
    static std::atomic<uint64_t> next_id{1};
    id_ = next_id.fetch_add(1, std::memory_order_relaxed);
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
namespace {

// One classic RK4 step of length h, written as matrices. Per joint the model is linear:
// x = (theta, w, i), x' = A x + g(t) with
//   A = [0 1 0; 0 -Bm/J Kt/J; 0 -Kv/L -R/L],  g = (0, a_load(t), V/L)   (a_load = -TL/J).
// RK4 is linear in x and in its stage inputs g0 = g(t), gm = g(t + h/2), g1 = g(t + h); expanding
// its four stages gives exactly, with M = h A,
//   x1 = P x0 + W0 g0 + Wm gm + W1 g1,   P  = I + M + M^2/2 + M^3/6 + M^4/24,
//   W0 = h/6 (I + M + M^2/2 + M^3/4),   Wm = h/6 (4I + 2M + M^2/2),   W1 = h/6 I
// (W0 + Wm + W1 = h (I + M/2 + M^2/6 + M^3/24): constant inputs give the familiar P x0 + Q g).
// So this is RK4, not another integrator; only the floating-point rounding differs from the
// stage-by-stage form (~1e-16 relative per step). V/L is held over the step (one column of Q);
// a_load is sampled at the stage times when a disturbance profile is set.
// P's theta column is (1, 0, 0) (theta does not feed back) and g's first entry is 0: per joint 6
// entries of P, 3 of Q (V/L column) and 3 of each W (a_load column) matter (detail::LtiMap),
// stored over the three joints (and a zero lane) for vector arithmetic.

// Out of line: it runs once per (model, h) per thread, and inlined it bloated the step.
[[gnu::noinline]] void lti_compute(const CartesianModel::Coeffs &k, double h, LtiMap &m) {
    m = LtiMap{}; // lane 3 stays 0
    const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
    for (int j = 0; j < 3; ++j) {
        Eigen::Matrix3d a;
        a << 0.0, 1.0, 0.0, 0.0, -k.bm_j(j), k.kt_j(j), 0.0, -k.kv_l(j), -k.r_l(j);
        const Eigen::Matrix3d mh = h * a;
        const Eigen::Matrix3d m2 = mh * mh;
        const Eigen::Matrix3d m3 = m2 * mh;
        const Eigen::Matrix3d p = id + mh + m2 / 2.0 + m3 / 6.0 + m3 * mh / 24.0;
        const Eigen::Matrix3d q = h * (id + mh / 2.0 + m2 / 6.0 + m3 / 24.0);
        const Eigen::Matrix3d w0 = (h / 6.0) * (id + mh + m2 / 2.0 + m3 / 4.0);
        const Eigen::Matrix3d wm = (h / 6.0) * (4.0 * id + 2.0 * mh + m2 / 2.0);
        const Eigen::Matrix3d w1 = (h / 6.0) * id;
        m.p_tw[j] = p(0, 1);
        m.p_ti[j] = p(0, 2);
        m.p_ww[j] = p(1, 1);
        m.p_wi[j] = p(1, 2);
        m.p_iw[j] = p(2, 1);
        m.p_ii[j] = p(2, 2);
        m.q_tv[j] = q(0, 2);
        m.q_wv[j] = q(1, 2);
        m.q_iv[j] = q(2, 2);
        m.w0_t[j] = w0(0, 1);
        m.w0_w[j] = w0(1, 1);
        m.w0_i[j] = w0(2, 1);
        m.wm_t[j] = wm(0, 1);
        m.wm_w[j] = wm(1, 1);
        m.wm_i[j] = wm(2, 1);
        m.w1_t[j] = w1(0, 1);
        m.w1_w[j] = w1(1, 1);
        m.w1_i[j] = w1(2, 1);
    }
}

// The maps for the last few (model, h) pairs used on this thread. Per thread: no locking, and a
// const model may be stepped from several threads. Keyed on the model's id, which no other
// parameter set shares, so a stale map is never used.
const LtiMap &lti_map(const CartesianModel &model, double h) {
    constexpr int kEntries = 4;
    thread_local LtiMap cache[kEntries];
    thread_local int next = 0;
    const uint64_t id = model.id();
    for (const LtiMap &m : cache) {
        if (m.model_id == id && m.h == h) {
            return m;
        }
    }
    LtiMap &m = cache[next];
    next = (next + 1) % kEntries;
    lti_compute(model.coeffs(), h, m);
    m.model_id = id;
    m.h = h;
    return m;
}

// The load's input terms of a sub-step from -TL/J at its three stage times (lane 3 stays 0).
inline void load_terms(const LtiMap &m, const double a0[kLanes], const double am[kLanes],
                       const double a1[kLanes], LoadTerms &lt) {
#pragma GCC unroll 4
    for (int j = 0; j < kLanes; ++j) {
        lt.t[j] = m.w0_t[j] * a0[j] + m.wm_t[j] * am[j] + m.w1_t[j] * a1[j];
        lt.w[j] = m.w0_w[j] * a0[j] + m.wm_w[j] * am[j] + m.w1_w[j] * a1[j];
        lt.i[j] = m.w0_i[j] * a0[j] + m.wm_i[j] * am[j] + m.w1_i[j] * a1[j];
    }
}

// -TL/J per joint for a TL held over the step (the three stage times alike); lane 3 is 0.
inline void held_load(const CartesianModel::Coeffs &k, const double tl[3], double a[kLanes]) {
    for (int j = 0; j < 3; ++j) {
        a[j] = -k.inv_j(j) * tl[j];
    }
    a[3] = 0.0;
}

// Two lanes in one SSE2 register (GCC's and clang's vector extension: each operator is the
// IEEE operation per lane, so the results are those of scalar code, bit for bit).
using v2d = double __attribute__((vector_size(16)));
// From any address (the state's Eigen vectors are not 16-byte aligned).
inline v2d ld(const double *p) {
    v2d v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
// From a 16-byte aligned address (LtiMap's and LoadTerms' lanes 0 and 2), so that SSE2 can take
// it as an operand.
using v2d_aliased = double __attribute__((vector_size(16), may_alias));
inline v2d lda(const double *p) {
    return *reinterpret_cast<const v2d_aliased *>(p);
}
inline void st(double *p, v2d v) {
    std::memcpy(p, &v, sizeof v);
}

// A per-joint quantity in two registers: joints 0 and 1, then joint 2 and a zero lane.
struct Pair {
    v2d lo, hi;
};
inline Pair pair_of(const Eigen::Vector3d &v) {
    return {ld(v.data()), v2d{v(2), 0.0}};
}
// V/L per joint, the voltage's term of di/dt.
inline Pair volts_over_l(const Eigen::Vector3d &volts, const CartesianModel::Coeffs &k) {
    return {pair_of(volts).lo * ld(k.inv_l.data()), v2d{volts(2) * k.inv_l(2), 0.0}};
}
inline void put(Eigen::Vector3d &v, const Pair &p) {
    st(v.data(), p.lo);
    v(2) = p.hi[0];
}

// `substeps` sub-steps of the map on (th, w, cur), lanes p and p + 1, with the voltage term v_l
// and the load terms `lt` held over all of them (the joints are uncoupled, so each pair of lanes
// goes through all sub-steps in turn).
[[gnu::always_inline]] inline void advance_lanes(const LtiMap &m, int p, v2d vl,
                                                 const LoadTerms &lt, int substeps, v2d &th, v2d &w,
                                                 v2d &cur) {
    // The input terms W0 g0 + Wm gm + W1 g1 + Q (V/L) of a sub-step.
    const v2d c_t = lda(m.q_tv + p) * vl + lda(lt.t + p);
    const v2d c_w = lda(m.q_wv + p) * vl + lda(lt.w + p);
    const v2d c_i = lda(m.q_iv + p) * vl + lda(lt.i + p);
    // One sub-step, the run's usual case, without a loop (the matrix entries stay operands in
    // memory instead of being hoisted into registers and spilled).
    auto substep = [&] {
        const v2d th1 = th + lda(m.p_tw + p) * w + lda(m.p_ti + p) * cur + c_t;
        const v2d w1 = lda(m.p_ww + p) * w + lda(m.p_wi + p) * cur + c_w;
        const v2d i1 = lda(m.p_iw + p) * w + lda(m.p_ii + p) * cur + c_i;
        th = th1;
        w = w1;
        cur = i1;
    };
    if (substeps == 1) {
        substep();
        return;
    }
    for (int s = 0; s < substeps; ++s) {
        substep();
    }
}

// The three joints' state advanced by `substeps` sub-steps.
struct Lanes {
    Pair th, w, cur;
};
inline Lanes load_state(const CartesianState &state) {
    return {pair_of(state.theta), pair_of(state.omega), pair_of(state.current)};
}
[[gnu::always_inline]] inline void advance(const LtiMap &m, const Pair &v_l, const LoadTerms &lt,
                                           int substeps, Lanes &x) {
    advance_lanes(m, 0, v_l.lo, lt, substeps, x.th.lo, x.w.lo, x.cur.lo);
    advance_lanes(m, 2, v_l.hi, lt, substeps, x.th.hi, x.w.hi, x.cur.hi);
}

// Writes the step's result into the state; false if it is not finite. Without a branch per
// value: x * 0 is +-0 for a finite x and NaN for an infinite or NaN one, and a sum of zeros is
// zero (it cannot overflow); the zero lane adds zeros.
inline bool store(CartesianState &state, const Lanes &x, const double tl[3],
                  const Eigen::Vector3d &volts) {
    put(state.theta, x.th);
    put(state.omega, x.w);
    put(state.current, x.cur);
    for (int j = 0; j < 3; ++j) {
        state.load_torque(j) = tl[j];
    }
    state.volts = volts;
    const v2d z = (x.th.lo * 0.0 + x.w.lo * 0.0 + x.cur.lo * 0.0) +
                  (x.th.hi * 0.0 + x.w.hi * 0.0 + x.cur.hi * 0.0);
    return z[0] + z[1] == 0.0;
}

} // namespace

// `substeps` RK4 steps of dt/substeps on the 9 states (3 per joint; the joints are uncoupled on
// the cartesian arm), as the matrices of LtiMap. The voltage is constant over the call; TL is
// constant too unless a disturbance profile is set, in which case it is sampled at each stage
// time. Without a profile the input terms are computed once per call; either way through the
// same expressions, so a zero (or constant) profile gives bit for bit the result of none.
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
    const LtiMap &m = lti_map(model, h);

    Lanes x = load_state(state);
    const Pair v_l = volts_over_l(volts, k);
    double tl_fixed[3];
    for (int j = 0; j < 3; ++j) {
        tl_fixed[j] = model.gravity_torque()(j) + tl_input(j);
    }
    LoadTerms lt;
    if (!model.has_disturbance()) {
        alignas(16) double a_load[kLanes]; // -TL/J, the same at the three stage times
        held_load(k, tl_fixed, a_load);
        load_terms(m, a_load, a_load, a_load, lt);
        advance(m, v_l, lt, substeps, x);
        return store(state, x, tl_fixed, volts) ? StepStatus::kOk : StepStatus::kNonFinite;
    }
    for (int s = 0; s < substeps; ++s) {
        const double t0 = t + static_cast<double>(s) * h;
        const Eigen::Array3d d0 = model.disturbance(t0);
        const Eigen::Array3d dm = model.disturbance(t0 + h2);
        const Eigen::Array3d d1 = model.disturbance(t0 + h);
        // -TL/J at the three stage times.
        alignas(16) double a_load0[kLanes], a_load_mid[kLanes], a_load1[kLanes];
        for (int j = 0; j < 3; ++j) {
            a_load0[j] = -k.inv_j(j) * (tl_fixed[j] + d0(j));
            a_load_mid[j] = -k.inv_j(j) * (tl_fixed[j] + dm(j));
            a_load1[j] = -k.inv_j(j) * (tl_fixed[j] + d1(j));
        }
        a_load0[3] = a_load_mid[3] = a_load1[3] = 0.0;
        load_terms(m, a_load0, a_load_mid, a_load1, lt);
        advance(m, v_l, lt, 1, x);
    }
    const Eigen::Array3d d_end = model.disturbance(t + dt);
    double tl_end[3];
    for (int j = 0; j < 3; ++j) {
        tl_end[j] = tl_fixed[j] + d_end(j);
    }
    return store(state, x, tl_end, volts) ? StepStatus::kOk : StepStatus::kNonFinite;
}

void check_step_size(double dt, int substeps) {
    if (!(std::isfinite(dt) && dt > 0.0)) {
        throw std::invalid_argument("plant step: dt must be finite and > 0 s");
    }
    if (substeps < 1) {
        throw std::invalid_argument("plant step: substeps must be >= 1");
    }
}

} // namespace detail

CartesianStepper::CartesianStepper(const CartesianModel &model, double dt, int substeps)
    : model_(&model), dt_(dt), substeps_(substeps), map_{}, load_{}, tl_fixed_{} {
    detail::check_step_size(dt, substeps);
    const CartesianModel::Coeffs &k = model.coeffs();
    const double h = dt / static_cast<double>(substeps);
    detail::lti_compute(k, h, map_);
    map_.model_id = model.id();
    map_.h = h;
    for (int j = 0; j < 3; ++j) {
        // As step_impl computes TL for a zero tl_input, bit for bit.
        tl_fixed_[j] = model.gravity_torque()(j) + 0.0;
    }
    alignas(16) double a_load[detail::kLanes];
    detail::held_load(k, tl_fixed_, a_load);
    detail::load_terms(map_, a_load, a_load, a_load, load_);
}

StepStatus CartesianStepper::step(CartesianState &state, const Eigen::Vector3d &volts,
                                  double t) const {
    if (model_->has_disturbance()) {
        return detail::step_impl(*model_, state, volts, Eigen::Vector3d::Zero(), dt_, t, substeps_);
    }
    // A non-finite voltage leaves the state as it is (x * 0 is NaN only for inf and NaN).
    if (!((volts(0) * 0.0 + volts(1) * 0.0) + volts(2) * 0.0 == 0.0)) {
        return StepStatus::kNonFinite;
    }
    detail::Lanes x = detail::load_state(state);
    const detail::Pair v_l = detail::volts_over_l(volts, model_->coeffs());
    detail::advance(map_, v_l, load_, substeps_, x);
    return detail::store(state, x, tl_fixed_, volts) ? StepStatus::kOk : StepStatus::kNonFinite;
}

} // namespace pfr::plant
