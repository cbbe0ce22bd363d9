// The thesis' figures from a run trace (time response, phase/plane views, path error, 3-D, drive;
// for the articulated arm also Table 7.1's joint-space and converted-path figures).
// SPDX-License-Identifier: MIT
#pragma once

#include "pfr/report/plot.hpp"
#include "pfr/run/trace.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace pfr::report {

// The servo's switching curves (Goodway 1987, Ch. III.B; firmware/core/servo.c): per joint the
// commanded velocity X' = sign(E) * A*K1*sqrt|E|, A = sqrt(2*KM*VSAT), E = R - C in motor rad,
// which the drive tracks as K*C' = X' (K: the velocity feedback gain). A run's values come from
// its options JSON (servo_from_options_json). The phase plane of a STEP run draws the curve into
// each waypoint when the tip is the joints scaled (cartesian: ro_in_per_rad) and the run has at
// most kMaxSwitchingCurveWaypoints waypoints (beyond that the curves would hide the path).
struct ServoCurves {
    std::array<double, 3> km{NAN, NAN, NAN};   // model KM, rad/s^2 per V, as configured
    std::array<double, 3> vsat{NAN, NAN, NAN}; // drive saturation VSAT, V
    std::array<double, 3> k1{NAN, NAN, NAN};   // switching-curve margin K1
    std::array<double, 3> k{NAN, NAN, NAN};    // velocity feedback gain K
    // The profile (firmware.profile: 0 thesis, 1 PTOS) and PTOS's decel fraction and linear-zone
    // natural frequency (rad/s): PTOS's curve is f(E) = omega*h*|E| within yl = KM*VSAT/omega^2,
    // else sqrt(2*alpha*KM*VSAT*|E|) - KM*VSAT*h/omega, h = sqrt(alpha/2) (servo.c, "PTOS").
    bool ptos = false;
    std::array<double, 3> alpha{NAN, NAN, NAN};
    std::array<double, 3> omega{NAN, NAN, NAN};
    // Tip inches per motor radian when the tip is the joints scaled (the cartesian robot); NaN
    // for a robot whose tip is not (no curve on the tip's phase plane).
    double ro_in_per_rad = NAN;
    bool step_excitation = false; // each waypoint applied as a STEP (a RAMP moves R: no curve)
    bool adapt_km = false;        // the firmware re-estimates KM: the curve is the configured KM's

    // A*K1 of joint j, rad^0.5/s; NaN when a value is missing or not positive.
    double a_k1(size_t j) const;
    // The velocity the tip follows on the curve at distance e_in (inches, signed, waypoint minus
    // tip) from the waypoint on joint j: ro * A*K1 * sqrt(|e| / ro) / K, signed like e; in/s.
    double tip_velocity(size_t j, double e_in) const;
    // Every value needed for the tip's curves is known.
    bool drawable() const;
};
inline constexpr size_t kMaxSwitchingCurveWaypoints = 10;

// The servo parameters of a run's options JSON (run_info_t.options_json, summary.json's
// "config"): firmware.{km,vsat,k1,k}_q16 (Q15.16 per joint), excitation, adapt_km, and
// ro_in_per_rad when kinematics.type is "cartesian". Missing or malformed values stay NaN/false.
ServoCurves servo_from_options_json(const std::string &options_json);

// The window of the running means drawn over chattering signals, s.
inline constexpr double kMeanWindowS = 20e-3;

struct Options {
    int width = Figure::kDefaultWidth; // every figure, pixels
    int height = Figure::kDefaultHeight;
    std::string title; // run title on every figure; empty: the trace name
    // Accuracy goal (e.g. the position method's VALMIN), inches: drawn as +- guides on the path
    // error figure. NaN: none.
    double tolerance_in = NAN;
    // The same goal per joint, motor radians (the position method's VALMIN): +- guides on the
    // joint path error figure. NaN: none.
    double tolerance_rad = NAN;
    // Viewpoint of the 3-D view, degrees (see View3D).
    double azimuth_deg = -125.0;
    double elevation_deg = 25.0;
    // Rows of the table in index.html (the run's configuration and summary figures), in order.
    std::vector<std::pair<std::string, std::string>> summary;
    // Links shown under the summary in index.html: (text, href), e.g. a related run's report.
    std::vector<std::pair<std::string, std::string>> links;
    // What index.html opens with: the verdict ("pass" or "fail"; empty: no verdict block), why
    // it failed, what to look at even when it passed, and the headline figures beneath it
    // (label, value as shown, e.g. "0.712 mil"), in order.
    std::string verdict;
    std::vector<std::string> verdict_reasons;
    std::vector<std::string> verdict_warnings;
    std::vector<std::pair<std::string, std::string>> headline;
    // The run's raw files, listed after the summary table: (text, href), e.g. run.lcmlog.
    std::vector<std::pair<std::string, std::string>> files;
    // The run's servo, for the switching curves on a STEP run's phase plane (default: unknown,
    // no curves).
    ServoCurves servo;
    int png_compression = 3; // zlib level 0..9; fixed, so the same input gives the same bytes
    bool write_csv = true;   // <stem>.csv beside each PNG: the points as drawn
    int threads = 2;         // figures rendered in parallel (output does not depend on it)
};

