// Figure builders: a run trace -> the thesis' figures (Goodway 1987, Figs 4.1, 6.2-6.5).
// SPDX-License-Identifier: MIT
#include "pfr/report/figures.hpp"

#include "pfr/report/view3d.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>

namespace pfr::report {

namespace {

using run::Trace;
using run::Vec3;

constexpr const char *kAxisName[3] = {"X", "Y", "Z"};
constexpr double kMil = 1000.0;   // milli-inches per inch
constexpr double kMinSpan = 0.01; // in (or rad): a still axis is not stretched to full height

std::string run_title(const Trace &t, const Options &o) {
    if (!o.title.empty()) {
        return o.title;
    }
    return t.name.empty() ? std::string("run") : t.name;
}

std::vector<double> times(const Trace &t) {
    std::vector<double> v;
    v.reserve(t.samples.size());
    for (const auto &s : t.samples) {
        v.push_back(s.t);
    }
    return v;
}

// The three components of a Vec3 field of every sample, in one pass over the trace.
std::array<std::vector<double>, 3> xyz(const Trace &t, Vec3 run::TraceSample::*field) {
    std::array<std::vector<double>, 3> c;
    for (auto &v : c) {
        v.reserve(t.samples.size());
    }
    for (const auto &s : t.samples) {
        const Vec3 &v = s.*field;
        c[0].push_back(v[0]);
        c[1].push_back(v[1]);
        c[2].push_back(v[2]);
    }
    return c;
}

// The time span shown on every time axis: the samples, else the advances.
bool time_span(const Trace &t, double &lo, double &hi) {
    lo = INFINITY;
    hi = -INFINITY;
    for (const auto &s : t.samples) {
        if (std::isfinite(s.t)) {
            lo = std::min(lo, s.t);
            hi = std::max(hi, s.t);
        }
    }
    if (!(lo <= hi)) {
        for (const auto &a : t.advances) {
            if (std::isfinite(a.t)) {
                lo = std::min(lo, a.t);
                hi = std::max(hi, a.t);
            }
        }
    }
    return lo < hi;
}

void share_time_axis(Axes &ax, const Trace &t) {
    double lo = 0.0;
    double hi = 0.0;
    if (time_span(t, lo, hi)) {
        ax.set_xlim(lo, hi);
    }
    ax.set_xpad(0.0);
}

Style line(Color c, double width = 3.0, Dash d = Dash::solid) {
    Style s;
    s.color = c;
    s.width = width;
    s.dash = d;
    return s;
}

Style marker(Color c, Marker m, double size = 14.0) {
    Style s;
    s.color = c;
    s.line = false;
    s.marker = m;
    s.marker_size = size;
    return s;
}

Style desired_style() {
    return line(okabe_ito::black, 1.5, Dash::dashed);
}

Style start_style() {
    Style s = marker(okabe_ito::bluish_green, Marker::circle, 22.0);
    s.marker_filled = false;
    return s;
}
Style end_style() {
    return marker(okabe_ito::vermillion, Marker::square, 12.0);
}

// First and last sample with a finite tip, as start / end markers (in the panel's legend if
// `legend`).
void start_end_markers(Axes &ax, const std::vector<double> &x, const std::vector<double> &y,
                       bool legend = true) {
    const size_t n = std::min(x.size(), y.size());
    size_t first = n;
    size_t last = n;
    for (size_t i = 0; i < n; ++i) {
        if (std::isfinite(x[i]) && std::isfinite(y[i])) {
            first = first == n ? i : first;
            last = i;
        }
    }
    if (first == n) {
        return;
    }
    ax.plot({x[first]}, {y[first]}, start_style(), "start").in_legend = legend;
    ax.plot({x[last]}, {y[last]}, end_style(), "end").in_legend = legend;
}

// Locale-independent number text: `general` significant digits, or `fixed` decimals.
std::string num(double v, int digits, bool fixed = false) {
    char buf[64];
    const auto res =
        std::to_chars(buf, buf + sizeof buf, v,
                      fixed ? std::chars_format::fixed : std::chars_format::general, digits);
    return std::string(buf, res.ptr);
}

// How the time response and path error figures name and scale the three coordinates: the tip
// (X, Y, Z in inches, errors in mil) or the joints (q1, q2, q3 in motor radians, errors in mrad).
struct Coords {
    std::array<const char *, 3> name;
    const char *unit;            // of a position
    const char *err_unit;        // of a path error: 1/1000 of `unit`
    const char *actual;          // what is measured: "tip", "joint"
    const char *title;           // after "<run>: X, Y and Z " + "time response" / "path error"
    Vec3 run::TraceSample::*pos; // actual position
    Vec3 run::TraceSample::*ref; // reference the firmware applied
    Vec3 run::Advance::*want;    // waypoint
    Vec3 run::Advance::*got;     // actual position at the advance
    double Options::*tolerance;  // +- guide, in `unit`
};
constexpr Coords kTip{{"X", "Y", "Z"},
                      "in",
                      "mil",
                      "tip",
                      "",
                      &run::TraceSample::tip_in,
                      &run::TraceSample::ref_in,
                      &run::Advance::waypoint_in,
                      &run::Advance::tip_in,
                      &Options::tolerance_in};
constexpr Coords kJoint{{"q1", "q2", "q3"},
                        "rad",
                        "mrad",
                        "joint",
                        " (radians)",
                        &run::TraceSample::joint_q,
                        &run::TraceSample::ref_q,
                        &run::Advance::waypoint_q,
                        &run::Advance::joint_q,
                        &Options::tolerance_rad};

std::string axes_title(const Coords &c) {
    return std::string(c.name[0]) + ", " + c.name[1] + " and " + c.name[2];
}

Figure time_response(const Trace &t, const Options &o, const Coords &c) {
    Figure fig(o.width, o.height);
    fig.set_title(run_title(t, o) + ": " + axes_title(c) + " time response" + c.title);
    fig.set_grid(3, 1);
    const std::vector<double> ts = times(t);
    const std::string actual = std::string(" actual (") + c.actual + ")";
    for (size_t a = 0; a < 3; ++a) {
        fig.add_legend_entry(c.name[a] + actual, line(axis_color(a), 4.0));
    }
    fig.add_legend_entry("desired (waypoint reference)", desired_style());
    auto pos = xyz(t, c.pos);
    auto ref = xyz(t, c.ref);
    for (size_t a = 0; a < 3; ++a) {
        Axes &ax = fig.add_axes(static_cast<int>(a), 0);
        ax.set_name(c.name[a]);
        ax.plot(ts, std::move(pos[a]), line(axis_color(a), 4.0), c.name[a] + actual);
        ax.plot(ts, std::move(ref[a]), desired_style(),
                std::string(c.name[a]) + " desired (waypoint ref)");
        ax.set_legend(LegendLoc::none);
        ax.set_ylabel(std::string(c.name[a]) + " (" + c.unit + ")");
        ax.set_y_min_span(kMinSpan);
        share_time_axis(ax, t);
        ax.set_xlabel("time (s)");
        ax.set_x_tick_labels(a == 2);
    }
    return fig;
}

// The thesis' path error (CERR) in panel `ax`: waypoint minus actual at each advance, per
// coordinate, in 1/1000 of the unit, with the +- tolerance guides. Returns the tolerance text
// ("1 mil"; empty: no tolerance).
std::string advance_error_panel(Axes &ax, const Trace &t, const Options &o, const Coords &c) {
    const double tol_v = o.*c.tolerance;
    const bool tol = std::isfinite(tol_v) && tol_v > 0.0;
    const std::string tol_text = tol ? num(tol_v * kMil, 3) + " " + c.err_unit : std::string();
    ax.set_title(std::string("at each waypoint advance: waypoint - ") + c.actual);
    std::vector<double> ta;
    for (const auto &a : t.advances) {
        ta.push_back(a.t);
    }
    const bool sparse = t.advances.size() <= 160;
    for (size_t a = 0; a < 3; ++a) {
        std::vector<double> e;
        for (const auto &adv : t.advances) {
            e.push_back(((adv.*c.want)[a] - (adv.*c.got)[a]) * kMil);
        }
        Style st = line(axis_color(a), 2.5);
        if (sparse) {
            st.marker = a == 0 ? Marker::circle : a == 1 ? Marker::square : Marker::triangle;
            st.marker_size = 10.0;
        }
        ax.plot(ta, std::move(e), st, c.name[a]);
    }
    if (tol) {
        ax.hline(tol_v * kMil, line(okabe_ito::black, 2.0, Dash::dotted),
                 "tolerance \u00b1" + tol_text);
        ax.hline(-tol_v * kMil, line(okabe_ito::black, 2.0, Dash::dotted),
                 "tolerance \u2212" + tol_text)
            .in_legend = false;
    }
    ax.set_ylabel(std::string("error (") + c.err_unit + ")");
    ax.set_xlabel("time (s)");
    share_time_axis(ax, t);
    return tol_text;
}

} // namespace

// ---------------------------------------------------------------------------------------------

Figure time_response_figure(const Trace &t, const Options &o) {
    return time_response(t, o, kTip);
}

Figure joint_time_response_figure(const Trace &t, const Options &o) {
    return time_response(t, o, kJoint);
}

namespace {

// Styles of a chattering signal: every tick thin and faint, its running mean bold on top.
Style raw_style(Color c) {
    return line(lighten(c, 0.62), 1.0);
}
Style mean_style(Color c) {
    return line(c, 3.0);
}
Style curve_style() {
    return line(okabe_ito::black, 2.0, Dash::dashed);
}
const char *const kCurveLabel = "switching curve X\u2032 = A\u00b7K\u2081\u00b7\u221a|E|";

// The switching curve into each waypoint of a STEP run along axis a, tip inches and in/s: from
// the point before it (the start, or the previous waypoint) to it, denser near the waypoint where
// the curve is steep; NaN between waypoints (a gap).
void switching_curves(const Trace &t, const ServoCurves &sc, size_t a, std::vector<double> &x,
                      std::vector<double> &v) {
    constexpr int kPoints = 160;
    double from = t.start_in[a];
    for (const Vec3 &w : t.waypoints_in) {
        const double to = w[a];
        if (std::isfinite(from) && std::isfinite(to) && from != to) {
            for (int i = 0; i <= kPoints; ++i) {
                const double u = 1.0 - static_cast<double>(i) / kPoints;
                const double xi = to - (to - from) * u * u; // u = 1: from, u = 0: the waypoint
                x.push_back(xi);
                v.push_back(sc.tip_velocity(a, to - xi));
            }
            x.push_back(NAN);
            v.push_back(NAN);
        }
        from = to;
    }
}

} // namespace

Figure phase_plane_figure(const Trace &t, const Options &o) {
    Figure fig(o.width, o.height);
    fig.set_title(run_title(t, o) + ": X, Y and Z phase plane (actual tip)");
    fig.set_grid(1, 3);
    auto pos = xyz(t, &run::TraceSample::tip_in);
    auto vel = xyz(t, &run::TraceSample::tip_vel_in_s);
    const std::vector<double> ts = times(t);
    bool chatter = false;
    for (size_t a = 0; a < 3; ++a) {
        chatter = chatter || chatters(ts, vel[a]);
    }
    const bool curves = o.servo.drawable() && !t.joint_space_figures && !t.waypoints_in.empty() &&
                        t.waypoints_in.size() <= kMaxSwitchingCurveWaypoints;
    fig.add_legend_entry("start", start_style());
    fig.add_legend_entry("end", end_style());
    if (chatter) {
        fig.add_legend_entry("every tick", raw_style(okabe_ito::black));
        fig.add_legend_entry("mean over 20 ms", mean_style(okabe_ito::black));
    }
    if (curves) {
        fig.add_legend_entry(o.servo.ptos ? "PTOS curve (linear zone, then the parabola)"
                                          : kCurveLabel,
                             curve_style());
    }
    for (size_t a = 0; a < 3; ++a) {
        Axes &ax = fig.add_axes(0, static_cast<int>(a));
        start_end_markers(ax, pos[a], vel[a], false);
        const std::string name = std::string(kAxisName[a]) + " tip";
        if (chatter) {
            std::vector<double> mx = running_mean(ts, pos[a], kMeanWindowS);
            std::vector<double> mv = running_mean(ts, vel[a], kMeanWindowS);
            ax.plot(std::move(pos[a]), std::move(vel[a]), raw_style(axis_color(a)),
                    name + " (every tick)")
                .z_order = -2;
            ax.plot(std::move(mx), std::move(mv), mean_style(axis_color(a)),
                    name + " (mean over 20 ms)")
                .z_order = -1;
        } else {
            ax.plot(std::move(pos[a]), std::move(vel[a]), line(axis_color(a), 2.5), name).z_order =
                -1; // under the start / end markers
        }
        if (curves) {
            std::vector<double> cx;
            std::vector<double> cv;
            switching_curves(t, o.servo, a, cx, cv);
            ax.plot(std::move(cx), std::move(cv), curve_style(),
                    std::string(kAxisName[a]) + " switching curve");
        }
        ax.set_legend(LegendLoc::none);
        ax.set_title(std::string(kAxisName[a]) + " axis");
        ax.set_xlabel(std::string(kAxisName[a]) + " position (in)");
        if (a == 0) {
            ax.set_ylabel("velocity (in/s)");
        }
        ax.set_x_min_span(kMinSpan);
        ax.set_y_min_span(0.1);
    }
    if (curves && o.servo.ptos) {
        std::string note = "PTOS curve into each waypoint: alpha = ";
        for (size_t a = 0; a < 3; ++a) {
            note += (a ? " / " : "") + num(o.servo.alpha[a], 3);
        }
        note += ", omega = ";
        for (size_t a = 0; a < 3; ++a) {
            note += (a ? " / " : "") + num(o.servo.omega[a], 4);
        }
        note += " rad/s (braking at alpha\u00b7KM\u00b7VSAT)";
        fig.set_note(note);
    } else if (curves) {
        std::string note = "switching curve into each waypoint: A\u00b7K\u2081 = ";
        for (size_t a = 0; a < 3; ++a) {
            note += (a ? " / " : "") + num(o.servo.a_k1(a), 4);
        }
        note += " \u221arad/s (A = \u221a(2\u00b7KM\u00b7VSAT)), K = ";
        for (size_t a = 0; a < 3; ++a) {
            note += (a ? " / " : "") + num(o.servo.k[a], 3);
        }
        if (o.servo.adapt_km) {
            note += " (configured KM; the run adapts it)";
        }
        fig.set_note(note);
    } else if (chatter) {
        fig.set_note("faint: every tick; bold: running mean over 20 ms of position and velocity");
    }
    return fig;
}

Figure plane_figure(const Trace &t, Plane plane, const Options &o) {
    const size_t i = plane == Plane::yz ? 1 : 0;
    const size_t j = plane == Plane::xy ? 1 : 2;
    const std::string name = std::string(kAxisName[i]) + kAxisName[j];
    Figure fig(o.width, o.height);
    fig.set_title(run_title(t, o) + ": " + name + " plane projection");
    Axes &ax = fig.add_axes();
    ax.set_name(name + " plane");
    std::vector<double> dx;
    std::vector<double> dy;
    for (const Vec3 &w : t.waypoints_in) {
        dx.push_back(w[i]);
        dy.push_back(w[j]);
    }
    auto tip = xyz(t, &run::TraceSample::tip_in);
    std::vector<double> x = std::move(tip[i]);
    std::vector<double> y = std::move(tip[j]);
    ax.plot(x, y, line(okabe_ito::blue, 4.5), "actual tip");
    ax.plot(dx, dy, desired_style(), "desired path");
    start_end_markers(ax, x, y);
    ax.set_xlabel(std::string(kAxisName[i]) + " (in)");
    ax.set_ylabel(std::string(kAxisName[j]) + " (in)");
    ax.set_equal_scale(true);
    ax.set_x_min_span(kMinSpan);
    ax.set_y_min_span(kMinSpan);
    return fig;
}

Figure path_error_figure(const Trace &t, const Options &o) {
    Figure fig(o.width, o.height);
    fig.set_title(run_title(t, o) + ": X, Y and Z path error");
    fig.set_grid(2, 1);
    Axes &top = fig.add_axes(0, 0);
    const std::string tol_mil = advance_error_panel(top, t, o, kTip);
    const bool tol = !tol_mil.empty();
    top.set_x_tick_labels(false);

    Axes &bot = fig.add_axes(1, 0);
    bot.set_title("distance from the tip to the desired path");
    std::vector<double> d = tip_path_distances(t);
    for (double &v : d) {
        v *= kMil;
    }
    const std::vector<double> ts = times(t);
    if (chatters(ts, d)) {
        std::vector<double> m = running_mean(ts, d, kMeanWindowS);
        bot.plot(ts, std::move(d), raw_style(okabe_ito::reddish_purple), "distance (every tick)")
            .z_order = -1;
        bot.plot(ts, std::move(m), mean_style(okabe_ito::reddish_purple),
                 "distance (mean over 20 ms)");
    } else {
        bot.plot(ts, std::move(d), line(okabe_ito::reddish_purple, 2.5), "distance");
    }
    if (tol) {
        bot.hline(o.tolerance_in * kMil, line(okabe_ito::black, 2.0, Dash::dotted),
                  "tolerance " + tol_mil);
    }
    bot.set_ylabel("distance (mil)");
    bot.set_xlabel("time (s)");
    share_time_axis(bot, t);
    fig.set_note("1 mil = 0.001 in");
    return fig;
}

Figure joint_path_error_figure(const Trace &t, const Options &o) {
    Figure fig(o.width, o.height);
    fig.set_title(run_title(t, o) + ": " + axes_title(kJoint) + " path error (milli-radians)");
    advance_error_panel(fig.add_axes(), t, o, kJoint);
    fig.set_note("1 mrad = 0.001 rad at the motor");
    return fig;
}

namespace {

std::vector<Point3> sample_tips(const Trace &t) {
    std::vector<Point3> tip;
    tip.reserve(t.samples.size());
    for (const auto &s : t.samples) {
        tip.push_back(s.tip_in);
    }
    return tip;
}

// What a cube view shows: one path, solid, with its projections on the floor and the walls, and
// optionally a desired path, dashed, under it.
struct CubePaths {
    std::string title;        // after "<run>: "
    std::vector<Point3> path; // inches
    std::string label;        // its legend entry ("actual tip")
    std::string short_name;   // in its projections' names ("tip")
    const std::vector<Point3> *desired = nullptr;
};

// ROBCOMP1's view: the cube, its walls with grids, the paths and the projections.
Figure cube_view(const Trace &t, const Options &o, CubePaths paths) {
    Figure fig(o.width, o.height);
    fig.set_title(run_title(t, o) + ": " + paths.title);
    fig.set_csv_3d_columns("x (in),y (in),z (in)");
    Axes &ax = fig.add_axes();
    ax.set_name("3-D view");
    ax.set_frame(false);
    ax.set_equal_scale(true);

    // The box: ROBCOMP1's unit cube (GRAF3D 0..1 on each axis), grown to nice bounds only when
    // the path leaves it by more than 2 % (an overshoot of a few mil does not resize the cube).
    View3D view;
    view.azimuth_deg = o.azimuth_deg;
    view.elevation_deg = o.elevation_deg;
    double step[3] = {0.2, 0.2, 0.2};
    for (int k = 0; k < 3; ++k) {
        double dlo = INFINITY;
        double dhi = -INFINITY;
        auto take = [&](const Vec3 &p) {
            if (std::isfinite(p[k])) {
                dlo = std::min(dlo, p[k]);
                dhi = std::max(dhi, p[k]);
            }
        };
        for (const Point3 &p : paths.path) {
            take(p);
        }
        if (paths.desired != nullptr) {
            for (const Point3 &p : *paths.desired) {
                take(p);
            }
        }
        const double lo = dlo < -0.02 ? dlo : 0.0;
        const double hi = dhi > 1.02 ? dhi : 1.0;
        step[k] = nice_ticks({lo, hi}, 5).step;
        view.lo[k] = std::floor(lo / step[k] + 1e-9) * step[k];
        view.hi[k] = std::ceil(hi / step[k] - 1e-9) * step[k];
    }
    const Point3 L = view.lo;
    const Point3 H = view.hi;
    const Point3 c000{L[0], L[1], L[2]}, c100{H[0], L[1], L[2]}, c010{L[0], H[1], L[2]},
        c110{H[0], H[1], L[2]}, c001{L[0], L[1], H[2]}, c101{H[0], L[1], H[2]},
        c011{L[0], H[1], H[2]}, c111{H[0], H[1], H[2]};
    // The projection is linear in the box coordinates: origin corner plus one screen vector per
    // box edge (so 10^5 points cost no trigonometry).
    const auto q0 = view.project(c000);
    const auto qx = view.project(c100);
    const auto qy = view.project(c010);
    const auto qz = view.project(c001);
    const double ex[2] = {qx[0] - q0[0], qx[1] - q0[1]};
    const double ey[2] = {qy[0] - q0[0], qy[1] - q0[1]};
    const double ez[2] = {qz[0] - q0[0], qz[1] - q0[1]};
    auto project = [&](const Point3 &p) -> std::array<double, 2> {
        const double n0 = (p[0] - L[0]) / (H[0] - L[0]);
        const double n1 = (p[1] - L[1]) / (H[1] - L[1]);
        const double n2 = (p[2] - L[2]) / (H[2] - L[2]);
        return {q0[0] + n0 * ex[0] + n1 * ey[0] + n2 * ez[0],
                q0[1] + n0 * ex[1] + n1 * ey[1] + n2 * ez[1]};
    };

    auto proj_series = [&](std::vector<Point3> pts, const Style &st, std::string label,
                           bool csv) -> Series & {
        std::vector<double> u;
        std::vector<double> v;
        u.reserve(pts.size());
        v.reserve(pts.size());
        for (const Point3 &p : pts) {
            const bool ok = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
            const auto q = project(p);
            u.push_back(ok ? q[0] : NAN);
            v.push_back(ok ? q[1] : NAN);
        }
        Series &s = ax.plot(std::move(u), std::move(v), st, std::move(label));
        s.in_csv = csv;
        if (csv) {
            s.source = std::move(pts);
        }
        return s;
    };
    auto seg = [&](Point3 a, Point3 b, const Style &st) { proj_series({a, b}, st, {}, false); };

    // Walls: floor z = lo, back wall y = hi, side wall x = hi; grid at the ticks (like GRAF).
    const Style grid = line(kGrid, 1.5);
    const Ticks tx = ticks_with_step({L[0], H[0]}, step[0]);
    const Ticks ty = ticks_with_step({L[1], H[1]}, step[1]);
    const Ticks tz = ticks_with_step({L[2], H[2]}, step[2]);
    for (double x : tx.values) {
        seg({x, L[1], L[2]}, {x, H[1], L[2]}, grid);
        seg({x, H[1], L[2]}, {x, H[1], H[2]}, grid);
    }
    for (double y : ty.values) {
        seg({L[0], y, L[2]}, {H[0], y, L[2]}, grid);
        seg({H[0], y, L[2]}, {H[0], y, H[2]}, grid);
    }
    for (double z : tz.values) {
        seg({L[0], H[1], z}, {H[0], H[1], z}, grid);
        seg({H[0], L[1], z}, {H[0], H[1], z}, grid);
    }
    const Style edge = line(kFrame, 2.0);
    for (auto [a, b] : {std::pair{c000, c100},
                        {c100, c110},
                        {c110, c010},
                        {c010, c000},
                        {c010, c011},
                        {c011, c111},
                        {c111, c110},
                        {c100, c101},
                        {c101, c111}}) {
        seg(a, b, edge);
    }
    // The three edges nearest the viewer, dashed: they are in front of the data.
    const Style front = line(kMuted, 1.5, Dash::dashed);
    for (auto [a, b] : {std::pair{c000, c001}, {c001, c101}, {c001, c011}}) {
        seg(a, b, front);
    }

    // Data: the path over the desired path over the projections.
    std::vector<Point3> tip = std::move(paths.path);
    std::vector<Point3> floor_p = tip;
    std::vector<Point3> back_p = tip;
    std::vector<Point3> side_p = tip;
    for (size_t k = 0; k < tip.size(); ++k) {
        floor_p[k][2] = L[2];
        back_p[k][1] = H[1];
        side_p[k][0] = H[0];
    }
    std::vector<Point3> ends; // first and last finite tip position
    for (const Point3 &p : tip) {
        if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) {
            if (ends.empty()) {
                ends = {p, p};
            }
            ends[1] = p;
        }
    }
    const Style proj = line(okabe_ito::sky_blue, 2.5);
    proj_series(std::move(tip), line(okabe_ito::blue, 5.0), std::move(paths.label), true);
    if (paths.desired != nullptr) {
        // On top of the tip, thin and dashed: where the tip follows it closely (everywhere, on a
        // good run) the wider blue shows on both sides and between the dashes; drawn under, the
        // desired path would be hidden.
        proj_series(*paths.desired, line(okabe_ito::black, 2.0, Dash::dashed), "desired path", true)
            .z_order = 1;
    }
    const std::string &pn = paths.short_name;
    for (auto [pts, name] : {std::pair{&floor_p, " on the floor (XY)"},
                             {&back_p, " on the back wall (XZ)"},
                             {&side_p, " on the side wall (YZ)"}}) {
        Series &sp = proj_series(std::move(*pts), proj, pn + name, true);
        sp.in_legend = false;
        sp.z_order = -2; // under the paths
    }
    ax.plot({}, {}, proj, pn + " projected on floor and walls").in_csv = false;
    if (!ends.empty()) {
        proj_series({ends[0]}, start_style(), "start", true).z_order = 2;
        proj_series({ends[1]}, end_style(), "end", true).z_order = 2;
    }
    // Tick labels along three outer edges, pushed away from the cube's middle on screen.
    const auto centre = project({(L[0] + H[0]) / 2, (L[1] + H[1]) / 2, (L[2] + H[2]) / 2});
    auto edge_labels = [&](Point3 a, Point3 b, int axis, const Ticks &tk, bool skip_lo,
                           const char *name) {
        const auto pa = project(a);
        const auto pb = project(b);
        double nu = -(pb[1] - pa[1]);
        double nv = pb[0] - pa[0];
        const double mu = (pa[0] + pb[0]) / 2 - centre[0];
        const double mv = (pa[1] + pb[1]) / 2 - centre[1];
        if (nu * mu + nv * mv < 0) {
            nu = -nu;
            nv = -nv;
        }
        const double len = std::hypot(nu, nv);
        if (len == 0.0) {
            return;
        }
        nu /= len;
        nv /= len;
        const HAlign h = nu < -0.35 ? HAlign::right : nu > 0.35 ? HAlign::left : HAlign::center;
        const VAlign v = nv > 0.35 ? VAlign::bottom : nv < -0.35 ? VAlign::top : VAlign::middle;
        for (double val : tk.values) {
            if (skip_lo && val == tk.values.front()) {
                continue;
            }
            Point3 p = a;
            p[axis] = val;
            const auto q = project(p);
            ax.text({q[0] + 0.045 * nu, q[1] + 0.045 * nv, format_tick(val, tk), kText, h, v, 1.0});
        }
        if (axis == 2) { // the vertical edge: its name on top
            const auto q = project(b);
            ax.text({q[0], q[1] + 0.06, std::string(name) + " (in)", kText, HAlign::center,
                     VAlign::bottom, 1.1});
            return;
        }
        Point3 mid = a;
        mid[axis] = (L[axis] + H[axis]) / 2;
        const auto q = project(mid);
        ax.text({q[0] + 0.2 * nu, q[1] + 0.2 * nv, std::string(name) + " (in)", kText, h, v, 1.1});
    };
    edge_labels(c000, c100, 0, tx, false, "X");
    edge_labels(c000, c010, 1, ty, true, "Y"); // the origin is labelled on X
    edge_labels(c010, c011, 2, tz, false, "Z");

