// The 3-axis cartesian robot plant: one DC motor per joint (ROBSIM2T), RK4, Model/State split.
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "pfr/plant/dc_motor.hpp"
#include "pfr/plant/disturbance.hpp"

namespace pfr::plant {

inline constexpr int kNumJoints = 3;
enum Joint : int { kJointX = 0, kJointY = 1, kJointZ = 2 };

// The servo tick, s; the plant's default integration step.
inline constexpr double kDefaultTickS = 50e-6;

// Arm masses of the ROBSIM2T PARAM cards (and eqns 3.12-3.14). Units: see MassUnit.
struct ArmMasses {
    double m1 = 0.082;
    double m2 = 0.041;
    double m3 = 0.041;
    double mm = 0.186; // the "MM" mass, counted twice on X and once on Z
};

// What a thesis mass number means; used only to turn a mass into a weight for gravity.
//
// The thesis is ambiguous here. Chapter II labels the masses "oz" ("m1 = .082 oz + 2mm + load")
// and, in the same list, gives g = 386.4 in/s^2 and writes the gravity force as m3 g (eqn 2.30);
// Chapter III adds 0.5 M straight to the motor inertia in oz-in-s^2 (eqns 3.12-3.14, the listing's
// JM = TM RO). Both uses are dimensionally meaningful only if M is in the mass unit of the
// oz/in/s system, ozf-s^2/in (one unit weighs 386.4 ozf at g = 386.4 in/s^2): then M g is in ozf
// and M RO (RO in in/rad, as a lever arm) is in ozf-in-s^2/rad, matching J. That is the default.
// Read literally as ounce weights, Z's 0.268 "oz" would need only 0.134 oz-in to hold, about 1/386
// of the default; kOunceWeight gives that reading for comparison.
enum class MassUnit : int {
    kOzfS2PerIn = 0,  // default: weight W = M g (ozf), g in in/s^2
    kOunceWeight = 1, // W = M (ozf) whatever g is
};

struct CartesianOptions {
    std::array<DcMotorParams, kNumJoints> motors{}; // X, Y, Z; Table 3.1 each
    ArmMasses masses{};
    double load = 0.0;            // payload LOAD, same unit as the masses (thesis: 0.0)
    double ro = 0.5;              // RO, in/rad: tip inches = motor rad * RO
    bool gravity_on_z = false;    // the thesis ran without gravity (TL = 0, eqn 3.22)
    double gravity_in_s2 = 386.4; // g, in/s^2 (the thesis' value, Ch. II; standard is 386.09)
    MassUnit mass_unit = MassUnit::kOzfS2PerIn;
    // Mass that gravity pulls on along Z. Default (empty): TM3 = M2 + M3 + MM + LOAD, the mass the
    // listing's Z motor accelerates, so inertia and weight describe the same moving body. (Chapter
    // II's Lagrangian would give m3 = 0.041 alone; the listing is what was run.)
    std::optional<double> z_moving_mass;
    // External disturbance torque per joint, oz-in, added to TL; empty = none.
    std::array<TorqueProfile, kNumJoints> disturbance{};
};

enum class ModelStatus : int {
    kOk = 0,
    kBadParameter = 1, // a parameter is non-finite, negative, or zero where it divides
};

class CartesianModel;
struct ModelResult;

// Constant parameters of the cartesian robot (Pinocchio-style Model: never changes after
// construction; the mutable part is CartesianState). Per joint, from ROBSIM2T:
//   TM1 = M1 + M2 + M3 + 2 MM + LOAD,  TM2 = M2 + LOAD,  TM3 = M2 + M3 + MM + LOAD
//   JTOT = J + TM * RO   (the listing's JM = TM*RO; eqns 3.12-3.14 write 0.5*TM, the same at
//                         RO = 0.5. A rack of radius RO would reflect TM*RO^2: the thesis' form
//                         is kept because Table 4.2 was computed with it.)
//   TL   = gravity (Z only, when on) + disturbance(t) + the caller's TL input, oz-in.
class CartesianModel {
  public:
    // Table 3.1 motors, listing masses, LOAD = 0, no gravity, no disturbance.
    CartesianModel();
    // Throws std::invalid_argument with the message of create() on a bad parameter.
    explicit CartesianModel(CartesianOptions options);
    // Non-throwing construction; on error status != kOk and message names the field.
    static ModelResult create(CartesianOptions options);

