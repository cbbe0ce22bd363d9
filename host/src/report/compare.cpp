// Several runs overlaid: tip paths per plane and the distance to the path over time.
// SPDX-License-Identifier: MIT
#include "pfr/report/compare.hpp"

#include <cmath>
#include <utility>

namespace pfr::report {

namespace {

constexpr double kMil = 1e3;

const char *plane_name(Plane p) {
    return p == Plane::xy ? "XY" : (p == Plane::xz ? "XZ" : "YZ");
}

std::pair<int, int> plane_axes(Plane p) {
    return p == Plane::xy ? std::pair{0, 1} : (p == Plane::xz ? std::pair{0, 2} : std::pair{1, 2});
}

const char *axis_letter(int a) {
    return a == 0 ? "X" : (a == 1 ? "Y" : "Z");
}

std::string title_of(const std::vector<ComparedRun> &runs) {
    std::string t;
    for (const auto &r : runs) {
        t += (t.empty() ? "" : " vs ") + r.label;
    }
    return t;
}

} // namespace

Figure compare_plane_figure(const std::vector<ComparedRun> &runs, Plane plane, const Options &o) {
    Figure fig(o.width, o.height);
    fig.set_title(title_of(runs) + ": " + plane_name(plane) + " plane");
    Axes &ax = fig.add_axes();
    const auto [h, v] = plane_axes(plane);
    ax.set_xlabel(std::string(axis_letter(h)) + " (in)");
    ax.set_ylabel(std::string(axis_letter(v)) + " (in)");
    ax.set_equal_scale(true);
    ax.set_grid(true);
    if (!runs.empty() && runs[0].trace != nullptr) {
        const run::Trace &t = *runs[0].trace;
        std::vector<double> x, y;
        if (std::isfinite(t.start_in[0])) {
            x.push_back(t.start_in[h]);
            y.push_back(t.start_in[v]);
        }
        for (const auto &w : t.waypoints_in) {
            x.push_back(w[h]);
            y.push_back(w[v]);
        }
        ax.plot(std::move(x), std::move(y), {okabe_ito::black, true, 1.5, Dash::dashed},
                "desired path (" + runs[0].label + ")")
            .z_order = 1; // on top: the tips are drawn wider beneath it
    }
    for (std::size_t i = 0; i < runs.size(); i++) {
        if (runs[i].trace == nullptr) {
            continue;
        }
        std::vector<double> x, y;
        for (const auto &s : runs[i].trace->samples) {
            x.push_back(s.tip_in[h]);
            y.push_back(s.tip_in[v]);
        }
        Style st{palette(i), true, runs.size() > 1 && i == 0 ? 5.0 : 2.5};
        ax.plot(std::move(x), std::move(y), st, runs[i].label + " tip");
    }
    ax.set_legend(LegendLoc::best);
    fig.set_note("the first run drawn widest, so a run on top of it shows as its centre line");
    return fig;
}

Figure compare_distance_figure(const std::vector<ComparedRun> &runs, const Options &o) {
    Figure fig(o.width, o.height);
    fig.set_title(title_of(runs) + ": distance from the tip to the desired path");
    Axes &ax = fig.add_axes();
    ax.set_xlabel("time (s)");
    ax.set_ylabel("distance (mil)");
    ax.set_grid(true);
    for (std::size_t i = 0; i < runs.size(); i++) {
        if (runs[i].trace == nullptr) {
            continue;
        }
        const run::Trace &t = *runs[i].trace;
        std::vector<double> ts;
        ts.reserve(t.samples.size());
        for (const auto &s : t.samples) {
            ts.push_back(s.t);
        }
        std::vector<double> d = tip_path_distances(t);
        for (double &x : d) {
            x *= kMil;
        }
        const Color c = palette(i);
        if (chatters(ts, d)) {
            std::vector<double> m = running_mean(ts, d, kMeanWindowS);
            ax.plot(ts, std::move(d), {lighten(c, 0.62), true, 1.0}, runs[i].label + ", every tick")
                .z_order = -2;
            ax.plot(std::move(ts), std::move(m), {c, true, 3.0},
                    runs[i].label + ", mean over 20 ms");
        } else {
            ax.plot(std::move(ts), std::move(d), {c, true, 2.5}, runs[i].label);
        }
    }
    if (std::isfinite(o.tolerance_in)) {
        char b[48];
        std::snprintf(b, sizeof b, "tolerance %g mil", o.tolerance_in * kMil);
        ax.hline(o.tolerance_in * kMil, {okabe_ito::black, true, 2.0, Dash::dotted}, b);
    }
    ax.set_legend(LegendLoc::best);
    fig.set_note("1 mil = 0.001 in");
    return fig;
}

} // namespace pfr::report