    // Screen limits: the cube's outline plus room for the labels.
    double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
    for (const Point3 &c : {c000, c100, c010, c110, c001, c101, c011, c111}) {
        const auto q = project(c);
        u0 = std::min(u0, q[0]);
        u1 = std::max(u1, q[0]);
        v0 = std::min(v0, q[1]);
        v1 = std::max(v1, q[1]);
    }
    ax.set_xlim(u0 - 0.24, u1 + 0.24);
    ax.set_ylim(v0 - 0.24, v1 + 0.14);
    fig.set_note("orthographic view from azimuth " + num(view.azimuth_deg, 0, true) +
                 " deg, elevation " + num(view.elevation_deg, 0, true) + " deg; box " +
                 num(L[0], 6) + ".." + num(H[0], 6) + " x " + num(L[1], 6) + ".." + num(H[1], 6) +
                 " x " + num(L[2], 6) + ".." + num(H[2], 6) + " in");
    return fig;
}

} // namespace

Figure view3d_figure(const Trace &t, const Options &o) {
    return cube_view(t, o,
                     {"3-D path trajectory", sample_tips(t), "actual tip", "tip", &t.waypoints_in});
}

Figure view3d_path_figure(const Trace &t, PathKind which, const Options &o) {
    switch (which) {
    case PathKind::original:
        return cube_view(t, o,
                         {"original path in 3-D", t.path_in.empty() ? t.waypoints_in : t.path_in,
                          "original path (as generated)", "path"});
    case PathKind::direct:
        return cube_view(t, o,
                         {"direct conversion path in 3-D", t.waypoints_in,
                          "direct conversion (tip -> joints -> tip)", "path"});
    case PathKind::simulated:
        break;
    }
    return cube_view(t, o,
                     {"simulated conversion path in 3-D", sample_tips(t),
                      "simulated joints converted to the tip", "tip"});
}

