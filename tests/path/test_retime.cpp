// Corner slow-down for the velocity method (pfr::path::corner_times): closed-form schedules of
// lines, a right angle and a reversal, the shipped paths' contract, bad input.
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "pfr/path/path.hpp"
#include "pfr/path/retime.hpp"

namespace {

using pfr::path::corner_times;
using pfr::path::max_velocity_step;
using pfr::path::Point3;

constexpr double kH = 0.008;   // the thesis' velocity-method interval, s
constexpr double kStep = 0.01; // its maximum step, in: 1.25 in/s at speed factor 1

// n steps of kStep from `from` along the unit axis direction d (+-1 on one axis).
void line(std::vector<Point3> &pts, Point3 from, const Point3 &d, int n) {
    for (int k = 1; k <= n; k++) {
        pts.push_back(
            {from[0] + d[0] * kStep * k, from[1] + d[1] * kStep * k, from[2] + d[2] * kStep * k});
    }
}

TEST(PathRetime, AStraightLineRampsUpFromRestAndDownToRestByMaxDvPerWaypoint) {
    // GIVEN 20 steps along x at 1.25 in/s nominal and max_dv = 0.25 in/s (a fifth of the speed)
    std::vector<Point3> pts;
    line(pts, {0, 0, 0}, {1, 0, 0}, 20);
    // WHEN scheduled
    const auto t = corner_times({0, 0, 0}, pts, kH, 0.25);
    // THEN (closed form) the k-th move from either end runs at k/5 of the speed, at most 1:
    //      the velocity steps by exactly 0.25 in/s per waypoint while it ramps
    ASSERT_EQ(t.size(), pts.size());
    for (int k = 0; k < 20; k++) {
        const double s = std::min({1.0, 0.2 * (k + 1), 0.2 * (20 - k)});
        EXPECT_NEAR(t[static_cast<size_t>(k)], kH / s, 1e-12) << "move " << k;
    }
    EXPECT_NEAR(max_velocity_step({0, 0, 0}, pts, t), 0.25, 1e-12);
}

TEST(PathRetime, ARightAngleCornerIsTakenAtTheSpeedWhoseStepIsMaxDv) {
    // GIVEN 20 steps along x, then 20 along y: at speed factors a and b the corner's step is
    //       max(a, b) * 1.25 in/s on x and y, so with max_dv = 0.25 both sides meet at 0.2
    std::vector<Point3> pts;
    line(pts, {0, 0, 0}, {1, 0, 0}, 20);
    line(pts, pts.back(), {0, 1, 0}, 20);
    const auto t = corner_times({0, 0, 0}, pts, kH, 0.25);
    // THEN each leg is scheduled as if it started and ended at rest (the corner is 0.2, like
    //      the first move from rest)
    for (int leg = 0; leg < 2; leg++) {
        for (int k = 0; k < 20; k++) {
            const double s = std::min({1.0, 0.2 * (k + 1), 0.2 * (20 - k)});
            EXPECT_NEAR(t[static_cast<size_t>(20 * leg + k)], kH / s, 1e-12)
                << "leg " << leg << " move " << k;
        }
    }
    EXPECT_LE(max_velocity_step({0, 0, 0}, pts, t), 0.25 * (1 + 1e-12));
}

TEST(PathRetime, AReversalMeetsAtHalfTheCornerSpeed) {
    // GIVEN 20 steps along +x and 20 back along -x: at the turn the x velocity steps by
    //       (a + b) * 1.25, so max_dv = 0.25 gives a = b = 0.1 (the fastest symmetric pair)
    std::vector<Point3> pts;
    line(pts, {0, 0, 0}, {1, 0, 0}, 20);
    line(pts, pts.back(), {-1, 0, 0}, 20);
    const auto t = corner_times({0, 0, 0}, pts, kH, 0.25);
    // THEN from the turn out the speed rises 0.1, 0.3, 0.5, ... (0.2 per waypoint), and from
    //      rest at both ends 0.2, 0.4, ...
    for (int i = 0; i < 40; i++) {
        const int from_turn = i < 20 ? 19 - i : i - 20;
        const int from_rest = i < 20 ? i : 39 - i;
        const double s = std::min({1.0, 0.1 + 0.2 * from_turn, 0.2 * (from_rest + 1)});
        EXPECT_NEAR(t[static_cast<size_t>(i)], kH / s, 1e-12) << "move " << i;
    }
    EXPECT_LE(max_velocity_step({0, 0, 0}, pts, t), 0.25 * (1 + 1e-12));
}

TEST(PathRetime, ARepeatedPointTakesNoPartInTheSchedule) {
    // GIVEN the line of the first test with its 10th point repeated (the thesis' FSTAR kind)
    std::vector<Point3> plain;
    line(plain, {0, 0, 0}, {1, 0, 0}, 20);
    std::vector<Point3> rep = plain;
    rep.insert(rep.begin() + 10, rep[9]);
    const auto tp = corner_times({0, 0, 0}, plain, kH, 0.25);
    const auto tr = corner_times({0, 0, 0}, rep, kH, 0.25);
    // THEN the moves are scheduled as without it, and the repeat's entry is the interval
    ASSERT_EQ(tr.size(), tp.size() + 1);
    for (size_t i = 0; i < tp.size(); i++) {
        EXPECT_DOUBLE_EQ(tr[i < 10 ? i : i + 1], tp[i]) << i;
    }
    EXPECT_DOUBLE_EQ(tr[10], kH);
}

TEST(PathRetime, ShippedPathsMeetTheStepAndNeverRunFasterThanTheInterval) {
    // GIVEN every shipped path and a range of limits
    for (const auto &sp : pfr::path::list_shipped()) {
        const std::string &name = sp.name;
        const auto p = pfr::path::load(sp.file);
        std::vector<Point3> pts;
        for (const auto &w : p.waypoints) {
            pts.push_back({w[0], w[1], w[2]});
        }
        const Point3 start{p.start[0], p.start[1], p.start[2]};
        for (double dv : {0.02, 0.1, 0.5, 1e6}) {
            const auto t = corner_times(start, pts, kH, dv);
            ASSERT_EQ(t.size(), pts.size());
            // THEN no axis' velocity steps by more than max_dv, and no waypoint is faster
            //      than the interval
            EXPECT_LE(max_velocity_step(start, pts, t), dv * (1 + 1e-9)) << name << " " << dv;
            for (double x : t) {
                ASSERT_GE(x, kH) << name << " " << dv;
            }
            // and with no effective limit every waypoint takes exactly the interval
            if (dv == 1e6) {
                for (double x : t) {
                    ASSERT_EQ(x, kH) << name;
                }
            }
        }
    }
}

TEST(PathRetime, BadInputIsRefused) {
    const std::vector<Point3> pts{{0.01, 0, 0}};
    EXPECT_THROW(corner_times({0, 0, 0}, pts, kH, 0.0), std::invalid_argument);
    EXPECT_THROW(corner_times({0, 0, 0}, pts, kH, -1.0), std::invalid_argument);
    EXPECT_THROW(corner_times({0, 0, 0}, pts, kH, NAN), std::invalid_argument);
    EXPECT_THROW(corner_times({0, 0, 0}, pts, 0.0, 0.1), std::invalid_argument);
    EXPECT_THROW(corner_times({0, 0, 0}, pts, INFINITY, 0.1), std::invalid_argument);
    EXPECT_THROW(corner_times({0, 0, 0}, {{0, NAN, 0}}, kH, 0.1), std::invalid_argument);
    EXPECT_THROW(max_velocity_step({0, 0, 0}, pts, {}), std::invalid_argument);
    // An empty path and one that never moves take the interval per entry.
    EXPECT_TRUE(corner_times({0, 0, 0}, {}, kH, 0.1).empty());
    EXPECT_EQ(corner_times({1, 2, 3}, {{1, 2, 3}, {1, 2, 3}}, kH, 0.1),
              (std::vector<double>{kH, kH}));
}

} // namespace
