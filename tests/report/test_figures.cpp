// Figures from a run trace: size, not blank, determinism, robustness, files and errors.
// SPDX-License-Identifier: MIT
#include "pfr/report/figures.hpp"
#include "pfr/report/render.hpp"
#include "pfr/report/synthetic.hpp"
#include "report_test_util.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

using namespace pfr::report;
using namespace pfr::report::test;
namespace fs = std::filesystem;
using pfr::run::Trace;
using pfr::run::Vec3;

namespace {

// A small run: circle of radius 0.5 about (0.5, 0.5) at z = 0.5, followed with a small lag.
const Trace &small_trace() {
    static const Trace t = synthetic_circle_trace(6000, 120);
    return t;
}

Options fast_options() {
    Options o;
    o.tolerance_in = 0.001;
    o.summary = {{"path", "circle <505 points> & \"quoted\""}, {"completion time", "4.00 s"}};
    return o;
}

} // namespace

TEST(ReportFigures, EachHasTheStatedSizeAndIsNotBlank) {
    // Which palette colours each figure must show, and a plausible share of the image for each.
    const std::map<std::string, std::vector<Color>> expect{
        {"time_response", {okabe_ito::blue, okabe_ito::vermillion, okabe_ito::bluish_green}},
        {"phase_plane", {okabe_ito::blue, okabe_ito::vermillion}},
        {"plane_xy", {okabe_ito::blue, okabe_ito::black}},
        {"plane_xz", {okabe_ito::blue, okabe_ito::black}},
        {"plane_yz", {okabe_ito::blue, okabe_ito::black}},
        {"path_error", {okabe_ito::blue, okabe_ito::vermillion, okabe_ito::reddish_purple}},
        {"view3d", {okabe_ito::blue, okabe_ito::sky_blue}},
        {"drive", {okabe_ito::blue, okabe_ito::vermillion, okabe_ito::bluish_green}},
    };
    const Options o = fast_options();
    ASSERT_EQ(figure_specs().size(), expect.size());
    for (const FigureSpec &spec : figure_specs()) {
        SCOPED_TRACE(spec.stem);
        Figure fig = spec.build(small_trace(), o);
        const cv::Mat img = fig.render();
        EXPECT_EQ(img.cols, 1600);
        EXPECT_EQ(img.rows, 1000);
        EXPECT_EQ(img.type(), CV_8UC3);
        expect_drawn_in(img, expect.at(spec.stem));
    }
}

TEST(ReportFigures, SizeOption) {
    Options o = fast_options();
    o.width = 800;
    o.height = 600;
    Figure fig = time_response_figure(small_trace(), o);
    const cv::Mat img = fig.render();
    EXPECT_EQ(img.cols, 800);
    EXPECT_EQ(img.rows, 600);
    EXPECT_GT(share(img, okabe_ito::blue), 0.001);
}

TEST(ReportFigures, TinyFiguresStillRender) {
    Options o;
    o.width = 200; // the smallest Figure allows
    o.height = 200;
    for (const FigureSpec &spec : figure_specs()) {
        SCOPED_TRACE(spec.stem);
        Figure fig = spec.build(small_trace(), o);
        cv::Mat img;
        ASSERT_NO_THROW(img = fig.render());
        EXPECT_EQ(img.cols, 200);
        EXPECT_EQ(img.rows, 200);
    }
}

TEST(ReportFigures, PlaneProjectionsUseEqualScales) {
    for (Plane p : {Plane::xy, Plane::xz, Plane::yz}) {
        Figure fig = plane_figure(small_trace(), p);
        fig.render();
        const Mapping &m = fig.axes(0).mapping();
        const double ux = m.x.span() / (m.area.width - 1);
        const double uy = m.y.span() / (m.area.height - 1);
        EXPECT_NEAR(ux / uy, 1.0, 0.01);
    }
}

