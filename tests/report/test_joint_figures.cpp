// The articulated arm's figures (Goodway 1987, Table 7.1 (a)-(e)): which runs get them, their data,
// index.html, robustness (determinism: test_figures.cpp).
// SPDX-License-Identifier: MIT
#include "pfr/report/figures.hpp"
#include "pfr/report/render.hpp"
#include "pfr/report/synthetic.hpp"
#include "report_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

using namespace pfr::report;
using namespace pfr::report::test;
namespace fs = std::filesystem;
using pfr::run::Trace;
using pfr::run::Vec3;

namespace {

const std::vector<std::string> kCartesianStems{"time_response", "phase_plane", "plane_xy",
                                               "plane_xz",      "plane_yz",    "path_error",
                                               "view3d",        "drive"};
const std::vector<std::string> kJointStems{"joint_time_response", "joint_path_error",
                                           "view3d_original", "view3d_direct", "view3d_simulated"};

const Trace &helix() {
    static const Trace t = synthetic_helix_trace(6000, 60);
    return t;
}

std::vector<std::string> stems(const std::vector<FigureSpec> &specs) {
    std::vector<std::string> v;
    for (const FigureSpec &s : specs) {
        v.push_back(s.stem);
    }
    return v;
}

// The rows of a figure CSV (header dropped), split at commas (no field here is quoted).
std::vector<std::vector<std::string>> csv_rows(const std::string &csv) {
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(csv);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::istringstream ls(line);
        std::string cell;
        while (std::getline(ls, cell, ',')) {
            f.push_back(cell);
        }
        rows.push_back(f);
    }
    return rows;
}

Options joint_options() {
    Options o;
    o.tolerance_in = 0.001;
    o.tolerance_rad = 0.002;
    return o;
}

} // namespace

TEST(ReportJointFigures, ListedOnlyWhenTheTraceAsksForJointSpace) {
    // GIVEN a cartesian run and an articulated one
    const Trace cart = synthetic_circle_trace(2000, 40);
    ASSERT_FALSE(cart.joint_space_figures);
    ASSERT_TRUE(helix().joint_space_figures);
    // THEN the cartesian list is the one every run had, in the same order ...
    EXPECT_EQ(stems(figure_specs()), kCartesianStems);
    EXPECT_EQ(stems(figure_specs(cart)), kCartesianStems);
    // ... and the articulated run adds Table 7.1's five after it
    std::vector<std::string> want = kCartesianStems;
    want.insert(want.end(), kJointStems.begin(), kJointStems.end());
    EXPECT_EQ(stems(figure_specs(helix())), want);
    Trace off = helix();
    off.joint_space_figures = false;
    EXPECT_EQ(stems(figure_specs(off)), kCartesianStems);
    // Captions name the thesis' figure letter.
    const std::vector<FigureSpec> specs = figure_specs(helix());
    const char *letter[5] = {"(a)", "(b)", "(c)", "(d)", "(e)"};
    for (size_t i = 0; i < 5; ++i) {
        EXPECT_EQ(specs[8 + i].caption.rfind(std::string("Table 7.1 ") + letter[i], 0), 0u)
            << specs[8 + i].caption;
    }
}

TEST(ReportJointFigures, EachHasTheStatedSizeAndIsNotBlank) {
    const std::vector<FigureSpec> specs = figure_specs(helix());
    for (size_t i = 8; i < specs.size(); ++i) {
        SCOPED_TRACE(specs[i].stem);
        const cv::Mat img = specs[i].build(helix(), joint_options()).render();
        EXPECT_EQ(img.cols, 1600);
        EXPECT_EQ(img.rows, 1000);
        const bool cube = specs[i].stem.rfind("view3d", 0) == 0;
        expect_drawn_in(img, cube ? std::vector<Color>{okabe_ito::blue, okabe_ito::sky_blue}
                                  : std::vector<Color>{okabe_ito::blue, okabe_ito::vermillion,
                                                       okabe_ito::bluish_green});
    }
}

