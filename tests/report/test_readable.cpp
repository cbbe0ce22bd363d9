// Figures people can read (issue 12): chattering signals drawn faint under a bold 20 ms mean, the
// switching curve on STEP phase planes, legends off the data, TrueType text, named CSV series,
// the desired path visible in the 3-D view.
// SPDX-License-Identifier: MIT
#include "pfr/report/figures.hpp"
#include "pfr/report/synthetic.hpp"
#include "report_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace pfr::report;
using namespace pfr::report::test;
using pfr::run::Trace;
using pfr::run::Vec3;

namespace {

constexpr double kTick = 50e-6;

// Pixels of exactly colour c inside r.
size_t count_in(const cv::Mat &img, cv::Rect r, Color c) {
    r &= cv::Rect(0, 0, img.cols, img.rows);
    const cv::Vec3b want(c.b, c.g, c.r);
    size_t n = 0;
    for (int y = r.y; y < r.y + r.height; ++y) {
        for (int x = r.x; x < r.x + r.width; ++x) {
            n += img.at<cv::Vec3b>(y, x) == want ? 1 : 0;
        }
    }
    return n;
}

const Series *find(const Axes &ax, const std::string &label) {
    for (const Series &s : ax.series()) {
        if (s.label == label) {
            return &s;
        }
    }
    return nullptr;
}

// One second of a slow loop (x = y = 0.5 + 0.4 sin(2 pi t), z = 0.5 + 0.2 cos(2 pi t)) whose
// velocity carries a +-5 in/s limit cycle of 6 ticks (3.3 kHz), like the servo's chatter.
Trace chatter_trace() {
    Trace t;
    t.name = "chatter";
    t.start_in = {0.5, 0.5, 0.5};
    for (int k = 0; k <= 100; ++k) {
        const double a = 2 * M_PI * k / 100.0;
        t.waypoints_in.push_back({0.5 + 0.4 * std::sin(a), 0.5 + 0.4 * std::sin(a), 0.5});
    }
    for (int i = 0; i < 20000; ++i) {
        pfr::run::TraceSample s;
        s.tick = static_cast<uint64_t>(i);
        s.t = i * kTick;
        const double x = 0.5 + 0.4 * std::sin(2 * M_PI * s.t);
        const double v = 0.4 * 2 * M_PI * std::cos(2 * M_PI * s.t);
        const double chat = (i % 6 < 3) ? 5.0 : -5.0;
        const double z = 0.5 + 0.2 * std::cos(2 * M_PI * s.t);
        const double vz = -0.2 * 2 * M_PI * std::sin(2 * M_PI * s.t);
        s.tip_in = {x, x, z + 0.0005 * chat};
        s.tip_vel_in_s = {v + chat, v - chat, vz + chat};
        t.samples.push_back(s);
    }
    return t;
}

// A single STEP from home to (0.5, 0.3, 0.1): a made-up bang-bang approach (no chatter).
Trace step_trace() {
    Trace t;
    t.name = "step";
    t.start_in = {0, 0, 0};
    t.waypoints_in = {{0.5, 0.3, 0.1}};
    for (int i = 0; i <= 600; ++i) {
        pfr::run::TraceSample s;
        s.t = i * kTick;
        const double u = std::min(1.0, s.t / 0.03);
        const double shape = u * u * (3 - 2 * u);
        const double dshape = 6 * u * (1 - u) / 0.03;
        for (int a = 0; a < 3; ++a) {
            s.tip_in[a] = t.waypoints_in[0][a] * shape;
            s.tip_vel_in_s[a] = t.waypoints_in[0][a] * dshape;
        }
        t.samples.push_back(s);
    }
    return t;
}

// A run's options JSON as run_info_t carries it (only what the curves need).
std::string options_json(const char *excitation, const char *kinematics = "cartesian") {
    std::ostringstream j;
    j << R"({"excitation":")" << excitation << R"(","adapt_km":false,)"
      << R"("kinematics":{"type":")" << kinematics << R"(","ro_in_per_rad":0.5},)"
      << R"("firmware":{"km_q16":[3885629,5914624,5075108],"vsat_q16":[9830400,9830400,9830400],)"
      << R"("k1_q16":[39322,39322,39322],"k_q16":[65536,65536,98304]}})";
    return j.str();
}

} // namespace

