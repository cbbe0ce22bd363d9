// Min/max-per-column and pixel-distance decimation of polylines for drawing.
// SPDX-License-Identifier: MIT
#include "pfr/report/decimate.hpp"

#include <algorithm>
#include <cmath>

namespace pfr::report {

bool is_monotone(const std::vector<double> &x) {
    double last = -INFINITY;
    for (double v : x) {
        if (!std::isfinite(v)) {
            continue;
        }
        if (v < last) {
            return false;
        }
        last = v;
    }
    return true;
}

namespace {

void minmax_run(const std::vector<double> &px, const std::vector<double> &py, size_t b, size_t e,
                std::vector<size_t> &out) {
    size_t i = b;
    while (i < e) {
        const double col = std::floor(px[i]);
        size_t first = i;
        size_t lo = i;
        size_t hi = i;
        size_t last = i;
        for (++i; i < e && std::floor(px[i]) == col; ++i) {
            if (py[i] < py[lo]) {
                lo = i;
            }
            if (py[i] > py[hi]) {
                hi = i;
            }
            last = i;
        }
        size_t keep[4] = {first, lo, hi, last};
        std::sort(keep, keep + 4);
        for (size_t k = 0; k < 4; ++k) {
            if (out.empty() || out.back() != keep[k]) {
                out.push_back(keep[k]);
            }
        }
    }
}

void spacing_run(const std::vector<double> &px, const std::vector<double> &py, size_t b, size_t e,
                 double min_step, std::vector<size_t> &out) {
    out.push_back(b);
    double lx = px[b];
    double ly = py[b];
    for (size_t i = b + 1; i < e; ++i) {
        if (std::fabs(px[i] - lx) >= min_step || std::fabs(py[i] - ly) >= min_step || i + 1 == e) {
            out.push_back(i);
            lx = px[i];
            ly = py[i];
        }
    }
}

// Sleeve fitting: from the anchor, keep a wedge of directions that passes within tol of every
// point seen; when a point falls outside it (or comes back toward the anchor), the previous point
// becomes the next anchor.
void sleeve_run(const std::vector<double> &px, const std::vector<double> &py, size_t b, size_t e,
                double tol, std::vector<size_t> &out) {
    out.push_back(b);
    size_t anchor = b;
    bool wedge = false;
    double rx = 0.0; // reference direction (unit) of the wedge
    double ry = 0.0;
    double lo = 0.0; // wedge, radians relative to the reference direction
    double hi = 0.0;
    double maxd = 0.0;
    size_t i = b + 1;
    while (i < e) {
        const double dx = px[i] - px[anchor];
        const double dy = py[i] - py[anchor];
        const double d = std::hypot(dx, dy);
        if (!wedge) {
            if (d > tol) {
                rx = dx / d;
                ry = dy / d;
                const double half = std::asin(tol / d);
                lo = -half;
                hi = half;
                maxd = d;
                wedge = true;
            }
            ++i;
            continue;
        }
        const double theta = std::atan2(rx * dy - ry * dx, rx * dx + ry * dy);
        if (theta < lo || theta > hi || d < maxd - tol) {
            anchor = i - 1;
            out.push_back(anchor);
            wedge = false;
            continue; // point i again, from the new anchor
        }
        if (d > tol) {
            const double half = std::asin(tol / d);
            lo = std::max(lo, theta - half);
            hi = std::min(hi, theta + half);
        }
        maxd = std::max(maxd, d);
        ++i;
    }
    if (out.back() != e - 1) {
        out.push_back(e - 1);
    }
}

} // namespace

std::vector<std::vector<size_t>> decimate_for_drawing(const std::vector<double> &px,
                                                      const std::vector<double> &py, Thinning how,
                                                      double tol) {
    std::vector<std::vector<size_t>> runs;
    const size_t n = std::min(px.size(), py.size());
    size_t i = 0;
    while (i < n) {
        while (i < n && !(std::isfinite(px[i]) && std::isfinite(py[i]))) {
            ++i;
        }
        const size_t b = i;
        while (i < n && std::isfinite(px[i]) && std::isfinite(py[i])) {
            ++i;
        }
        if (i > b) {
            std::vector<size_t> run;
            switch (how) {
            case Thinning::min_max_per_column:
                minmax_run(px, py, b, i, run);
                break;
            case Thinning::line_tolerance:
                sleeve_run(px, py, b, i, tol, run);
                break;
            case Thinning::point_spacing:
                spacing_run(px, py, b, i, tol, run);
                break;
            }
            runs.push_back(std::move(run));
        }
    }
    return runs;
}

} // namespace pfr::report
