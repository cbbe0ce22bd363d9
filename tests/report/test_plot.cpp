// Plotting layer: nice ticks, ranges, data -> pixel mapping, clipping, gaps, decimation.
// SPDX-License-Identifier: MIT
#include "pfr/report/decimate.hpp"
#include "pfr/report/plot.hpp"
#include "pfr/report/ticks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

using namespace pfr::report;

namespace {

bool is_nice_step(double step) {
    const double p = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    const double f = step / p;
    return std::fabs(f - 1.0) < 1e-9 || std::fabs(f - 2.0) < 1e-9 || std::fabs(f - 5.0) < 1e-9;
}

int count_color(const cv::Mat &img, Color c, cv::Rect r = {}) {
    if (r.area() == 0) {
        r = cv::Rect(0, 0, img.cols, img.rows);
    }
    r &= cv::Rect(0, 0, img.cols, img.rows);
    const cv::Vec3b want(c.b, c.g, c.r);
    int n = 0;
    for (int y = r.y; y < r.y + r.height; ++y) {
        for (int x = r.x; x < r.x + r.width; ++x) {
            n += img.at<cv::Vec3b>(y, x) == want ? 1 : 0;
        }
    }
    return n;
}

} // namespace

TEST(ReportTicks, NiceNumberIsOneTwoFiveTimesPowerOfTen) {
    EXPECT_DOUBLE_EQ(nice_number(0.73, true), 1.0);
    EXPECT_DOUBLE_EQ(nice_number(0.34, true), 0.5);
    EXPECT_DOUBLE_EQ(nice_number(0.18, true), 0.2);
    EXPECT_DOUBLE_EQ(nice_number(1.2, false), 2.0);
    EXPECT_DOUBLE_EQ(nice_number(4.1e-4, false), 5e-4);
    EXPECT_DOUBLE_EQ(nice_number(0.0, true), 1.0);
    EXPECT_DOUBLE_EQ(nice_number(NAN, true), 1.0);
    EXPECT_DOUBLE_EQ(next_nice_step(0.2), 0.5);
    EXPECT_DOUBLE_EQ(next_nice_step(0.5), 1.0);
    EXPECT_DOUBLE_EQ(prev_nice_step(1.0), 0.5);
    EXPECT_DOUBLE_EQ(prev_nice_step(5e-3), 2e-3);
}

TEST(ReportTicks, UnitRangeGivesTenthsOrFifths) {
    const Ticks t = nice_ticks({0.0, 1.0}, 6);
    EXPECT_DOUBLE_EQ(t.step, 0.2);
    ASSERT_EQ(t.values.size(), 6u);
    EXPECT_EQ(format_tick(t.values[0], t), "0.0");
    EXPECT_EQ(format_tick(t.values[3], t), "0.6");
    EXPECT_EQ(format_tick(t.values[5], t), "1.0");
}

TEST(ReportTicks, AtNiceNumbersForManyRanges) {
    const Range ranges[] = {
        {0.0, 1.0},     {-0.04, 1.04},      {0.0, 3.95},     {0.4999, 0.5001}, // inches, seconds
        {-0.83, 0.61},  {0.00037, 0.00094}, {-2.5e-6, 1e-6},                   // mil, inch errors
        {1e-12, 3e-12}, {120.0, 9800.0},    {-3e6, 5e6},     {-12.6, 12.6},    // volts
        {0.0, 0.0101}};
    for (const Range &r : ranges) {
        for (int target : {3, 5, 8}) {
            const Ticks t = nice_ticks(r, target);
            SCOPED_TRACE(testing::Message() << "range " << r.lo << ".." << r.hi << " target "
                                            << target << " step " << t.step);
            ASSERT_GE(t.values.size(), 2u);
            EXPECT_LE(t.values.size(), static_cast<size_t>(3 * target + 2));
            EXPECT_TRUE(is_nice_step(t.step));
            std::set<std::string> labels;
            for (double v : t.values) {
                EXPECT_GE(v, r.lo - 1e-9 * t.step);
                EXPECT_LE(v, r.hi + 1e-9 * t.step);
                const double k = v / t.step;
                EXPECT_NEAR(k, std::round(k), 1e-6);
                labels.insert(format_tick(v, t));
            }
            EXPECT_EQ(labels.size(), t.values.size()) << "labels must tell the ticks apart";
        }
    }
}

TEST(ReportTicks, MilliInchErrorsGetMilliInchSteps) {
    // A path error of -0.8 .. +0.6 mil, in inches.
    const Ticks t = nice_ticks({-0.0008, 0.0006}, 5);
    EXPECT_DOUBLE_EQ(t.step, 5e-4);
    EXPECT_EQ(t.decimals, 4);
    EXPECT_EQ(format_tick(t.values.front(), t), "-0.0005");
    EXPECT_EQ(format_tick(0.0, t), "0.0000");
}