namespace {
// The running mean m (over window w, at every tick) sampled once per window, at the tick nearest
// the middle of each w-long block from the first tick: the block means, each independent of the
// next, so the line shows the drive's trend rather than the running mean's tick-to-tick jitter.
void block_means(const std::vector<double> &ts, const std::vector<double> &m, double w,
                 std::vector<double> &bx, std::vector<double> &by) {
    const size_t n = std::min(ts.size(), m.size());
    double t0 = NAN;
    for (size_t i = 0; i < n; ++i) {
        if (std::isfinite(ts[i])) {
            t0 = ts[i];
            break;
        }
    }
    if (!std::isfinite(t0)) {
        return;
    }
    double next = t0 + w / 2; // centre of the first block
    for (size_t i = 0; i < n; ++i) {
        if (!std::isfinite(ts[i]) || ts[i] < next) {
            continue;
        }
        // ts[i] is the first tick at or after the centre: take it or the one before, whichever
        // is nearer.
        size_t k = i;
        if (i > 0 && std::isfinite(ts[i - 1]) && next - ts[i - 1] < ts[i] - next) {
            k = i - 1;
        }
        bx.push_back(ts[k]);
        by.push_back(m[k]);
        while (next <= ts[i]) {
            next += w;
        }
    }
}

// The time of the advance with the largest path error (the figure's zoom), else mid-run.
double zoom_centre(const Trace &t) {
    double best = -1.0;
    double at = NAN;
    for (const auto &a : t.advances) {
        const double e = std::hypot(a.waypoint_in[0] - a.tip_in[0], a.waypoint_in[1] - a.tip_in[1],
                                    a.waypoint_in[2] - a.tip_in[2]);
        if (std::isfinite(e) && e > best) {
            best = e;
            at = a.t;
        }
    }
    double lo = 0.0;
    double hi = 0.0;
    if (!std::isfinite(at) && time_span(t, lo, hi)) {
        at = (lo + hi) / 2;
    }
    return at;
}
} // namespace