TEST(ReportFigures, PathErrorIsWaypointMinusTipInMil) {
    Trace t;
    t.waypoints_in = {{0, 0, 0}, {1, 0, 0}};
    for (int k = 0; k < 10; ++k) {
        pfr::run::TraceSample s;
        s.t = k * 1e-3;
        s.tip_in = {0.1 * k, 0.002, 0.0};
        t.samples.push_back(s);
    }
    pfr::run::Advance a;
    a.t = 5e-3;
    a.waypoint_in = {1.0, 0.0, 0.5};
    a.tip_in = {0.9995, 0.0003, 0.5};
    t.advances.push_back(a);
    Figure fig = path_error_figure(t);
    fig.render();
    const auto &top = fig.axes(0).series();
    EXPECT_NEAR(top[0].y[0], 0.5, 1e-9);  // X: 1.0 - 0.9995 in = 0.5 mil
    EXPECT_NEAR(top[1].y[0], -0.3, 1e-9); // Y
    EXPECT_NEAR(top[2].y[0], 0.0, 1e-9);  // Z
    const auto &bot = fig.axes(1).series();
    for (double d : bot[0].y) {
        EXPECT_NEAR(d, 2.0, 1e-9); // 0.002 in off the X axis = 2 mil
    }
}

TEST(ReportFigures, DistanceToPolylineFastEqualsBruteForce) {
    const unsigned seed = 20240601;
    std::printf("seed %u\n", seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-0.2, 1.2);
    const Trace &t = small_trace();
    std::vector<Vec3> pts;
    for (int i = 0; i < 3000; ++i) {
        pts.push_back({u(rng), u(rng), u(rng)});
    }
    for (size_t i = 0; i < t.samples.size(); i += 7) {
        pts.push_back(t.samples[i].tip_in);
    }
    pts.push_back({NAN, 0.0, 0.0});
    const std::vector<double> fast = distances_to_polyline(t.waypoints_in, pts);
    ASSERT_EQ(fast.size(), pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
        const double slow = distance_to_polyline(t.waypoints_in, pts[i]);
        if (std::isnan(slow)) {
            EXPECT_TRUE(std::isnan(fast[i]));
        } else {
            ASSERT_EQ(fast[i], slow) << "point " << i;
        }
    }
    EXPECT_DOUBLE_EQ(distance_to_polyline({{1, 1, 1}}, {1, 1, 3}), 2.0);
    EXPECT_TRUE(std::isnan(distance_to_polyline({}, {0, 0, 0})));
}

TEST(ReportRenderAll, WritesEveryFileWithStableNames) {
    TempDir dir;
    const auto files = render_all(small_trace(), dir.path().string(), fast_options());
    std::vector<std::string> names;
    for (const auto &f : files) {
        names.push_back(fs::path(f).filename().string());
        EXPECT_TRUE(fs::is_regular_file(f)) << f;
        EXPECT_GT(fs::file_size(f), 100u) << f;
    }
    const std::vector<std::string> want{"time_response.png", "time_response.csv", "phase_plane.png",
                                        "phase_plane.csv",   "plane_xy.png",      "plane_xy.csv",
                                        "plane_xz.png",      "plane_xz.csv",      "plane_yz.png",
                                        "plane_yz.csv",      "path_error.png",    "path_error.csv",
                                        "view3d.png",        "view3d.csv",        "drive.png",
                                        "drive.csv",         "index.html"};
    EXPECT_EQ(names, want);
    for (const auto &e : fs::directory_iterator(dir.path())) {
        EXPECT_EQ(e.path().extension() == ".tmp", false) << e.path();
    }
    const cv::Mat png = cv::imread((dir.path() / "view3d.png").string(), cv::IMREAD_COLOR);
    EXPECT_EQ(png.cols, 1600);
    EXPECT_EQ(png.rows, 1000);
    const std::string html = slurp(dir.path() / "index.html");
    for (const FigureSpec &s : figure_specs()) {
        EXPECT_NE(html.find("src=\"" + s.stem + ".png\""), std::string::npos) << s.stem;
    }
    EXPECT_NE(html.find("circle &lt;505 points&gt; &amp; &quot;quoted&quot;"), std::string::npos);
    EXPECT_NE(html.find("<th>completion time</th><td>4.00 s</td>"), std::string::npos);
    const std::string csv = slurp(dir.path() / "time_response.csv");
    EXPECT_EQ(csv.rfind("panel,series,x_label,y_label,x,y\n", 0), 0u);
    EXPECT_NE(csv.find("\nX,X actual (tip),time (s),X (in),"), std::string::npos);
    const std::string csv3 = slurp(dir.path() / "view3d.csv");
    EXPECT_EQ(csv3.rfind("panel,series,x (in),y (in),z (in)\n", 0), 0u);
}

