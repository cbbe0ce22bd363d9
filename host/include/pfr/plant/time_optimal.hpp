// Minimum-time rest-to-rest move of one DC motor joint under |V| <= VSAT: a bound for any servo.
// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "pfr/plant/cartesian.hpp"
#include "pfr/plant/dc_motor.hpp"

namespace pfr::plant {

// The plant is the armature-controlled motor of CartesianModel::Coeffs, third order and linear:
//   theta' = w
//   w'     = (Kt i - Bm w - TL) / J          J = the joint's total inertia JTOT
//   i'     = (V - Kv w - R i) / L            |V| <= VSAT
// Units: oz-in, A, V, rad, s. "Rest" is w = 0 with the current that holds TL: i_r = TL/Kt, drawn
// by V_r = R TL/Kt (|V_r| < VSAT is required). In deviations from that rest (u = V - V_r,
// i - i_r) the load disappears and the system is x' = A x + b u with u in [-VSAT - V_r,
// VSAT - V_r].
//
// Method. The eigenvalues of A are 0 and the two roots p1 <= p2 <= 0 of
//   L J s^2 + (R J + L Bm) s + (R Bm + Kt Kv) = 0,
// real iff (R J - L Bm)^2 >= 4 L J Kt Kv (checked at run time; complex poles are refused with
// kComplexPoles). Repeated real poles are accepted: Feldbaum's theorem needs real eigenvalues
// only, and the double pole at 0 of Kv = Bm = 0 is the double-integrator limit. (A, b) is
// controllable iff Kt > 0, so the system is normal, and Pontryagin's principle with Feldbaum's
// n-1 theorem (n = 3; Pontryagin et al. 1962, ch. III) makes the time-optimal control bang-bang
// with at most two switches, and unique: with s = sign(distance),
//
//    V  +s VSAT |------+                 +-----|
//               |      |                 |     |
//               0     t1                t2     T
//   -s VSAT            +-----------------+
//
// Any bang-bang control of that shape that meets the boundary conditions is extremal (the
// switching function b' exp(-A' t) l0, a sum of 1, exp(-p1 t), exp(-p2 t), can be made to vanish
// at t1 and t2 and has no other zero), hence it is the optimum. The three final-state equations
// theta(T) = distance, w(T) = 0, i(T) = i_r are solved for the interval lengths (t1, t2 - t1,
// T - t2) by damped Newton: a fraction-to-boundary step limit keeps every interval >= 0,
// backtracking on the scaled residual, at most 100 iterations. The start is the double
// integrator's t1 = sqrt(d/a), T = 2 t1 (a = Kt VSAT/(R J)) with the last interval (L/R) ln 2 (its
// exact length for Kv = Bm = 0); where that fails (moves far longer than the mechanical time
// constant under a heavy load, or far shorter than L/R), continuation in |d| takes over from a
// move short enough to be a triple integrator. Each constant-V interval is solved exactly: the
// unit step response from rest is a divided difference of exp over the poles {p1, p2, 0, 0}
// (closed form through phi-functions or, for |p1| t < 1, their series; no case split for p2 = 0,
// i.e. Kv = Bm = 0, or for p1 = p2), and the final state is the superposition
// u1 F(T) + (u2 - u1) F(T - t1) + (u1 - u2) F(T - t2), evaluated from the interval lengths so
// that a short last interval keeps its digits. The result is accepted only if the residuals are
// below 1e-10 max(1, |distance|) rad, 1e-10 max(1, |distance|/T) rad/s and 1e-10 max(1, VSAT/R) A
// (thesis arm: <= 2e-10 rad, 6e-9 rad/s, 1.6e-8 A; Newton ends ~1e-15 of those scales). Checked
// against RK4 on the plant (tests/plant/test_time_optimal.cpp) and, off-line, against Eigen's
// matrix exponential for 17,000 random motors to 1e-8. It fails, with kNoConvergence, only for
// moves beyond ~1e13 armature time constants L/R, whose last interval double precision cannot
// resolve.
enum class TimeOptimalStatus : int {
    kOk = 0,
    kBadInput = 1,      // a parameter is non-finite, out of range, or the load cannot be held
    kComplexPoles = 2,  // (R J - L Bm)^2 < 4 L J Kt Kv: the n-1 switching bound does not apply
    kNoConvergence = 3, // Newton failed from every start; message says how far it got
};

struct TimeOptimalMove {
    bool ok = false;
    TimeOptimalStatus status = TimeOptimalStatus::kBadInput;
    std::string message; // empty when ok; else "<field>: <why>" or what the solver reached
    double time_s = 0.0; // T, the minimum move time, s
    double t1_s = 0.0;   // first switch (+s VSAT -> -s VSAT), s from the start
    double t2_s = 0.0;   // second switch (-s VSAT -> +s VSAT), s from the start
    double peak_speed_rad_s = 0.0; // max |w| over [0, T], rad/s
    double peak_current_a = 0.0;   // max |i| over [0, T] (the actual current, i_r included), A
    int newton_iterations = 0;     // Newton steps in all (continuation included, if it ran)
};

// Minimum time of a move of `distance_rad` (rad, either sign, nonzero) from rest to rest for the
// motor `m` (m.j is ignored: `j_tot` is the joint's total inertia, oz-in-s^2/rad, > 0) with the
// drive limit `vsat` (V, > 0) and a constant load torque `load_torque` (oz-in, positive opposes
// positive motion, R |TL|/Kt < vsat). Never throws; a bad input gives ok = false, status
// kBadInput and a message naming the field ("distance_rad", "vsat", "j_tot", "load_torque",
// "motor.<field>"). Cost: ~35 us per call for the Table 4.2 steps (-O2, 3-5 Newton steps; most
// of the time goes to bisecting for the peaks), more when continuation is needed.
TimeOptimalMove time_optimal_move(const DcMotorParams &m, double j_tot, double vsat,
                                  double distance_rad, double load_torque = 0.0);

// The same for joint `joint` (0..2, X Y Z) of a cartesian model: model.motor(joint),
// model.j_tot()(joint) and, as TL, model.gravity_torque()(joint) (nonzero only on Z with gravity
// on). The model's disturbance profiles are ignored (they are not constant).
TimeOptimalMove time_optimal_move(const CartesianModel &model, int joint, double vsat,
                                  double distance_rad);

} // namespace pfr::plant