// The drive is bang-bang at +-VSAT nearly every tick, so the raw voltage and current over a whole
// run are solid bands. Rows: voltage and current as their means over 20 ms (the effective drive,
// each on its own scale), then the voltage tick by tick over 3 ms around the largest path error,
// where the switching shows. The note gives the peak |current|.
Figure drive_figure(const Trace &t, const Options &o) {
    constexpr double kZoomS = 3e-3;
    Figure fig(o.width, o.height);
    fig.set_title(run_title(t, o) + ": drive voltage and armature current");
    fig.set_grid(3, 3);
    const std::vector<double> ts = times(t);
    const double zc = zoom_centre(t);
    std::array<double, 3> peak_i{0, 0, 0};
    for (int row = 0; row < 3; ++row) {
        auto cols = xyz(t, row == 1 ? &run::TraceSample::current_a : &run::TraceSample::volt);
        if (row == 1) {
            for (size_t a = 0; a < 3; ++a) {
                for (double v : cols[a]) {
                    if (std::isfinite(v)) {
                        peak_i[a] = std::max(peak_i[a], std::fabs(v));
                    }
                }
            }
        }
        std::array<std::vector<double>, 3> ys;
        std::array<std::vector<double>, 3> xs;
        std::array<std::vector<double>, 3> bx; // block means: one per 20 ms
        std::array<std::vector<double>, 3> by;
        for (size_t a = 0; a < 3; ++a) {
            if (row < 2) {
                xs[a] = ts;
                ys[a] = running_mean(ts, cols[a], kMeanWindowS);
                block_means(ts, ys[a], kMeanWindowS, bx[a], by[a]);
            } else {
                for (size_t i = 0; i < ts.size() && i < cols[a].size(); ++i) {
                    if (std::fabs(ts[i] - zc) <= kZoomS / 2) {
                        xs[a].push_back(ts[i]);
                        ys[a].push_back(cols[a][i]);
                    }
                }
            }
        }
        // One y range per row, so the joints compare at a glance.
        double lo = INFINITY;
        double hi = -INFINITY;
        for (const auto &c : ys) {
            for (double v : c) {
                if (std::isfinite(v)) {
                    lo = std::min(lo, v);
                    hi = std::max(hi, v);
                }
            }
        }
        const Range r = lo <= hi ? padded_range(lo, hi, 0.05, row == 1 ? 0.01 : 0.1) : Range{};
        for (size_t a = 0; a < 3; ++a) {
            Axes &ax = fig.add_axes(row, static_cast<int>(a));
            const std::string joint = std::string(kAxisName[a]) + " joint";
            if (row < 2) {
                const std::string what = row == 0 ? "voltage" : "current";
                ax.set_name(joint + " " + what + ", mean over 20 ms");
                ax.plot(std::move(xs[a]), std::move(ys[a]), raw_style(axis_color(a)),
                        std::string(kAxisName[a]) + " " + what + " (running mean over 20 ms)")
                    .z_order = -1;
                ax.plot(std::move(bx[a]), std::move(by[a]), mean_style(axis_color(a)),
                        std::string(kAxisName[a]) + " " + what + " (mean of each 20 ms)");
                ax.hline(0.0, line(okabe_ito::black, 1.0, Dash::dashed), "zero").in_csv = false;
                share_time_axis(ax, t);
                if (row == 0) {
                    ax.set_x_tick_labels(false);
                } else {
                    ax.set_xlabel("time (s)");
                }
            } else {
                ax.set_name(joint + " voltage per tick, zoom");
                Style st = line(axis_color(a), 1.5);
                st.marker = Marker::circle;
                st.marker_size = 5.0;
                ax.plot(std::move(xs[a]), std::move(ys[a]), st,
                        std::string(kAxisName[a]) + " voltage per tick");
                if (std::isfinite(zc)) {
                    ax.set_xlim(zc - kZoomS / 2, zc + kZoomS / 2);
                }
                ax.set_xpad(0.0);
                ax.set_xlabel("time (s), zoom");
            }
            ax.set_legend(LegendLoc::none);
            if (lo <= hi) {
                ax.set_ylim(r.lo, r.hi);
            }
            if (row == 0) {
                ax.set_title(joint);
            }
            if (a == 0) {
                ax.set_ylabel(row == 0 ? "mean V" : row == 1 ? "mean A" : "V per tick");
            }
        }
    }
    fig.set_note("bold: mean of each 20 ms; faint: running 20 ms mean; zoom: 3 ms at the largest "
                 "path error, t = " +
                 num(zc, 4) + " s; peak |I| " + num(peak_i[0], 3) + " / " + num(peak_i[1], 3) +
                 " / " + num(peak_i[2], 3) + " A");
    return fig;
}