TEST(ReportTicks, LabelsNeverShowMinusZero) {
    const Ticks t = nice_ticks({-1.0, 1.0}, 5);
    EXPECT_EQ(format_tick(-1e-17, t), "0.0");
    EXPECT_EQ(format_tick(-0.0, t), "0.0");
}

TEST(ReportTicks, HugeAndTinyValuesUseScientificLabels) {
    const Ticks big = nice_ticks({0.0, 5e7}, 5);
    EXPECT_TRUE(big.scientific);
    EXPECT_NE(format_tick(big.values[1], big).find('e'), std::string::npos);
    const Ticks tiny = nice_ticks({1e-12, 3e-12}, 5);
    EXPECT_TRUE(tiny.scientific);
}

TEST(ReportRange, DegenerateAndNonFiniteRangesBecomeUsable) {
    Range r = padded_range(0.5, 0.5, 0.05);
    EXPECT_NEAR(r.lo, 0.475, 1e-12);
    EXPECT_NEAR(r.hi, 0.525, 1e-12);
    r = padded_range(0.0, 0.0, 0.05);
    EXPECT_DOUBLE_EQ(r.lo, -1.0);
    EXPECT_DOUBLE_EQ(r.hi, 1.0);
    r = padded_range(NAN, 1.0, 0.05);
    EXPECT_DOUBLE_EQ(r.lo, 0.0);
    EXPECT_DOUBLE_EQ(r.hi, 1.0);
    r = padded_range(0.5, 0.5 + 1e-15, 0.05); // rounding noise is a constant
    EXPECT_NEAR(r.span(), 0.05, 1e-12);
    r = padded_range(0.5, 0.501, 0.0, 0.01); // minimum span, centred
    EXPECT_NEAR(r.lo, 0.4955, 1e-12);
    EXPECT_NEAR(r.hi, 0.5055, 1e-12);
    r = padded_range(2.0, 1.0, 0.0); // reversed bounds
    EXPECT_DOUBLE_EQ(r.lo, 1.0);
    const Ticks t = nice_ticks({3.0, 3.0}, 5); // zero width straight into nice_ticks
    EXPECT_GE(t.values.size(), 2u);
    // Values near +-DBL_MAX: the span would overflow to inf; the range and its ticks stay finite
    const double big = std::numeric_limits<double>::max();
    r = padded_range(-big, big, 0.05);
    EXPECT_TRUE(std::isfinite(r.lo) && std::isfinite(r.hi) && r.lo < 0.0 && r.hi > 0.0);
    const Ticks tb = nice_ticks({r.lo, r.hi}, 5);
    EXPECT_GE(tb.values.size(), 2u);
    for (double v : tb.values) {
        EXPECT_TRUE(std::isfinite(v));
    }
}

TEST(ReportMapping, KnownDataPointLandsOnExpectedPixel) {
    // GIVEN a panel with fixed limits and a single filled marker
    Figure fig(1600, 1000);
    Axes &ax = fig.add_axes();
    ax.set_xlim(0.0, 10.0);
    ax.set_ylim(-5.0, 5.0);
    Style st;
    st.line = false;
    st.marker = Marker::circle;
    st.marker_size = 12.0;
    st.color = okabe_ito::orange;
    ax.plot({2.5}, {-1.25}, st);
    // WHEN rendered
    const cv::Mat img = fig.render();
    const Mapping &m = ax.mapping();
    // THEN the limits map to the centres of the corner pixels of the plot area ...
    EXPECT_EQ(m.pixel(0.0, -5.0), cv::Point(m.area.x, m.area.y + m.area.height - 1));
    EXPECT_EQ(m.pixel(10.0, 5.0), cv::Point(m.area.x + m.area.width - 1, m.area.y));
    EXPECT_NEAR(m.px(5.0), m.area.x + (m.area.width - 1) / 2.0, 1e-9);
    EXPECT_NEAR(m.py(0.0), m.area.y + (m.area.height - 1) / 2.0, 1e-9);
    // ... and the marker is drawn exactly there, in its colour, and nowhere far from it.
    const cv::Point p = m.pixel(2.5, -1.25);
    EXPECT_EQ(m.area.x + std::lround(0.25 * (m.area.width - 1)), p.x);
    EXPECT_EQ(m.area.y + std::lround(0.625 * (m.area.height - 1)), p.y);
    const cv::Vec3b at = img.at<cv::Vec3b>(p);
    EXPECT_EQ(at, cv::Vec3b(okabe_ito::orange.b, okabe_ito::orange.g, okabe_ito::orange.r));
    const int near = count_color(img, okabe_ito::orange, cv::Rect(p.x - 8, p.y - 8, 17, 17));
    EXPECT_EQ(count_color(img, okabe_ito::orange), near);
    EXPECT_GT(near, 40); // a 12 px disc
}