TEST(ReportPng, EncodesEveryPixelAndTheSameBytesTwice) {
    // GIVEN a rendered figure (anti-aliased lines, text, every colour of the palette) and an image
    // of random pixels (nothing for zlib to find)
    const cv::Mat fig = path_error_figure(small_trace(), fast_options()).render();
    cv::Mat noise(97, 131, CV_8UC3);
    cv::randu(noise, 0, 256);
    for (const cv::Mat *img : {&fig, static_cast<const cv::Mat *>(&noise)}) {
        // WHEN it is encoded at the report's level and at 0 and 9
        for (int level : {3, 0, 9}) {
            const auto png = encode_png(*img, level);
            // THEN OpenCV's own decoder reads back every pixel, and encoding again gives the same
            // bytes
            const cv::Mat back = cv::imdecode(png, cv::IMREAD_COLOR);
            ASSERT_EQ(back.size(), img->size()) << "level " << level;
            EXPECT_EQ(cv::norm(back, *img, cv::NORM_INF), 0.0) << "level " << level;
            EXPECT_EQ(encode_png(*img, level), png) << "level " << level;
        }
    }
    // AND what is not an 8-bit BGR image is refused, not written
    EXPECT_THROW(encode_png(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), 3), std::runtime_error);
    EXPECT_THROW(encode_png(cv::Mat(), 3), std::runtime_error);
}

TEST(ReportRenderAll, IsByteIdenticalForIdenticalInputWhateverTheThreads) {
    // A cartesian run, and an articulated one (Table 7.1's figures too) made twice.
    const Trace helix_a = synthetic_helix_trace(6000, 60);
    const Trace helix_b = synthetic_helix_trace(6000, 60);
    for (auto [ta, tb] : {std::pair{&small_trace(), &small_trace()}, {&helix_a, &helix_b}}) {
        SCOPED_TRACE(ta->name);
        TempDir a;
        TempDir b;
        Options o1 = fast_options();
        Options o2 = fast_options();
        o1.tolerance_rad = 0.002;
        o2.tolerance_rad = 0.002;
        o1.threads = 1;
        o2.threads = 3;
        const auto fa = render_all(*ta, a.path().string(), o1);
        const auto fb = render_all(*tb, b.path().string(), o2);
        EXPECT_EQ(fa.size(), ta->joint_space_figures ? 27u : 17u);
        expect_same_files(fa, fb);
    }
}

TEST(ReportRenderAll, EmptySingleSampleAndNaNTracesRender) {
    Trace empty;
    Trace single;
    single.name = "single";
    single.waypoints_in = {{0.5, 0.5, 0.5}};
    pfr::run::TraceSample s;
    s.tip_in = {0.5, 0.5, 0.5};
    single.samples.push_back(s);
    single.advances.push_back({0, 0, 0.0, {0.5, 0.5, 0.5}, {0.5, 0.5, 0.5}});

    Trace nan = synthetic_circle_trace(2000, 40);
    nan.name = "nan";
    for (size_t i = 100; i < 300; ++i) {
        nan.samples[i].tip_in[0] = NAN;
        nan.samples[i].volt[1] = INFINITY;
        nan.samples[i].tip_vel_in_s[2] = NAN;
    }
    nan.samples[0].t = NAN;
    nan.waypoints_in[3] = {NAN, NAN, NAN};
    nan.advances[2].tip_in = {NAN, 0, 0};

    Trace all_nan = synthetic_circle_trace(500, 20);
    for (auto &x : all_nan.samples) {
        x.t = NAN;
        x.tip_in = {NAN, NAN, NAN};
        x.ref_in = {NAN, NAN, NAN};
    }

    for (const Trace *t : {&empty, &single, &nan, &all_nan}) {
        SCOPED_TRACE(t->name);
        TempDir dir;
        Options o;
        o.width = 640; // small: robustness, not looks
        o.height = 400;
        std::vector<std::string> files;
        ASSERT_NO_THROW(files = render_all(*t, dir.path().string(), o));
        EXPECT_EQ(files.size(), 17u);
        for (const auto &f : files) {
            EXPECT_TRUE(fs::is_regular_file(f)) << f;
        }
    }
}