const std::vector<FigureSpec> &figure_specs() {
    static const std::vector<FigureSpec> specs{
        {"time_response", "X, Y and Z time response: desired (waypoint reference) and actual tip",
         time_response_figure},
        {"phase_plane", "Phase plane: tip velocity against position, per axis", phase_plane_figure},
        {"plane_xy", "XY plane projection: desired path and actual tip",
         [](const Trace &t, const Options &o) { return plane_figure(t, Plane::xy, o); }},
        {"plane_xz", "XZ plane projection: desired path and actual tip",
         [](const Trace &t, const Options &o) { return plane_figure(t, Plane::xz, o); }},
        {"plane_yz", "YZ plane projection: desired path and actual tip",
         [](const Trace &t, const Options &o) { return plane_figure(t, Plane::yz, o); }},
        {"path_error",
         "Path error: waypoint minus tip at each advance, and distance from tip to desired path",
         path_error_figure},
        {"view3d", "3-D view of the trajectory with its projections (after ROBCOMP1)",
         view3d_figure},
        {"drive", "Drive voltage and armature current per joint", drive_figure},
    };
    return specs;
}

namespace {
// Goodway 1987, Table 7.1 (a)-(e): the articulated arm's figures.
const std::vector<FigureSpec> &joint_space_specs() {
    static const std::vector<FigureSpec> specs{
        {"joint_time_response",
         "Table 7.1 (a) time response, joint radians: q1, q2 and q3 reference and actual joint",
         joint_time_response_figure},
        {"joint_path_error",
         "Table 7.1 (b) path error, joint milli-radians: waypoint minus joint at each advance",
         joint_path_error_figure},
        {"view3d_original", "Table 7.1 (c) original path in 3-D (as generated)",
         [](const Trace &t, const Options &o) {
             return view3d_path_figure(t, PathKind::original, o);
         }},
        {"view3d_direct",
         "Table 7.1 (d) direct conversion path in 3-D (tip to joints to tip, no simulation)",
         [](const Trace &t, const Options &o) {
             return view3d_path_figure(t, PathKind::direct, o);
         }},
        {"view3d_simulated",
         "Table 7.1 (e) simulated conversion path in 3-D (simulated joints converted to the tip)",
         [](const Trace &t, const Options &o) {
             return view3d_path_figure(t, PathKind::simulated, o);
         }},
    };
    return specs;
}
} // namespace