    const CartesianOptions &options() const { return opt_; }
    const DcMotorParams &motor(int joint) const { return opt_.motors[static_cast<size_t>(joint)]; }
    double ro() const { return opt_.ro; }
    // TM per joint (mass unit), JTOT per joint (oz-in-s^2/rad).
    const Eigen::Vector3d &moving_mass() const { return tm_; }
    const Eigen::Vector3d &j_tot() const { return j_tot_; }
    // Constant part of TL per joint, oz-in: the gravity torque W RO on Z when gravity is on, else
    // 0.
    const Eigen::Vector3d &gravity_torque() const { return tl_gravity_; }
    bool has_disturbance() const { return has_disturbance_; }
    // Disturbance torque per joint at time t (s), oz-in (zero where none is set).
    Eigen::Array3d disturbance(double t) const;
    // Total TL per joint at time t for a caller's TL input (oz-in).
    Eigen::Vector3d load_torque(double t, const Eigen::Vector3d &tl_input) const;

    // Per-joint coefficients of the state equations, precomputed for the integrator:
    //   dtheta/dt = w
    //   dw/dt     = (Kt/J) i - (Bm/J) w - (1/J) TL
    //   di/dt     = V/L - (Kv/L) w - (R/L) i   (= (VM/R - i)/(L/R), eqn 3.19-3.20's REALPL)
    struct Coeffs {
        Eigen::Array3d kt_j, bm_j, inv_j, inv_l, kv_l, r_l;
    };
    const Coeffs &coeffs() const { return k_; }
    // Identity of this parameter set: unique per construction, shared by copies (the model never
    // changes after construction, so equal ids mean equal coefficients). The integrator keys its
    // per-step-size matrices on it.
    uint64_t id() const { return id_; }

  private:
    struct Unchecked {};
    CartesianModel(CartesianOptions options, Unchecked);