TEST(ReportReadable, RunningMeanAndChatterDetection) {
    // GIVEN 1 s of ticks: a square wave of 6 ticks around 2, and a smooth ramp
    std::vector<double> ts;
    std::vector<double> sq;
    std::vector<double> ramp;
    for (int i = 0; i < 20000; ++i) {
        ts.push_back(i * kTick);
        sq.push_back(2.0 + ((i % 6 < 3) ? 1.0 : -1.0));
        ramp.push_back(i * kTick * 3.0);
    }
    // THEN the 20 ms mean of the square wave is 2 (401 samples: within one sample's share) ...
    const std::vector<double> m = running_mean(ts, sq, kMeanWindowS);
    ASSERT_EQ(m.size(), ts.size());
    for (size_t i = 400; i < 19600; ++i) {
        ASSERT_NEAR(m[i], 2.0, 2.0 / 400) << i;
    }
    // ... NaN samples are skipped, not counted as zeros
    std::vector<double> holes = sq;
    for (size_t i = 1000; i < 1100; ++i) {
        holes[i] = NAN;
    }
    EXPECT_NEAR(running_mean(ts, holes, kMeanWindowS)[1050], 2.0, 2.0 / 300);
    // ... the square wave chatters, the ramp does not, nor does a chatter shorter than 5 windows
    EXPECT_TRUE(chatters(ts, sq));
    EXPECT_FALSE(chatters(ts, ramp));
    const std::vector<double> ts_short(ts.begin(), ts.begin() + 1500); // 75 ms
    EXPECT_FALSE(chatters(ts_short, sq));
}

TEST(ReportReadable, ChatteringPhasePlaneIsFaintTicksUnderABoldMean) {
    // GIVEN a run whose velocity chatters +-5 in/s
    const Trace t = chatter_trace();
    Figure fig = phase_plane_figure(t);
    const cv::Mat img = fig.render();
    for (size_t a = 0; a < 3; ++a) {
        SCOPED_TRACE(a);
        const Axes &ax = fig.axes(a);
        const std::string name = std::string(a == 0 ? "X" : a == 1 ? "Y" : "Z") + " tip";
        const Series *raw = find(ax, name + " (every tick)");
        const Series *mean = find(ax, name + " (mean over 20 ms)");
        ASSERT_NE(raw, nullptr);
        ASSERT_NE(mean, nullptr);
        // THEN the ticks are thin and faint, the mean bold in the axis colour, drawn on top
        EXPECT_EQ(raw->style.width, 1.0);
        EXPECT_EQ(raw->style.color, lighten(axis_color(a), 0.62));
        EXPECT_GE(mean->style.width, 3.0);
        EXPECT_EQ(mean->style.color, axis_color(a));
        EXPECT_LT(raw->z_order, mean->z_order);
        // ... the mean is the running mean of position and velocity
        std::vector<double> ts;
        std::vector<double> v;
        for (const auto &s : t.samples) {
            ts.push_back(s.t);
            v.push_back(s.tip_vel_in_s[a]);
        }
        EXPECT_EQ(mean->y, running_mean(ts, v, kMeanWindowS));
        // ... and the picture is a line, not a band: the mean's colour is a thin share of the
        //     panel (a 3-px closed curve), the faint colour far more, and the mean stays within
        //     0.3 in/s of the smooth velocity away from the ends (the chatter averages out)
        const cv::Rect area = ax.mapping().area;
        const double share_mean = static_cast<double>(count_in(img, area, axis_color(a))) /
                                  static_cast<double>(area.area());
        EXPECT_GT(share_mean, 0.002);
        EXPECT_LT(share_mean, 0.06);
        EXPECT_GT(count_in(img, area, lighten(axis_color(a), 0.62)),
                  count_in(img, area, axis_color(a)));
        for (size_t i = 1000; i < 19000; i += 97) {
            const double smooth = a == 2 ? -0.2 * 2 * M_PI * std::sin(2 * M_PI * ts[i])
                                         : 0.4 * 2 * M_PI * std::cos(2 * M_PI * ts[i]);
            ASSERT_NEAR(mean->y[i], smooth, 0.3) << i;
        }
    }
    // A smooth step is drawn tick by tick, bold, with no mean
    Figure step = phase_plane_figure(step_trace());
    step.render();
    EXPECT_NE(find(step.axes(0), "X tip"), nullptr);
    EXPECT_EQ(find(step.axes(0), "X tip (mean over 20 ms)"), nullptr);
}