std::vector<FigureSpec> figure_specs(const Trace &t) {
    std::vector<FigureSpec> specs = figure_specs();
    if (t.joint_space_figures) {
        const std::vector<FigureSpec> &joint = joint_space_specs();
        specs.insert(specs.end(), joint.begin(), joint.end());
    }
    return specs;
}

// ---------------------------------------------------------------------------------------------
// Means, chatter, servo curves

std::vector<double> running_mean(const std::vector<double> &ts, const std::vector<double> &y,
                                 double w) {
    const size_t n = std::min(ts.size(), y.size());
    std::vector<double> sum(n + 1, 0.0);
    std::vector<size_t> cnt(n + 1, 0);
    for (size_t i = 0; i < n; ++i) {
        const bool ok = std::isfinite(y[i]);
        sum[i + 1] = sum[i] + (ok ? y[i] : 0.0);
        cnt[i + 1] = cnt[i] + (ok ? 1 : 0);
    }
    std::vector<double> out(n, NAN);
    size_t lo = 0;
    size_t hi = 0;
    for (size_t i = 0; i < n; ++i) {
        if (!std::isfinite(ts[i])) {
            continue;
        }
        while (lo < i && !(ts[lo] >= ts[i] - w / 2)) {
            ++lo;
        }
        hi = std::max(hi, i);
        while (hi + 1 < n && ts[hi + 1] <= ts[i] + w / 2) {
            ++hi;
        }
        const size_t c = cnt[hi + 1] - cnt[lo];
        if (c > 0) {
            out[i] = (sum[hi + 1] - sum[lo]) / static_cast<double>(c);
        }
    }
    return out;
}