TEST(ReportJointFigures, TimeResponseDrawsTheJointsAndTheirReferenceInRadians) {
    Figure fig = joint_time_response_figure(helix());
    ASSERT_EQ(fig.axes_count(), 3u);
    for (size_t a = 0; a < 3; ++a) {
        const auto &sr = fig.axes(a).series();
        ASSERT_EQ(sr.size(), 2u);
        ASSERT_EQ(sr[0].y.size(), helix().samples.size());
        for (size_t i = 0; i < helix().samples.size(); i += 97) {
            EXPECT_EQ(sr[0].y[i], helix().samples[i].joint_q[a]);
            EXPECT_EQ(sr[1].y[i], helix().samples[i].ref_q[a]);
            EXPECT_EQ(sr[0].x[i], helix().samples[i].t);
        }
    }
    fig.render();
    const std::string csv = fig.csv();
    EXPECT_NE(csv.find("\nq1,q1 actual (joint),time (s),q1 (rad),"), std::string::npos);
    EXPECT_NE(csv.find("\nq3,q3 desired (waypoint ref),time (s),q3 (rad),"), std::string::npos);
}

TEST(ReportJointFigures, PathErrorCsvIsWaypointMinusJointInMilliradians) {
    // GIVEN a hand-made articulated trace with known joint waypoints and joint angles
    Trace t;
    t.joint_space_figures = true;
    for (int k = 0; k < 40; ++k) {
        pfr::run::TraceSample s;
        s.t = k * 1e-3;
        t.samples.push_back(s);
    }
    for (int k = 0; k < 12; ++k) {
        pfr::run::Advance a;
        a.index = static_cast<uint32_t>(k);
        a.t = 3e-3 * (k + 1);
        a.waypoint_q = {0.1 * k, 4.71 - 0.05 * k, -0.3 * k};
        a.joint_q = {0.1 * k + 1e-4 * (k % 3), 4.71 - 0.05 * k - 7e-4, -0.3 * k + 2e-3 * (k % 2)};
        a.waypoint_in = {9, 9, 9}; // tip values the joint figure must not use
        t.advances.push_back(a);
    }
    TempDir dir;
    Options o;
    o.tolerance_rad = 0.001;
    o.width = 800;
    o.height = 500;
    render_all(t, dir.path().string(), o);
    // THEN every data row of joint_path_error.csv is one advance's (waypoint_q - joint_q) * 1000
    const auto rows = csv_rows(slurp(dir.path() / "joint_path_error.csv"));
    size_t n[3] = {0, 0, 0};
    for (const auto &r : rows) {
        ASSERT_EQ(r.size(), 6u);
        EXPECT_EQ(r[0], "at each waypoint advance: waypoint - joint");
        EXPECT_EQ(r[2], "time (s)");
        EXPECT_EQ(r[3], "error (mrad)");
        if (r[1] == "tolerance \u00b11 mrad" || r[1] == "tolerance \u22121 mrad") { // the guides
            EXPECT_EQ(std::fabs(std::stod(r[5])), 1.0);
            continue;
        }
        const int j = r[1] == "q1" ? 0 : r[1] == "q2" ? 1 : r[1] == "q3" ? 2 : -1;
        ASSERT_GE(j, 0) << r[1];
        const double x = std::stod(r[4]);
        const auto k = static_cast<size_t>(std::lround(x / 3e-3)) - 1;
        ASSERT_LT(k, t.advances.size());
        const double want = 1000.0 * (t.advances[k].waypoint_q[j] - t.advances[k].joint_q[j]);
        EXPECT_NEAR(std::stod(r[5]), want, 1e-9) << r[1] << " at " << r[4];
        ++n[j];
    }
    for (size_t j = 0; j < 3; ++j) {
        EXPECT_EQ(n[j], t.advances.size()) << "joint " << j; // no advance dropped
    }
    // ... with the +- tolerance guides, in mrad
    Figure fig = joint_path_error_figure(t, o);
    const auto &sr = fig.axes(0).series();
    ASSERT_EQ(sr.size(), 5u);
    EXPECT_EQ(sr[3].label, "tolerance \u00b11 mrad");
    EXPECT_EQ(sr[3].y.at(0), 1.0);
    EXPECT_EQ(sr[4].y.at(0), -1.0);
    // and without a tolerance, none
    EXPECT_EQ(joint_path_error_figure(t).axes(0).series().size(), 3u);
}