TEST(ReportReadable, PathErrorDistanceIsFaintTicksUnderABoldMeanWhenItChatters) {
    Trace t = chatter_trace();
    // the distance to the path (in the plane z = 0.5) chatters with the Z wiggle (+-0.5 mil)
    Figure fig = path_error_figure(t);
    const cv::Mat img = fig.render();
    const Axes &bot = fig.axes(1);
    const Series *raw = find(bot, "distance (every tick)");
    const Series *mean = find(bot, "distance (mean over 20 ms)");
    ASSERT_NE(raw, nullptr);
    ASSERT_NE(mean, nullptr);
    EXPECT_EQ(raw->style.width, 1.0);
    EXPECT_EQ(mean->style.color, okabe_ito::reddish_purple);
    EXPECT_GT(count_in(img, bot.mapping().area, okabe_ito::reddish_purple), 500u);
}

TEST(ReportReadable, StepPhasePlaneHasTheSwitchingCurveOfTheServoParameters) {
    // GIVEN a STEP run's servo parameters (Q15.16 as the firmware gets them)
    Options o;
    o.servo = servo_from_options_json(options_json("step"));
    ASSERT_TRUE(o.servo.drawable());
    const double km[3] = {3885629 / 65536.0, 5914624 / 65536.0, 5075108 / 65536.0};
    const double vsat = 150.0;
    const double k1 = 39322 / 65536.0;
    const double k[3] = {1.0, 1.0, 1.5};
    const double ro = 0.5;
    const Trace t = step_trace();
    Figure fig = phase_plane_figure(t, o);
    const cv::Mat img = fig.render();
    for (size_t a = 0; a < 3; ++a) {
        SCOPED_TRACE(a);
        const Series *c = find(fig.axes(a), std::string(a == 0   ? "X"
                                                        : a == 1 ? "Y"
                                                                 : "Z") +
                                                " switching curve");
        ASSERT_NE(c, nullptr);
        // THEN every point is X' = A*K1*sqrt|E| (A = sqrt(2 KM VSAT)) in motor units, braked
        //      along K*C' = X', in tip units: v = ro * X'(E = e / ro) / K
        const double A = std::sqrt(2.0 * km[a] * vsat);
        const double w = t.waypoints_in[0][a];
        size_t finite = 0;
        double xlo = INFINITY;
        double xhi = -INFINITY;
        for (size_t i = 0; i < c->x.size(); ++i) {
            if (!std::isfinite(c->x[i])) {
                continue;
            }
            ++finite;
            xlo = std::min(xlo, c->x[i]);
            xhi = std::max(xhi, c->x[i]);
            const double e = w - c->x[i];
            const double want = ro * A * k1 * std::sqrt(std::fabs(e) / ro) / k[a];
            ASSERT_NEAR(c->y[i], e < 0 ? -want : want, 1e-9 * (1 + want)) << i;
        }
        EXPECT_GT(finite, 100u);
        // ... from the start to the waypoint, ending at rest there
        EXPECT_DOUBLE_EQ(xlo, 0.0);
        EXPECT_DOUBLE_EQ(xhi, w);
        // ... and it is drawn: black dashes in the panel
        EXPECT_GT(count_in(img, fig.axes(a).mapping().area, okabe_ito::black), 50u);
    }
    // No curve for a RAMP run, a robot whose tip is not the joints scaled, or a long path
    for (const auto &[json, trace] : {std::pair{options_json("ramp"), step_trace()},
                                      std::pair{options_json("step", "articulated"), step_trace()},
                                      std::pair{options_json("step"), chatter_trace()}}) {
        Options q;
        q.servo = servo_from_options_json(json);
        Figure f = phase_plane_figure(trace, q);
        EXPECT_EQ(find(f.axes(0), "X switching curve"), nullptr) << json;
    }
    // Unknown parameters give no curve and no error
    EXPECT_FALSE(servo_from_options_json("not json").drawable());
    EXPECT_FALSE(servo_from_options_json("{}").drawable());
}

namespace {
// No drawn data point of the panel's series lies inside its legend.
void expect_legend_off_the_data(const Axes &ax) {
    const cv::Rect lr = ax.legend_rect();
    ASSERT_GT(lr.area(), 0) << ax.title();
    const Mapping &m = ax.mapping();
    size_t inside = 0;
    for (const Series &s : ax.series()) {
        for (const auto &run : s.drawn) {
            for (size_t i : run) {
                inside += lr.contains(m.pixel(s.x[i], s.y[i])) ? 1 : 0;
            }
        }
    }
    EXPECT_EQ(inside, 0u) << ax.title();
}
} // namespace

