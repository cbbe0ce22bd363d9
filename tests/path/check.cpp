// Property checks for generated paths, with an independent muparser evaluation of the curves.
// SPDX-License-Identifier: MIT
#include "check.hpp"

#include <gtest/gtest.h>
#include <muParser.h>

#include <cmath>

namespace pfr::path::test {
namespace {

double eval(const std::string &text, const PathSpec &spec, double x, double y, double t) {
    mu::Parser p;
    p.DefineConst("pi", 3.14159265358979323846);
    p.DefineConst("e", 2.71828182845904523536);
    for (const auto &[name, value] : spec.constants) {
        p.DefineConst(name, value);
    }
    p.DefineVar("x", &x);
    p.DefineVar("y", &y);
    p.DefineVar("t", &t);
    p.SetExpr(text);
    return p.Eval();
}

} // namespace

Vec3 curve_point(const PathSpec &spec, const SegmentSpec &seg, double u) {
    if (seg.kind == SegmentKind::Explicit) {
        const double y = eval(seg.y, spec, u, 0.0, 0.0);
        return {u, y, eval(seg.z, spec, u, y, 0.0)};
    }
    return {eval(seg.x, spec, 0.0, 0.0, u), eval(seg.y, spec, 0.0, 0.0, u),
            eval(seg.z, spec, 0.0, 0.0, u)};
}

void expect_path_properties(const PathSpec &spec, const Path &path, double residual_tol) {
    ASSERT_EQ(path.segments.size(), spec.segments.size());
    ASSERT_EQ(path.param.size(), path.waypoints.size());
    const double s = path.scale;
    std::size_t total = 0;
    Vec3 prev = path.start;
    Vec3 max_taken = Vec3::Zero();
    Vec3 lo = path.start, hi = path.start;
    for (std::size_t i = 0; i < spec.segments.size(); ++i) {
        const SegmentSpec &seg = spec.segments[i];
        const SegmentResult &r = path.segments[i];
        SCOPED_TRACE("segment " + std::to_string(i + 1) + " (" + kind_name(seg.kind) + ") " +
                     r.label);
        ASSERT_EQ(r.first, total);
        total += r.count;
        ASSERT_LE(total, path.waypoints.size());
        const Vec3 seg_from = prev;
        Vec3 target = Vec3::Zero();
        if (seg.kind == SegmentKind::Line) {
            switch (seg.target) {
            case LineTarget::Point:
                target = seg.to * s;
                break;
            case LineTarget::Home:
                target = spec.home * s;
                break;
            case LineTarget::Next: {
                const SegmentSpec &next = spec.segments.at(i + 1);
                target = curve_point(spec, next, next.range[0]) * s;
                break;
            }
            }
        } else {
            // Continuity: the curve starts where the tip is.
            const Vec3 c0 = curve_point(spec, seg, seg.range[0]) * s;
            EXPECT_LE((c0 - prev).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, s))
                << "curve starts at " << c0.transpose() << ", tip at " << prev.transpose();
        }
        for (std::size_t k = r.first; k < r.first + r.count; ++k) {
            const Vec3 &p = path.waypoints[k];
            const Vec3 step = (p - prev).cwiseAbs();
            for (int a = 0; a < 3; ++a) {
                ASSERT_LE(step[a], r.max_step[a] * (1.0 + 1e-9))
                    << "waypoint " << k + 1 << " axis " << a << " steps " << step[a];
            }
            const double u = path.param[k];
            if (seg.kind == SegmentKind::Line) {
                ASSERT_GE(u, 0.0);
                ASSERT_LE(u, 1.0);
                const Vec3 on = seg_from + (target - seg_from) * u;
                ASSERT_LE((p - on).norm(), residual_tol * std::max(1.0, s)) << "waypoint " << k + 1;
            } else {
                const Vec3 on = curve_point(spec, seg, u) * s;
                ASSERT_LE((p - on).norm(), residual_tol * std::max(1.0, s))
                    << "waypoint " << k + 1 << " at u=" << u;
                const double lo_u = std::min(seg.range[0], seg.range[1]);
                const double hi_u = std::max(seg.range[0], seg.range[1]);
                ASSERT_GE(u, lo_u);
                ASSERT_LE(u, hi_u);
            }
            max_taken = max_taken.cwiseMax(step);
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
            prev = p;
        }
        // The segment ends exactly at its finish.
        EXPECT_EQ(r.finish, prev);
        if (seg.kind == SegmentKind::Line) {
            if (r.count > 0) {
                EXPECT_EQ(prev, target) << "line ends at " << prev.transpose();
                EXPECT_EQ(path.param[r.first + r.count - 1], 1.0);
            } else {
                EXPECT_EQ(prev, target); // dropped repeat: already there
            }
        } else {
            ASSERT_GT(r.count, 0u);
            EXPECT_EQ(path.param[r.first + r.count - 1], seg.range[1]);
            const Vec3 f = curve_point(spec, seg, seg.range[1]) * s;
            EXPECT_LE((prev - f).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, s))
                << "curve ends at " << prev.transpose() << ", finish " << f.transpose();
        }
    }
    EXPECT_EQ(total, path.points());
    EXPECT_EQ(path.max_step_taken, max_taken);
    EXPECT_EQ(path.bbox_min, lo);
    EXPECT_EQ(path.bbox_max, hi);
}

} // namespace pfr::path::test