enum class Plane { xy, xz, yz };

// X, Y, Z against time: the reference the firmware applied (desired waypoints) and the actual tip.
Figure time_response_figure(const run::Trace &t, const Options &o = {});
// Tip velocity against tip position, one panel per axis. When the velocity chatters (a limit cycle
// of the bang-bang drive), the ticks are drawn thin and faint under their running mean over
// kMeanWindowS; on a STEP run (o.servo) each waypoint's switching curve.
Figure phase_plane_figure(const run::Trace &t, const Options &o = {});
// Desired path (the waypoint polyline) and actual tip in one coordinate plane, equal axis scales.
Figure plane_figure(const run::Trace &t, Plane plane, const Options &o = {});
// Top: waypoint minus tip at each waypoint advance, per axis, milli-inches (the thesis' path
// error, CERR). Bottom: distance from the tip to the desired polyline at every sample, mil (when it
// chatters: thin and faint under its running mean over kMeanWindowS).
Figure path_error_figure(const run::Trace &t, const Options &o = {});
// ROBCOMP1's view: the trajectory in the (unit) cube with its projections on the floor and on the
// walls y = max (XZ) and x = max (YZ); orthographic, viewpoint from o.azimuth_deg/elevation_deg.
Figure view3d_figure(const run::Trace &t, const Options &o = {});
// Drive voltage and armature current per joint against time: 20 ms means (bold: one per 20 ms
// block; thin and faint: the running mean at every tick), and 3 ms of ticks at the worst error.
Figure drive_figure(const run::Trace &t, const Options &o = {});

// Joint space (Goodway 1987, Table 7.1; drawn when t.joint_space_figures):
// (a) q1, q2, q3 against time, radians: the reference (ref_q) and the actual joint (joint_q).
Figure joint_time_response_figure(const run::Trace &t, const Options &o = {});
// (b) waypoint_q - joint_q at each waypoint advance, per joint, milli-radians (+- o.tolerance_rad).
Figure joint_path_error_figure(const run::Trace &t, const Options &o = {});
// Which tip path a Table 7.1 3-D view shows.
enum class PathKind {
    original,  // (c) as generated: t.path_in (t.waypoints_in when path_in is empty)
    direct,    // (d) the direct conversion, tip -> joints -> tip without simulation: t.waypoints_in
    simulated, // (e) the simulated joints converted back to the tip: the samples' tip_in
};
// (c)-(e): that one path in the cube with its projections, as view3d_figure draws the tip.
Figure view3d_path_figure(const run::Trace &t, PathKind which, const Options &o = {});

// One figure render_all writes: <stem>.png (and <stem>.csv), captioned in index.html.
struct FigureSpec {
    std::string stem;
    std::string caption;
    std::function<Figure(const run::Trace &, const Options &)> build;
};
// The figures of every run, in tip coordinates: time_response, phase_plane, plane_xy, plane_xz,
// plane_yz, path_error, view3d, drive.
const std::vector<FigureSpec> &figure_specs();
// The figures of this run: figure_specs(), then, when t.joint_space_figures, Table 7.1's
// joint_time_response, joint_path_error, view3d_original, view3d_direct, view3d_simulated.
std::vector<FigureSpec> figure_specs(const run::Trace &t);

// The mean of the finite y over the samples whose time lies within +-w/2 of each sample's time
// (NaN where there is none): the running mean drawn over chattering signals.
std::vector<double> running_mean(const std::vector<double> &ts, const std::vector<double> &y,
                                 double w);
// True when y (sampled at times ts) chatters: its tick-to-tick change reverses sign at least five
// times per mean window on average (a limit cycle of the bang-bang drive; a smooth motion
// reverses a few times in all), over at least five mean windows (so the mean still shows the
// motion: a single 30 ms step is drawn tick by tick).
bool chatters(const std::vector<double> &ts, const std::vector<double> &y);

// Euclidean distance from p to the polyline through `path` (a single point: the distance to it;
// empty path or non-finite p: NaN).
double distance_to_polyline(const std::vector<run::Vec3> &path, const run::Vec3 &p);
// The same for many points, exactly equal to calling distance_to_polyline on each but fast for a
// path of hundreds of segments and a trace of 10^5 samples (segment blocks with bounding boxes,
// starting from the previous point's nearest segment).
std::vector<double> distances_to_polyline(const std::vector<run::Vec3> &path,
                                          const std::vector<run::Vec3> &pts);
// The distance from the tip to the desired path (the polyline through t.start_in, when known,
// and t.waypoints_in) at every sample, inches (NaN where the tip is not finite): the path error
// figure's lower panel and summary.json's peak/RMS path distance, so both report the same numbers.
// t.path_distance_in when it holds one value per sample (finish_run and pfr report fill it).
std::vector<double> tip_path_distances(const run::Trace &t);

} // namespace pfr::report