bool chatters(const std::vector<double> &ts, const std::vector<double> &y) {
    const size_t n = std::min(ts.size(), y.size());
    double lo = INFINITY;
    double hi = -INFINITY;
    size_t reversals = 0;
    int last = 0;
    double prev = NAN;
    for (size_t i = 0; i < n; ++i) {
        if (!std::isfinite(y[i]) || !std::isfinite(ts[i])) {
            continue;
        }
        lo = std::min(lo, ts[i]);
        hi = std::max(hi, ts[i]);
        if (std::isfinite(prev) && y[i] != prev) {
            const int dir = y[i] > prev ? 1 : -1;
            reversals += (last != 0 && dir != last) ? 1 : 0;
            last = dir;
        }
        prev = y[i];
    }
    const double span = hi - lo;
    return span >= 5 * kMeanWindowS && static_cast<double>(reversals) >= 5.0 * span / kMeanWindowS;
}

double ServoCurves::a_k1(size_t j) const {
    if (j >= 3 || !(km[j] > 0) || !(vsat[j] > 0) || !(k1[j] > 0)) {
        return NAN;
    }
    return std::sqrt(2.0 * km[j] * vsat[j]) * k1[j];
}

double ServoCurves::tip_velocity(size_t j, double e_in) const {
    if (ptos) {
        if (j >= 3 || !(km[j] > 0) || !(vsat[j] > 0) || !(alpha[j] > 0) || !(omega[j] > 0) ||
            !(ro_in_per_rad > 0) || !std::isfinite(e_in)) {
            return NAN;
        }
        const double a = km[j] * vsat[j], h = std::sqrt(alpha[j] / 2.0);
        const double e = std::fabs(e_in) / ro_in_per_rad;
        const double yl = a / (omega[j] * omega[j]);
        const double f =
            e <= yl ? omega[j] * h * e : std::sqrt(2.0 * alpha[j] * a * e) - a * h / omega[j];
        return (e_in < 0 ? -1.0 : 1.0) * ro_in_per_rad * f;
    }
    const double ak1 = a_k1(j);
    if (!std::isfinite(ak1) || !(ro_in_per_rad > 0) || j >= 3 || !(k[j] > 0) ||
        !std::isfinite(e_in)) {
        return NAN;
    }
    const double mag = ro_in_per_rad * ak1 * std::sqrt(std::fabs(e_in) / ro_in_per_rad) / k[j];
    return e_in < 0 ? -mag : mag;
}

bool ServoCurves::drawable() const {
    for (size_t j = 0; j < 3; ++j) {
        if (!std::isfinite(tip_velocity(j, 1.0))) {
            return false;
        }
    }
    return step_excitation;
}

