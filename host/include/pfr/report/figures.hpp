// The thesis' figures from a run trace (time response, phase/plane views, path error, 3-D, drive).
// SPDX-License-Identifier: MIT
#pragma once

#include "pfr/report/plot.hpp"
#include "pfr/run/trace.hpp"

#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace pfr::report {

struct Options {
    int width = Figure::kDefaultWidth; // every figure, pixels
    int height = Figure::kDefaultHeight;
    std::string title; // run title on every figure; empty: the trace name
    // Accuracy goal (e.g. the position method's VALMIN), inches: drawn as +- guides on the path
    // error figure. NaN: none.
    double tolerance_in = NAN;
    // Viewpoint of the 3-D view, degrees (see View3D).
    double azimuth_deg = -125.0;
    double elevation_deg = 25.0;
    // Rows of the table in index.html (the run's configuration and summary figures), in order.
    std::vector<std::pair<std::string, std::string>> summary;
    int png_compression = 3; // zlib level 0..9; fixed, so the same input gives the same bytes
    bool write_csv = true;   // <stem>.csv beside each PNG: the points as drawn
    int threads = 2;         // figures rendered in parallel (output does not depend on it)
};

enum class Plane { xy, xz, yz };

// X, Y, Z against time: the reference the firmware applied (desired waypoints) and the actual tip.
Figure time_response_figure(const run::Trace &t, const Options &o = {});
// Tip velocity against tip position, one panel per axis.
Figure phase_plane_figure(const run::Trace &t, const Options &o = {});
// Desired path (the waypoint polyline) and actual tip in one coordinate plane, equal axis scales.
Figure plane_figure(const run::Trace &t, Plane plane, const Options &o = {});
// Top: waypoint minus tip at each waypoint advance, per axis, milli-inches (the thesis' path
// error, CERR). Bottom: distance from the tip to the desired polyline at every sample, mil.
Figure path_error_figure(const run::Trace &t, const Options &o = {});
// ROBCOMP1's view: the trajectory in the (unit) cube with its projections on the floor and on the
// walls y = max (XZ) and x = max (YZ); orthographic, viewpoint from o.azimuth_deg/elevation_deg.
Figure view3d_figure(const run::Trace &t, const Options &o = {});
// Drive voltage and armature current per joint against time.
Figure drive_figure(const run::Trace &t, const Options &o = {});

// One figure render_all writes: <stem>.png (and <stem>.csv), captioned in index.html.
struct FigureSpec {
    std::string stem;
    std::string caption;
    std::function<Figure(const run::Trace &, const Options &)> build;
};
// time_response, phase_plane, plane_xy, plane_xz, plane_yz, path_error, view3d, drive.
const std::vector<FigureSpec> &figure_specs();

// Euclidean distance from p to the polyline through `path` (a single point: the distance to it;
// empty path or non-finite p: NaN).
double distance_to_polyline(const std::vector<run::Vec3> &path, const run::Vec3 &p);
// The same for many points, exactly equal to calling distance_to_polyline on each but fast for a
// path of hundreds of segments and a trace of 10^5 samples (segment blocks with bounding boxes,
// starting from the previous point's nearest segment).
std::vector<double> distances_to_polyline(const std::vector<run::Vec3> &path,
                                          const std::vector<run::Vec3> &pts);

} // namespace pfr::report