TEST(ReportJointFigures, ThreeDViewsShowTheOriginalDirectAndSimulatedPaths) {
    const Trace &t = helix();
    ASSERT_FALSE(t.path_in.empty());
    ASSERT_NE(t.path_in.front(), t.waypoints_in.front()); // the start was limited onto the sphere
    auto main_series = [](const Figure &fig, const std::string &label) -> const Series * {
        for (const Series &s : fig.axes(0).series()) {
            if (s.label == label) {
                return &s;
            }
        }
        return nullptr;
    };
    const Figure orig = view3d_path_figure(t, PathKind::original);
    const Series *so = main_series(orig, "original path (as generated)");
    ASSERT_NE(so, nullptr);
    EXPECT_EQ(so->source, t.path_in);
    const Figure direct = view3d_path_figure(t, PathKind::direct);
    const Series *sd = main_series(direct, "direct conversion (tip -> joints -> tip)");
    ASSERT_NE(sd, nullptr);
    EXPECT_EQ(sd->source, t.waypoints_in);
    const Figure sim = view3d_path_figure(t, PathKind::simulated);
    const Series *ss = main_series(sim, "simulated joints converted to the tip");
    ASSERT_NE(ss, nullptr);
    ASSERT_EQ(ss->source.size(), t.samples.size());
    for (size_t i = 0; i < t.samples.size(); i += 101) {
        EXPECT_EQ(ss->source[i], t.samples[i].tip_in);
    }
    // No desired path in the Table 7.1 views: each shows its one path.
    for (const Figure *f : {&orig, &direct, &sim}) {
        EXPECT_EQ(main_series(*f, "desired path"), nullptr);
    }
    // An empty path_in means nothing was limited or scaled: the original is waypoints_in.
    Trace same = t;
    same.path_in.clear();
    const Figure o2 = view3d_path_figure(same, PathKind::original);
    const Series *s2 = main_series(o2, "original path (as generated)");
    ASSERT_NE(s2, nullptr);
    EXPECT_EQ(s2->source, t.waypoints_in);
}

TEST(ReportJointFigures, RenderAllWritesThemAndIndexListsThemWithCaptions) {
    TempDir dir;
    const auto files = render_all(helix(), dir.path().string(), joint_options());
    std::vector<std::string> names;
    for (const auto &f : files) {
        names.push_back(fs::path(f).filename().string());
    }
    std::vector<std::string> want;
    for (const auto &s : kCartesianStems) {
        want.push_back(s + ".png");
        want.push_back(s + ".csv");
    }
    for (const auto &s : kJointStems) {
        want.push_back(s + ".png");
        want.push_back(s + ".csv");
    }
    want.push_back("index.html");
    EXPECT_EQ(names, want);
    const std::string html = slurp(dir.path() / "index.html");
    size_t last = 0;
    for (const FigureSpec &s : figure_specs(helix())) {
        SCOPED_TRACE(s.stem);
        const size_t at = html.find("<figure id=\"" + s.stem + "\">");
        ASSERT_NE(at, std::string::npos);
        EXPECT_GT(at, last); // in list order
        last = at;
        EXPECT_NE(html.find("src=\"" + s.stem + ".png\""), std::string::npos);
        EXPECT_NE(html.find("<li><a href=\"#" + s.stem + "\">"), std::string::npos);
        EXPECT_NE(html.find("<figcaption>" + s.caption), std::string::npos);
    }
    EXPECT_NE(html.find("Table 7.1 (e) simulated conversion path in 3-D"), std::string::npos);
    // A cartesian run's index has none of them.
    const std::string cart = index_html(synthetic_circle_trace(2000, 40), joint_options());
    for (const auto &s : kJointStems) {
        EXPECT_EQ(cart.find(s), std::string::npos) << s;
    }
    EXPECT_EQ(cart.find("Table 7.1"), std::string::npos);
}

TEST(ReportJointFigures, EmptyAndNaNArticulatedTracesRender) {
    Trace empty;
    empty.joint_space_figures = true;
    Trace nan = synthetic_helix_trace(2000, 20);
    for (size_t i = 100; i < 300; ++i) {
        nan.samples[i].joint_q[1] = NAN;
        nan.samples[i].ref_q[0] = INFINITY;
        nan.samples[i].tip_in[2] = NAN;
    }
    nan.path_in[3] = {NAN, NAN, NAN};
    nan.advances[2].joint_q = {NAN, 0, 0};
    for (const Trace *t : {&empty, &nan}) {
        TempDir dir;
        Options o = joint_options();
        o.width = 640;
        o.height = 400;
        std::vector<std::string> files;
        ASSERT_NO_THROW(files = render_all(*t, dir.path().string(), o));
        EXPECT_EQ(files.size(), 27u);
    }
}