TEST(ReportMapping, EqualScaleHasSameUnitsPerPixel) {
    Figure fig(1600, 1000);
    Axes &ax = fig.add_axes();
    ax.set_equal_scale(true);
    ax.plot({0.0, 1.0, 1.0}, {0.0, 0.0, 0.5}, Style{});
    fig.render();
    const Mapping &m = ax.mapping();
    const double ux = m.x.span() / (m.area.width - 1);
    const double uy = m.y.span() / (m.area.height - 1);
    EXPECT_NEAR(ux / uy, 1.0, 0.01);
    EXPECT_GT(m.area.width, m.area.height); // 1 x 0.5 data: a wide box
}

TEST(ReportMapping, LinesAreClippedToThePlotArea) {
    // GIVEN a line from inside the panel to far outside (1e12 data units away)
    Figure fig(1600, 1000);
    Axes &ax = fig.add_axes();
    ax.set_xlim(0.0, 1.0);
    ax.set_ylim(0.0, 1.0);
    Style st;
    st.color = okabe_ito::vermillion;
    st.width = 6.0;
    ax.plot({0.5, 1e12, 0.5}, {0.5, 1e12, -1e12}, st);
    const cv::Mat img = fig.render();
    const Mapping &m = ax.mapping();
    // THEN something is drawn inside, nothing outside the plot area
    EXPECT_GT(count_color(img, okabe_ito::vermillion, m.area), 100);
    EXPECT_EQ(count_color(img, okabe_ito::vermillion),
              count_color(img, okabe_ito::vermillion, m.area));
}

TEST(ReportSeries, NonFinitePointsLeaveGapsAndEmptySeriesAreSafe) {
    Figure fig(800, 500);
    Axes &ax = fig.add_axes();
    ax.plot({0.0, 1.0, NAN, 3.0, 4.0}, {0.0, 1.0, 2.0, INFINITY, 4.0}, Style{});
    ax.plot({}, {}, Style{}, "empty");
    ax.plot({1.0, 2.0, 3.0}, {1.0}, Style{}); // lengths differ: the shorter wins
    Axes &none = fig.add_axes();
    none.plot({NAN, NAN}, {NAN, NAN}, Style{});
    const cv::Mat img = fig.render();
    EXPECT_EQ(img.cols, 800);
    EXPECT_EQ(img.rows, 500);
    ASSERT_EQ(ax.series()[0].drawn.size(), 2u);
    EXPECT_EQ(ax.series()[0].drawn[0], (std::vector<size_t>{0, 1}));
    EXPECT_EQ(ax.series()[0].drawn[1], (std::vector<size_t>{4}));
    EXPECT_TRUE(ax.series()[1].drawn.empty());
    EXPECT_EQ(ax.series()[2].drawn.size(), 1u);
    EXPECT_TRUE(none.series()[0].drawn.empty());
    const std::string csv = fig.csv();
    EXPECT_EQ(csv.rfind("panel,series,x_label,y_label,x,y\n", 0), 0u);
}

TEST(ReportDecimate, MinMaxPerColumnKeepsExtremesAndBoundsPointCount) {
    // 100 000 samples over 1000 pixel columns, with single-sample spikes.
    const size_t n = 100000;
    std::vector<double> px(n);
    std::vector<double> py(n);
    for (size_t i = 0; i < n; ++i) {
        px[i] = static_cast<double>(i) * 1000.0 / n;
        py[i] = 300.0 + 100.0 * std::sin(static_cast<double>(i) * 1e-3);
    }
    py[12345] = -50.0;
    py[77777] = 900.0;
    const auto runs = decimate_for_drawing(px, py, Thinning::min_max_per_column);
    ASSERT_EQ(runs.size(), 1u);
    const auto &r = runs[0];
    EXPECT_LE(r.size(), 4u * 1000u);
    EXPECT_EQ(r.front(), 0u);
    EXPECT_EQ(r.back(), n - 1);
    EXPECT_TRUE(std::is_sorted(r.begin(), r.end()));
    EXPECT_NE(std::find(r.begin(), r.end(), 12345u), r.end());
    EXPECT_NE(std::find(r.begin(), r.end(), 77777u), r.end());
    // Deterministic.
    EXPECT_EQ(decimate_for_drawing(px, py, Thinning::min_max_per_column), runs);
}