TEST(ReportRenderAll, UnwritableTargetsGiveAClearErrorAndNoPartialFiles) {
    TempDir dir;
    // The output "directory" is a regular file.
    const fs::path file = dir.path() / "not-a-dir";
    std::ofstream(file) << "x";
    try {
        render_all(small_trace(), file.string());
        FAIL() << "expected ReportError";
    } catch (const ReportError &e) {
        EXPECT_EQ(e.path(), file.string());
        EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos);
    }
    // A figure's file name is taken by a directory: that file cannot be replaced.
    const fs::path out = dir.path() / "out";
    fs::create_directories(out / "plane_xz.png");
    Options small;
    small.width = 640;
    small.height = 400;
    try {
        render_all(small_trace(), out.string(), small);
        FAIL() << "expected ReportError";
    } catch (const ReportError &e) {
        EXPECT_EQ(e.path(), (out / "plane_xz.png").string());
        EXPECT_NE(std::string(e.what()).find("plane_xz.png"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(out / "plane_xz.png.tmp"));
    EXPECT_TRUE(fs::is_regular_file(out / "plane_xy.png")); // the ones before are complete
    EXPECT_THROW(write_file_atomic((dir.path() / "no" / "such" / "dir.txt").string(), "x"),
                 ReportError);
}

namespace {
// A hand-made trace: 2000 ticks of 50 us; joint voltages alternate +150/-150 with a duty of 3/4
// (mean +75 V) on X, 1/2 (mean 0) on Y and 1/4 (mean -75 V) on Z; one advance with a large error
// at t = 0.06 s and small ones elsewhere.
Trace duty_trace() {
    Trace t;
    t.name = "duty";
    t.tick_s = 50e-6;
    for (int i = 0; i < 2000; ++i) {
        pfr::run::TraceSample s;
        s.tick = static_cast<uint64_t>(i);
        s.t = i * 50e-6;
        const int ph = i % 4;
        s.volt = {ph < 3 ? 150.0 : -150.0, ph < 2 ? 150.0 : -150.0, ph < 1 ? 150.0 : -150.0};
        s.current_a = {s.volt[0] / 0.91, s.volt[1] / 0.91, s.volt[2] / 0.91};
        t.samples.push_back(s);
    }
    for (int k = 1; k < 10; ++k) {
        pfr::run::Advance a;
        a.index = static_cast<uint32_t>(k - 1);
        a.t = k * 0.01;
        a.waypoint_in = {0.1 * k, 0, 0};
        a.tip_in = {0.1 * k + (k == 6 ? 0.003 : 0.0004), 0, 0};
        t.advances.push_back(a);
        t.waypoints_in.push_back(a.waypoint_in);
    }
    return t;
}
} // namespace

TEST(ReportFigures, DriveShowsMeansAndAZoomAtTheLargestError) {
    // GIVEN a bang-bang drive with known duty cycles and the largest error at t = 0.06 s
    Figure fig = drive_figure(duty_trace());
    // THEN rows 1-2 carry the 20 ms means: +75 / 0 / -75 V away from the ends, to within one
    //      sample's share of the window (300 V / ~400 samples) ...
    const double want_v[3] = {75.0, 0.0, -75.0};
    for (size_t a = 0; a < 3; ++a) {
        const Series &mean = fig.axes(a).series().at(0);
        ASSERT_EQ(mean.y.size(), 2000u);
        for (size_t i = 400; i < 1600; ++i) {
            ASSERT_NEAR(mean.y[i], want_v[a], 0.76) << "joint " << a << " sample " << i;
        }
        const Series &cur = fig.axes(3 + a).series().at(0);
        EXPECT_NEAR(cur.y[1000], want_v[a] / 0.91, 0.76 / 0.91);
        // ... and row 3 the per-tick voltage over 3 ms centred on the worst advance
        const Series &zoom = fig.axes(6 + a).series().at(0);
        ASSERT_FALSE(zoom.x.empty());
        EXPECT_GE(zoom.x.front(), 0.06 - 1.5e-3 - 1e-12);
        EXPECT_LE(zoom.x.back(), 0.06 + 1.5e-3 + 1e-12);
        EXPECT_GE(zoom.x.size(), 59u); // the ticks within +-1.5 ms of 0.06 s
        EXPECT_LE(zoom.x.size(), 61u);
        for (double v : zoom.y) {
            EXPECT_EQ(std::fabs(v), 150.0);
        }
    }
    EXPECT_NO_THROW(fig.render());
}