TEST(ReportReadable, BestLegendGoesWhereItCoversNoData) {
    // GIVEN a panel with data in every corner
    Figure full;
    Axes &ax = full.add_axes();
    std::vector<double> x;
    std::vector<double> y;
    for (int i = 0; i <= 2000; ++i) {
        x.push_back(i / 2000.0);
        y.push_back((i % 2) ? 1.0 : -1.0); // a solid band from -1 to 1
    }
    Style st;
    st.color = okabe_ito::blue;
    ax.plot(x, y, st, "band");
    ax.set_title("full");
    full.render();
    // THEN the legend is outside the plot area, on the right
    EXPECT_EQ((ax.legend_rect() & ax.mapping().area).area(), 0);
    EXPECT_GE(ax.legend_rect().x, ax.mapping().area.x + ax.mapping().area.width);
    expect_legend_off_the_data(ax);

    // GIVEN data only in the lower half: the legend goes inside, in an upper corner
    Figure low;
    Axes &bx = low.add_axes();
    bx.plot({0.0, 1.0}, {0.0, 0.1}, st, "low line");
    bx.set_ylim(0.0, 1.0);
    low.render();
    EXPECT_EQ((bx.legend_rect() & bx.mapping().area), bx.legend_rect());
    EXPECT_LT(bx.legend_rect().y, bx.mapping().area.y + bx.mapping().area.height / 2);
    expect_legend_off_the_data(bx);

    // The path error figure (its legends covered data before): both legends off the data
    Options o;
    o.tolerance_in = 0.001;
    Figure pe = path_error_figure(synthetic_circle_trace(6000, 120), o);
    pe.render();
    expect_legend_off_the_data(pe.axes(0));
    expect_legend_off_the_data(pe.axes(1));
    Figure pc = path_error_figure(chatter_trace(), o);
    pc.render();
    expect_legend_off_the_data(pc.axes(0));
    expect_legend_off_the_data(pc.axes(1));
}

TEST(ReportReadable, TextIsSetInATrueTypeFontWhenOneIsInstalled) {
    const std::string file = report_font_file();
    if (file.empty()) {
        GTEST_SKIP() << "no DejaVuSans.ttf (fonts-dejavu-core): the Hershey fallback is in use";
    }
    EXPECT_NE(file.find("DejaVuSans"), std::string::npos) << file;
    ASSERT_TRUE(truetype_text()) << "font file " << file << " but no TrueType text";
    // The plus-minus sign is drawn as one glyph, not spelt out: the title "±" differs from
    // "+/-" and from "?" (what Hershey draws for a character it lacks), and is not blank
    auto title_pixels = [](const std::string &t) {
        Figure f(400, 200);
        f.set_title(t);
        return f.render();
    };
    const cv::Mat pm = title_pixels("\u00b1 \u00b5 q\u2081");
    const cv::Mat ascii = title_pixels("+/- u q1");
    const cv::Mat unknown = title_pixels("? ? q?");
    EXPECT_LT(share(pm, kBackground), 0.999);
    EXPECT_GT(cv::norm(pm, ascii, cv::NORM_L1), 0.0);
    EXPECT_GT(cv::norm(pm, unknown, cv::NORM_L1), 0.0);
}

TEST(ReportReadable, EveryCsvSeriesIsNamed) {
    Options o;
    o.tolerance_in = 0.001;
    o.tolerance_rad = 0.001;
    const Trace circle = synthetic_circle_trace(6000, 120);
    const Trace helix = synthetic_helix_trace(6000, 60);
    for (const Trace *t : {&circle, &helix}) {
        for (const FigureSpec &spec : figure_specs(*t)) {
            SCOPED_TRACE(spec.stem);
            Figure fig = spec.build(*t, o);
            fig.render();
            std::istringstream csv(fig.csv());
            std::string line;
            std::getline(csv, line); // header
            std::set<std::string> names;
            while (std::getline(csv, line)) {
                // panel,series,...: the second field (quoted when it holds a comma)
                size_t c1 = 0;
                if (line[0] == '"') {
                    c1 = line.find("\",", 1) + 1;
                } else {
                    c1 = line.find(',');
                }
                ASSERT_NE(c1, std::string::npos) << line;
                std::string rest = line.substr(c1 + 1);
                names.insert(rest[0] == '"' ? rest.substr(1, rest.find('"', 1) - 1)
                                            : rest.substr(0, rest.find(',')));
            }
            EXPECT_FALSE(names.empty());
            for (const std::string &n : names) {
                EXPECT_FALSE(n.empty());
                EXPECT_NE(n.rfind("series ", 0), 0u) << n;
            }
        }
    }
    Figure pe = path_error_figure(circle, o);
    pe.render();
    const std::string csv = pe.csv();
    EXPECT_NE(csv.find(",tolerance \u00b11 mil,time (s),error (mil),"), std::string::npos);
    EXPECT_NE(csv.find(",tolerance \u22121 mil,time (s),error (mil),"), std::string::npos);
}