namespace {

double point_segment_distance(double x, double y, double ax, double ay, double bx, double by) {
    const double dx = bx - ax;
    const double dy = by - ay;
    const double dd = dx * dx + dy * dy;
    const double u = dd > 0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / dd, 0.0, 1.0) : 0.0;
    return std::hypot(x - ax - u * dx, y - ay - u * dy);
}

// Largest distance from a dropped point to the segment drawn in its place.
double worst_deviation(const std::vector<double> &px, const std::vector<double> &py,
                       const std::vector<size_t> &kept) {
    double worst = 0.0;
    for (size_t k = 1; k < kept.size(); ++k) {
        for (size_t i = kept[k - 1] + 1; i < kept[k]; ++i) {
            worst =
                std::max(worst, point_segment_distance(px[i], py[i], px[kept[k - 1]],
                                                       py[kept[k - 1]], px[kept[k]], py[kept[k]]));
        }
    }
    return worst;
}

} // namespace

TEST(ReportDecimate, LineToleranceKeepsTheShapeOfCurves) {
    // GIVEN a circle of radius 100 px sampled 100 000 times
    const size_t n = 100000;
    std::vector<double> px(n);
    std::vector<double> py(n);
    for (size_t i = 0; i < n; ++i) {
        const double a = 6.283185307179586 * static_cast<double>(i) / (n - 1);
        px[i] = 200.0 + 100.0 * std::cos(a);
        py[i] = 200.0 + 100.0 * std::sin(a);
    }
    // WHEN thinned to half a pixel
    const auto runs = decimate_for_drawing(px, py, Thinning::line_tolerance, 0.5);
    // THEN few points remain (a chord of 20 px has a sagitta of 0.5 px) and no dropped point is
    // more than the tolerance from the line drawn
    ASSERT_EQ(runs.size(), 1u);
    EXPECT_LT(runs[0].size(), 100u);
    EXPECT_GT(runs[0].size(), 25u);
    EXPECT_EQ(runs[0].front(), 0u);
    EXPECT_EQ(runs[0].back(), n - 1);
    EXPECT_LE(worst_deviation(px, py, runs[0]), 0.75);
    EXPECT_FALSE(is_monotone(px));
    EXPECT_TRUE(is_monotone({0.0, NAN, 1.0, 1.0, 2.0}));
}

TEST(ReportDecimate, LineToleranceKeepsTheTipOfASpikeAndPhasePlaneLoops) {
    // A spike that goes out and comes back along itself: its tip must stay.
    std::vector<double> px;
    std::vector<double> py;
    for (int i = 0; i <= 100; ++i) {
        px.push_back(10.0 + i);
        py.push_back(10.0);
    }
    for (int i = 99; i >= 0; --i) {
        px.push_back(10.0 + i);
        py.push_back(10.0);
    }
    auto runs = decimate_for_drawing(px, py, Thinning::line_tolerance, 0.5);
    ASSERT_EQ(runs.size(), 1u);
    EXPECT_NE(std::find(runs[0].begin(), runs[0].end(), 100u), runs[0].end());
    // Damped spiral (a phase-plane step response), 50 000 samples.
    const size_t n = 50000;
    px.assign(n, 0.0);
    py.assign(n, 0.0);
    for (size_t i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) / n * 40.0;
        px[i] = 400.0 + 300.0 * std::exp(-0.1 * t) * std::cos(t);
        py[i] = 300.0 + 200.0 * std::exp(-0.1 * t) * std::sin(t);
    }
    runs = decimate_for_drawing(px, py, Thinning::line_tolerance, 0.4);
    ASSERT_EQ(runs.size(), 1u);
    EXPECT_LT(runs[0].size(), n / 20);
    EXPECT_LE(worst_deviation(px, py, runs[0]), 0.6);
}

TEST(ReportDecimate, PointSpacingForMarkers) {
    const std::vector<double> px{0.0, 0.2, 0.4, 1.5, 1.6, 5.0};
    const std::vector<double> py{0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    const auto runs = decimate_for_drawing(px, py, Thinning::point_spacing, 1.0);
    ASSERT_EQ(runs.size(), 1u);
    EXPECT_EQ(runs[0], (std::vector<size_t>{0, 3, 5}));
}

TEST(ReportFigure, LegendAndFurnitureDoNotUseDataColours) {
    for (size_t i = 0; i < 8; ++i) {
        EXPECT_NE(palette(i), kBackground);
        EXPECT_NE(palette(i), kGrid);
        EXPECT_NE(palette(i), kFrame);
        EXPECT_NE(palette(i), kText);
    }
    EXPECT_EQ(axis_color(0), okabe_ito::blue);
    EXPECT_EQ(axis_color(1), okabe_ito::vermillion);
    EXPECT_EQ(axis_color(2), okabe_ito::bluish_green);
}