ServoCurves servo_from_options_json(const std::string &options_json) {
    ServoCurves c;
    const nlohmann::json j = nlohmann::json::parse(options_json, nullptr, false);
    if (!j.is_object()) {
        return c;
    }
    const auto q16 = [](const nlohmann::json &fw, const char *key, std::array<double, 3> &out) {
        const auto it = fw.find(key);
        if (it == fw.end() || !it->is_array() || it->size() != 3) {
            return;
        }
        for (size_t i = 0; i < 3; ++i) {
            if ((*it)[i].is_number()) {
                out[i] = (*it)[i].get<double>() / 65536.0;
            }
        }
    };
    const auto fw = j.find("firmware");
    if (fw != j.end() && fw->is_object()) {
        q16(*fw, "km_q16", c.km);
        q16(*fw, "vsat_q16", c.vsat);
        q16(*fw, "k1_q16", c.k1);
        q16(*fw, "k_q16", c.k);
        q16(*fw, "alpha_q16", c.alpha);
        q16(*fw, "omega_q16", c.omega);
        const auto pr = fw->find("profile");
        c.ptos = pr != fw->end() && pr->is_number_integer() && pr->get<int>() == 1;
    }
    const auto str = [&j](const char *key) {
        const auto it = j.find(key);
        return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
    };
    c.step_excitation = str("excitation") == "step";
    const auto ad = j.find("adapt_km");
    c.adapt_km = ad != j.end() && ad->is_boolean() && ad->get<bool>();
    const auto kin = j.find("kinematics");
    if (kin != j.end() && kin->is_object() && kin->value("type", std::string()) == "cartesian") {
        const auto ro = kin->find("ro_in_per_rad");
        if (ro != kin->end() && ro->is_number()) {
            c.ro_in_per_rad = ro->get<double>();
        }
    }
    return c;
}

// ---------------------------------------------------------------------------------------------
// Distance to the desired polyline

namespace {

double seg_dist2(const Vec3 &p, const Vec3 &a, const Vec3 &b) {
    const double d0 = b[0] - a[0], d1 = b[1] - a[1], d2 = b[2] - a[2];
    const double w0 = p[0] - a[0], w1 = p[1] - a[1], w2 = p[2] - a[2];
    const double dd = d0 * d0 + d1 * d1 + d2 * d2;
    double u = dd > 0.0 ? (w0 * d0 + w1 * d1 + w2 * d2) / dd : 0.0;
    u = std::clamp(u, 0.0, 1.0);
    const double e0 = w0 - u * d0, e1 = w1 - u * d1, e2 = w2 - u * d2;
    return e0 * e0 + e1 * e1 + e2 * e2;
}

bool finite3(const Vec3 &p) {
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// The path's segments (a lone point counts as a zero-length segment), non-finite vertices dropped.
std::vector<Vec3> clean_path(const std::vector<Vec3> &path) {
    std::vector<Vec3> v;
    for (const Vec3 &p : path) {
        if (finite3(p)) {
            v.push_back(p);
        }
    }
    if (v.size() == 1) {
        v.push_back(v[0]);
    }
    return v;
}

} // namespace

double distance_to_polyline(const std::vector<Vec3> &path, const Vec3 &p) {
    const std::vector<Vec3> v = clean_path(path);
    if (v.empty() || !finite3(p)) {
        return NAN;
    }
    double best = INFINITY;
    for (size_t i = 0; i + 1 < v.size(); ++i) {
        best = std::min(best, seg_dist2(p, v[i], v[i + 1]));
    }
    return std::sqrt(best);
}

std::vector<double> distances_to_polyline(const std::vector<Vec3> &path,
                                          const std::vector<Vec3> &pts) {
    std::vector<double> out(pts.size(), NAN);
    const std::vector<Vec3> v = clean_path(path);
    if (v.empty()) {
        return out;
    }
    const size_t nseg = v.size() - 1;
    constexpr size_t kBlock = 16;
    struct Block {
        size_t b, e;
        Vec3 lo, hi;
    };
    std::vector<Block> blocks;
    for (size_t b = 0; b < nseg; b += kBlock) {
        Block bl{b, std::min(nseg, b + kBlock), v[b], v[b]};
        for (size_t i = b; i <= bl.e; ++i) {
            for (int k = 0; k < 3; ++k) {
                bl.lo[k] = std::min(bl.lo[k], v[i][k]);
                bl.hi[k] = std::max(bl.hi[k], v[i][k]);
            }
        }
        blocks.push_back(bl);
    }
    size_t hint = 0;
    for (size_t n = 0; n < pts.size(); ++n) {
        const Vec3 &p = pts[n];
        if (!finite3(p)) {
            continue;
        }
        double best = INFINITY;
        size_t arg = hint;
        const size_t h0 = hint >= 4 ? hint - 4 : 0;
        const size_t h1 = std::min(nseg, hint + 5);
        for (size_t i = h0; i < h1; ++i) {
            const double d = seg_dist2(p, v[i], v[i + 1]);
            if (d < best) {
                best = d;
                arg = i;
            }
        }
        for (const Block &bl : blocks) {
            double bd = 0.0;
            for (int k = 0; k < 3; ++k) {
                const double e = std::max({bl.lo[k] - p[k], 0.0, p[k] - bl.hi[k]});
                bd += e * e;
            }
            // Skip only blocks clearly farther away: a segment on the box face can compute a hair
            // below the box distance, and the result must equal the brute-force minimum exactly.
            if (bd > best * (1.0 + 1e-9)) {
                continue;
            }
            for (size_t i = bl.b; i < bl.e; ++i) {
                const double d = seg_dist2(p, v[i], v[i + 1]);
                if (d < best) {
                    best = d;
                    arg = i;
                }
            }
        }
        hint = arg;
        out[n] = std::sqrt(best);
    }
    return out;
}

std::vector<double> tip_path_distances(const Trace &t) {
    if (!t.samples.empty() && t.path_distance_in.size() == t.samples.size()) {
        return t.path_distance_in;
    }
    std::vector<Vec3> tips;
    tips.reserve(t.samples.size());
    for (const auto &s : t.samples) {
        tips.push_back(s.tip_in);
    }
    // From the start: without it the move to the first waypoint counts as straying (the
    // sinusoid, which starts at (1, 0, 1): 60 mil at t = 0). An unknown (NaN) start is dropped.
    std::vector<Vec3> path{t.start_in};
    path.insert(path.end(), t.waypoints_in.begin(), t.waypoints_in.end());
    return distances_to_polyline(path, tips);
}

} // namespace pfr::report