    CartesianOptions opt_;
    Eigen::Vector3d tm_, j_tot_, tl_gravity_;
    Coeffs k_;
    bool has_disturbance_ = false;
    uint64_t id_ = 0;
};

struct ModelResult {
    ModelStatus status = ModelStatus::kOk;
    std::string message; // empty when ok; else "CartesianOptions.<field>: <why>"
    std::optional<CartesianModel> model;
};

// Mutable state of the plant (Pinocchio-style Data). Index = joint (X, Y, Z).
struct CartesianState {
    Eigen::Vector3d theta = Eigen::Vector3d::Zero();   // motor angle CR, rad
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();   // motor velocity CR', rad/s
    Eigen::Vector3d current = Eigen::Vector3d::Zero(); // armature current MP, A
    // For traces only (not integrated): the terminal voltage held over the last tick (V) and the
    // total load torque TL at the end of it (oz-in).
    Eigen::Vector3d volts = Eigen::Vector3d::Zero();
    Eigen::Vector3d load_torque = Eigen::Vector3d::Zero();
};

enum class StepStatus : int {
    kOk = 0,
    kBadDt = 1,       // dt not finite and > 0; state unchanged
    kBadSubsteps = 2, // substeps < 1; state unchanged
    kNonFinite = 3,   // a non-finite input (state unchanged) or result (state is what RK4 gave)
};

namespace detail {
StepStatus step_impl(const CartesianModel &model, CartesianState &state,
                     const Eigen::Vector3d &volts, const Eigen::Vector3d &tl_input, double dt,
                     double t, int substeps);

// Throws std::invalid_argument unless dt is finite and > 0 (s) and substeps >= 1.
void check_step_size(double dt, int substeps);

// Per-joint arrays of the step have a fourth lane, always 0, so that the compiler's vector code
// (two joints per SSE2 register) needs no shuffles; the lane's results are never stored.
inline constexpr int kLanes = 4;
// One RK4 sub-step of length h as matrices (cartesian.cpp explains them): per joint the entries
// of P, of Q's voltage column and of W0, Wm, W1's load column that are not 0 or 1.
struct LtiMap {
    uint64_t model_id; // CartesianModel::id(), 0 = empty entry
    double h;
    alignas(16) double p_tw[kLanes], p_ti[kLanes], p_ww[kLanes], p_wi[kLanes], p_iw[kLanes],
        p_ii[kLanes];
    alignas(16) double q_tv[kLanes], q_wv[kLanes], q_iv[kLanes];
    alignas(16) double w0_t[kLanes], w0_w[kLanes], w0_i[kLanes], wm_t[kLanes], wm_w[kLanes],
        wm_i[kLanes], w1_t[kLanes], w1_w[kLanes], w1_i[kLanes];
};
// The load's part of a sub-step's input terms, W0 g0 + Wm gm + W1 g1, per state row and joint.
struct LoadTerms {
    alignas(16) double t[kLanes], w[kLanes], i[kLanes];
};
} // namespace detail

// Advances `state` from time t (s) to t + dt with the terminal voltages `volts` (3-vector, V,
// per joint X, Y, Z) held over the whole interval (zero-order hold, as the MCU's DAC), by
// `substeps` classic RK4 steps of dt/substeps each (cost scales with substeps), evaluated as
// matrices precomputed per (model, step) and cached per thread (see cartesian.cpp): the same RK4
// up to floating-point rounding. Allocation-free; measured ~24 ns per call for 3 joints,
// substeps = 1, -O2, pinned core (~38 ns stage by stage): pfr-bench-plant. The SIL budget for
// 2000x real time is 25 ns per 50 us tick for everything.
template <typename DV>
StepStatus step(const CartesianModel &model, CartesianState &state,
                const Eigen::MatrixBase<DV> &volts, double dt, double t, int substeps = 1) {
    EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(DV, 3)
    return detail::step_impl(model, state, volts.derived(), Eigen::Vector3d::Zero(), dt, t,
                             substeps);
}

// As above with an extra load torque `tl_input` (3-vector, oz-in per joint, positive opposes
// positive motion) held over the interval, added to gravity and the disturbance profiles.
template <typename DV, typename DT>
StepStatus step(const CartesianModel &model, CartesianState &state,
                const Eigen::MatrixBase<DV> &volts, const Eigen::MatrixBase<DT> &tl_input,
                double dt, double t, int substeps = 1) {
    EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(DV, 3)
    EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(DT, 3)
    return detail::step_impl(model, state, volts.derived(), tl_input.derived(), dt, t, substeps);
}

// The step of a run: one model, one dt and one number of sub-steps, checked and prepared once, so
// that each call does only the arithmetic (no step-size checks, no per-thread matrix lookup, and,
// without a disturbance profile, the load's input terms computed once: TL is the constant
// gravity torque). step() gives bit for bit what plant::step(model, state, volts, dt, t,
// substeps) gives, with the same StepStatus semantics (kNonFinite: a non-finite voltage leaves the
// state unchanged; a non-finite result is kept). The model must outlive the stepper.
class CartesianStepper {
  public:
    // Throws std::invalid_argument unless dt is finite and > 0 and substeps >= 1.
    CartesianStepper(const CartesianModel &model, double dt, int substeps);
    StepStatus step(CartesianState &state, const Eigen::Vector3d &volts, double t) const;
    double dt() const { return dt_; }
    int substeps() const { return substeps_; }

  private:
    const CartesianModel *model_;
    double dt_;
    int substeps_;
    detail::LtiMap map_;
    detail::LoadTerms load_; // for TL = the gravity torque (no profile)
    double tl_fixed_[3];     // that TL, oz-in
};

// Tip position and velocity per axis, inches and in/s: motor * RO (cartesian kinematics).
inline Eigen::Vector3d tip_position_in(const CartesianModel &m, const CartesianState &s) {
    return s.theta * m.ro();
}
inline Eigen::Vector3d tip_velocity_in_s(const CartesianModel &m, const CartesianState &s) {
    return s.omega * m.ro();
}
// Motor torque MT = Kt i per joint, oz-in.
Eigen::Vector3d motor_torque(const CartesianModel &m, const CartesianState &s);
// Back-EMF Kv w per joint, V.
Eigen::Vector3d back_emf(const CartesianModel &m, const CartesianState &s);

} // namespace pfr::plant