TEST(ReportReadable, DriveMeansAreOnePointPerTwentyMilliseconds) {
    const Trace t = chatter_trace(); // 1 s
    Figure fig = drive_figure(t);
    fig.render();
    const Series *bold = find(fig.axes(0), "X voltage (mean of each 20 ms)");
    const Series *faint = find(fig.axes(0), "X voltage (running mean over 20 ms)");
    ASSERT_NE(bold, nullptr);
    ASSERT_NE(faint, nullptr);
    EXPECT_LT(faint->z_order, bold->z_order);
    ASSERT_EQ(bold->x.size(), 50u); // blocks centred at 10, 30, ..., 990 ms
    for (size_t i = 0; i < bold->x.size(); ++i) {
        EXPECT_NEAR(bold->x[i], 0.01 + 0.02 * static_cast<double>(i), kTick / 2 + 1e-12);
    }
}

TEST(ReportReadable, ThreeDViewDrawsTheDesiredPathOnTopOfTheTip) {
    Figure fig = view3d_figure(synthetic_circle_trace(6000, 120));
    const cv::Mat img = fig.render();
    const Axes &ax = fig.axes(0);
    const Series *tip = find(ax, "actual tip");
    const Series *desired = find(ax, "desired path");
    ASSERT_NE(tip, nullptr);
    ASSERT_NE(desired, nullptr);
    EXPECT_GT(desired->z_order, tip->z_order);
    EXPECT_LT(desired->style.width, tip->style.width);
    EXPECT_EQ(desired->style.dash, Dash::dashed);
    // both show: black dashes and the blue tip around them
    EXPECT_GT(count_in(img, ax.mapping().area, okabe_ito::black), 300u);
    EXPECT_GT(count_in(img, ax.mapping().area, okabe_ito::blue), 1500u);
}

TEST(ReportReadable, PtosRunsCurveIsThePtosLaw) {
    // GIVEN a run record of the PTOS profile (firmware.profile 1, alpha and omega in Q15.16)
    const std::string json = R"({"excitation": "step", "kinematics": {"type": "cartesian",
        "ro_in_per_rad": 0.5}, "firmware": {"profile": 1, "km_q16": [3447194, 19385549, 6212812],
        "vsat_q16": [9830400, 9830400, 9830400], "k1_q16": [39322, 39322, 39322],
        "k_q16": [65536, 65536, 65536], "alpha_q16": [58982, 58982, 58982],
        "omega_q16": [131072000, 131072000, 131072000]}})";
    const ServoCurves c = servo_from_options_json(json);
    ASSERT_TRUE(c.ptos);
    ASSERT_TRUE(c.drawable());
    // THEN the curve is f(E) of firmware/core/servo.c's "PTOS": linear within yl = a/omega^2,
    //      the parabola at alpha*a minus a*h/omega beyond (a = KM*VSAT, h = sqrt(alpha/2)), in
    //      tip units v = ro * f(e / ro); continuous at yl
    const double km = 3447194 / 65536.0, a = km * 150.0, al = 58982 / 65536.0, om = 2000.0;
    const double h = std::sqrt(al / 2.0), yl = a / (om * om);
    for (double e_rad : {0.1 * yl, 0.9 * yl, 1.1 * yl, 0.01, 0.5, 2.0}) {
        const double f =
            e_rad <= yl ? om * h * e_rad : std::sqrt(2.0 * al * a * e_rad) - a * h / om;
        EXPECT_NEAR(c.tip_velocity(0, 0.5 * e_rad), 0.5 * f, 1e-9 * (1 + f)) << e_rad;
        EXPECT_NEAR(c.tip_velocity(0, -0.5 * e_rad), -0.5 * f, 1e-9 * (1 + f)) << e_rad;
    }
    EXPECT_NEAR(c.tip_velocity(0, 0.5 * yl * (1 - 1e-9)), c.tip_velocity(0, 0.5 * yl * (1 + 1e-9)),
                1e-6);
}
