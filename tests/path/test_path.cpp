// Path generator: Table 7.1 goldens, properties of shipped and seeded random paths, the
// tangent case, lines, slow motion, repeats, CARSC scaling and CARLI limiting, name lookup.
// SPDX-License-Identifier: MIT
#include "check.hpp"
#include "pfr/path/io.hpp"
#include "pfr/path/path.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <unistd.h>

namespace pp = pfr::path;
using pfr::path::test::expect_path_properties;
using pp::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Golden {
    const char *name;
    std::size_t table71; // Goodway 1987, Table 7.1 "NUMBER OF POINTS"
    std::size_t ours;    // what this generator gives (regression pin)
    double max_step;     // the step the file uses, inches
};

// Source: Goodway 1987, Table 7.1 (Articulated Robot Arm Path Movement): PATH2 .. PATH7.
const Golden kGolden[] = {
    {"linear-1", 80, 75, 0.05},   {"linear-2", 139, 130, 0.05}, {"circle", 505, 503, 0.01},
    {"helix-1", 231, 229, 0.05},  {"helix-2", 420, 417, 0.05},  {"linear-3", 233, 230, 0.025},
    {"sinusoid", 345, 345, 0.06},
};

pp::SegmentSpec line_to(const Vec3 &p) {
    pp::SegmentSpec s;
    s.kind = pp::SegmentKind::Line;
    s.to = p;
    return s;
}

pp::SegmentSpec line_next() {
    pp::SegmentSpec s;
    s.kind = pp::SegmentKind::Line;
    s.target = pp::LineTarget::Next;
    return s;
}

pp::SegmentSpec explicit_seg(double x0, double x1, std::string y, std::string z) {
    pp::SegmentSpec s;
    s.kind = pp::SegmentKind::Explicit;
    s.range = {x0, x1};
    s.y = std::move(y);
    s.z = std::move(z);
    return s;
}

pp::SegmentSpec parametric_seg(double t0, double t1, std::string x, std::string y, std::string z) {
    pp::SegmentSpec s;
    s.kind = pp::SegmentKind::Parametric;
    s.range = {t0, t1};
    s.x = std::move(x);
    s.y = std::move(y);
    s.z = std::move(z);
    return s;
}

std::string num(double v) {
    return pp::format_number(v);
}

} // namespace

// GIVEN the seven shipped thesis paths WHEN generated THEN each count is within 15 % of
// Table 7.1 (the thesis' own counts: source Goodway 1987 Table 7.1), and equals our pinned count.
TEST(PathGolden, ShippedCountsMatchTable71) {
    for (const Golden &g : kGolden) {
        SCOPED_TRACE(g.name);
        const pp::PathSpec spec = pp::load_spec(g.name);
        EXPECT_EQ(spec.max_step, Vec3::Constant(g.max_step));
        const pp::Path path = pp::generate(spec);
        const double rel = (static_cast<double>(path.points()) - static_cast<double>(g.table71)) /
                           static_cast<double>(g.table71);
        std::printf("%-9s %4zu points (Table 7.1: %3zu, %+5.1f %%), max step %g\n", g.name,
                    path.points(), g.table71, 100.0 * rel, g.max_step);
        EXPECT_LE(std::abs(rel), 0.15);
        EXPECT_EQ(path.points(), g.ours) << "regression: the generator's count changed";
    }
}

TEST(PathProperty, ShippedPaths) {
    for (const Golden &g : kGolden) {
        SCOPED_TRACE(g.name);
        const pp::PathSpec spec = pp::load_spec(g.name);
        const pp::Path path = pp::generate(spec);
        expect_path_properties(spec, path);
        EXPECT_FALSE(path.description.empty());
        // Every shipped path stays in the unit cube.
        EXPECT_GE(path.bbox_min.minCoeff(), 0.0);
        EXPECT_LE(path.bbox_max.maxCoeff(), 1.0 + 1e-12);
    }
}

// Native cross-checks of the curves (not through muparser): the circle and helices lie on their
// cylinder, the helix z follows t, the sinusoid follows |sin 6 pi x|, |cos 9 pi x|.
TEST(PathProperty, ShippedCurvesNative) {
    {
        // Both halves and the repeat between them lie on the circle of radius 0.5.
        const pp::Path p = pp::load("circle");
        const std::size_t first = p.segments[1].first;
        const std::size_t end = p.segments[3].first + p.segments[3].count;
        for (std::size_t k = first; k < end; ++k) {
            const Vec3 &w = p.waypoints[k];
            EXPECT_NEAR(std::hypot(w.x() - 0.5, w.y() - 0.5), 0.5, 1e-9) << k;
            EXPECT_EQ(w.z(), 0.5);
        }
    }
    for (const char *name : {"helix-1", "helix-2"}) {
        const pp::Path p = pp::load(name);
        const double turns = std::string(name) == "helix-1" ? 3 : 6;
        const auto &seg = p.segments[1];
        for (std::size_t k = seg.first; k < seg.first + seg.count; ++k) {
            const Vec3 &w = p.waypoints[k];
            const double t = p.param[k];
            EXPECT_NEAR(w.x(), 0.5 * std::cos(t) + 0.5, 1e-12);
            EXPECT_NEAR(w.y(), 0.5 * std::sin(t) + 0.5, 1e-12);
            EXPECT_NEAR(w.z(), t / (2 * turns * kPi), 1e-12);
        }
        EXPECT_NEAR(p.waypoints[seg.first + seg.count - 1].z(), 1.0, 1e-15);
    }
    {
        const pp::Path p = pp::load("sinusoid");
        EXPECT_EQ(p.start, Vec3(1.0, 0.0, 1.0));
        for (std::size_t k = 0; k < p.points(); ++k) {
            const Vec3 &w = p.waypoints[k];
            EXPECT_NEAR(w.y(), std::abs(std::sin(6 * kPi * w.x())), 1e-12);
            EXPECT_NEAR(w.z(), std::abs(std::cos(9 * kPi * w.x())), 1e-12);
        }
        EXPECT_EQ(p.waypoints.back().x(), 0.0);
    }
}

// Seeded random chains of lines, explicit and parametric curves with random per-axis maxima,
// slow factors and dt. Seed printed; override with PFR_TEST_SEED.
TEST(PathProperty, RandomSeeded) {
    unsigned seed = 19870601u;
    if (const char *env = std::getenv("PFR_TEST_SEED")) {
        seed = static_cast<unsigned>(std::strtoul(env, nullptr, 10));
    }
    std::printf("PathProperty.RandomSeeded seed=%u\n", seed);
    RecordProperty("seed", static_cast<int>(seed));
    std::mt19937 rng(seed);
    auto U = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
    auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
    std::size_t total_points = 0;
    for (int trial = 0; trial < 60; ++trial) {
        SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
        pp::PathSpec spec;
        spec.name = "random";
        spec.max_step = Vec3(U(0.004, 0.05), U(0.004, 0.05), U(0.004, 0.05));
        spec.slow = pick(3) == 0 ? U(0.5, 3.0) : 1.0;
        spec.dt = U(0.01, 0.5);
        spec.keep_repeats = pick(2) == 0;
        spec.constants = {{"k", U(1.0, 12.0)}};
        const int n = 2 + pick(5);
        for (int i = 0; i < n; ++i) {
            switch (pick(3)) {
            case 0: {
                pp::SegmentSpec s =
                    pick(4) == 0 ? pp::SegmentSpec{} : line_to(Vec3(U(0, 1), U(0, 1), U(0, 1)));
                if (pick(4) == 0) {
                    s.kind = pp::SegmentKind::Line;
                    s.target = pp::LineTarget::Home;
                }
                spec.segments.push_back(s);
                break;
            }
            case 1: {
                // y = a + b sin(c x + d), z = e + f cos(k y) + h x: inside the unit cube.
                const double x0 = U(0, 1), x1 = U(0, 1);
                if (std::abs(x1 - x0) < 1e-3) {
                    break;
                }
                spec.segments.push_back(line_next());
                spec.segments.push_back(
                    explicit_seg(x0, x1,
                                 num(U(0.3, 0.7)) + " + " + num(U(-0.2, 0.2)) + "*sin(" +
                                     num(U(0.5, 15)) + "*x + " + num(U(0, 6)) + ")",
                                 num(U(0.35, 0.45)) + " + " + num(U(-0.15, 0.15)) + "*cos(k*y) + " +
                                     num(U(-0.2, 0.2)) + "*x"));
                if (pick(3) == 0) {
                    spec.segments.back().max_step =
                        Vec3(U(0.002, 0.03), U(0.002, 0.03), U(0.002, 0.03));
                }
                break;
            }
            default: {
                // A helix-like curve with random radii, rates and rise.
                const double t1 = U(0.5, 12.0);
                spec.segments.push_back(line_next());
                pp::SegmentSpec s = parametric_seg(
                    0.0, t1, "0.5 + " + num(U(-0.4, 0.4)) + "*cos(" + num(U(0.2, 4)) + "*t)",
                    "0.5 + " + num(U(-0.4, 0.4)) + "*sin(" + num(U(0.2, 4)) + "*t + 1)",
                    num(U(0.05, 0.3)) + " + " + num(U(0.0, 0.6) / t1) + "*t");
                if (pick(2) == 0) {
                    s.dt = U(0.001, 1.0);
                }
                if (pick(3) == 0) {
                    s.slow = U(0.5, 4.0);
                }
                spec.segments.push_back(s);
                break;
            }
            }
        }
        if (spec.segments.empty()) {
            spec.segments.push_back(line_to(Vec3(0.5, 0.5, 0.5)));
        }
        const pp::Path path = pp::generate(spec);
        expect_path_properties(spec, path);
        total_points += path.points();
        if (HasFatalFailure()) {
            return;
        }
    }
    std::printf("PathProperty.RandomSeeded: %zu waypoints checked\n", total_points);
}

// The thesis hit the vertical tangent at a circle's x extremes (VI.D.2, ROBPATH5). GIVEN the
// upper half circle from x = 1 to x = 0 at a 0.001 step WHEN generated THEN it completes with
// every step within 0.001 and close to the fewest steps possible (the half circle's
// largest-axis length is 4 r sin(pi/4) = 1.414 in).
TEST(PathCurve, CircleTangentNoStall) {
    for (const char *y : {"sqrt(abs(0.25 - (x-0.5)^2)) + 0.5", "sqrt(0.25 - (x-0.5)^2) + 0.5"}) {
        SCOPED_TRACE(y);
        pp::PathSpec spec;
        spec.start = Vec3(1.0, 0.5, 0.5);
        spec.max_step = Vec3::Constant(0.001);
        spec.segments.push_back(explicit_seg(1.0, 0.0, y, "0.5"));
        const pp::Path p = pp::generate(spec);
        expect_path_properties(spec, p);
        EXPECT_EQ(p.waypoints.back(), Vec3(0.0, 0.5, 0.5));
        const double ideal = 4 * 0.5 * std::sin(kPi / 4) / 0.001;
        EXPECT_GE(static_cast<double>(p.points()), ideal);
        EXPECT_LE(static_cast<double>(p.points()), ideal * 1.05);
    }
}

// GIVEN y = 0.5 + 0.3 cos(20 pi x) (period 0.1) and a 0.1 maximum step WHEN generated THEN the
// steps do not jump from crest to crest: the troughs (y = 0.2) are visited.
TEST(PathCurve, StepDoesNotSkipFeatures) {
    pp::PathSpec spec;
    spec.start = Vec3(0.0, 0.8, 0.5);
    spec.max_step = Vec3::Constant(0.1);
    spec.segments.push_back(explicit_seg(0.0, 1.0, "0.5 + 0.3*cos(20*pi*x)", "0.5"));
    const pp::Path p = pp::generate(spec);
    expect_path_properties(spec, p);
    EXPECT_LT(p.bbox_min.y(), 0.25);
    EXPECT_GE(p.points(), 120u); // 12 units of y travel at 0.1
}

// GIVEN a curve with a jump larger than the step WHEN generated THEN a PathError, not a hang.
TEST(PathCurve, JumpIsAnErrorNotAHang) {
    pp::PathSpec spec;
    spec.start = Vec3(0.0, 0.25, 0.5);
    spec.segments.push_back(explicit_seg(0.0, 1.0, "0.25 + 0.5*(x > 0.5)", "0.5"));
    try {
        (void)pp::generate(spec);
        FAIL() << "expected a PathError";
    } catch (const pp::PathError &e) {
        EXPECT_EQ(e.key(), "segment[1].x");
        EXPECT_NE(e.message().find("never reaches its finish"), std::string::npos) << e.what();
    }
}

// GIVEN a curve that stays still with keep_repeats = false WHEN generated THEN its steps (dropped
// repeats) count against max_points like waypoints do, in curves and in the lines after them, so
// such a path ends with a PathError instead of running span / dt steps.
TEST(PathCurve, DroppedRepeatsCountAgainstMaxPoints) {
    pp::PathSpec spec;
    spec.start = Vec3(0.5, 0.5, 0.5);
    spec.keep_repeats = false;
    spec.dt = 1.0;
    spec.segments.push_back(parametric_seg(0.0, 1000.0, "0.5", "0.5", "0.5")); // 1000 steps
    spec.segments.push_back(line_to(Vec3(0.6, 0.5, 0.5)));                     // 1 step
    spec.max_points = 1001;
    const pp::Path p = pp::generate(spec);
    EXPECT_EQ(p.points(), 1u);
    EXPECT_EQ(p.segments[0].count, 0u);
    for (const auto &[cap, key] : {std::pair<std::size_t, const char *>{1000, "segment[2]"},
                                   std::pair<std::size_t, const char *>{500, "segment[1]"}}) {
        SCOPED_TRACE(cap);
        spec.max_points = cap;
        try {
            (void)pp::generate(spec);
            ADD_FAILURE() << "expected a PathError";
        } catch (const pp::PathError &e) {
            EXPECT_EQ(e.key(), key);
            EXPECT_NE(e.message().find("more than max_points = " + std::to_string(cap) +
                                       " steps (0 waypoints and"),
                      std::string::npos)
                << e.what();
        }
    }
    // The cap itself is limited (memory, int32 waypoint indices downstream).
    spec.max_points = pp::kMaxPointsLimit + 1;
    EXPECT_THROW((void)pp::generate(spec), pp::PathError);
}

// HSTAR/FSTAR/FHOME: the limiting axis takes full steps, the others proportionally, the last
// point is the target.
TEST(PathLine, StepsAndProportions) {
    pp::PathSpec spec;
    spec.max_step = Vec3::Constant(0.1);
    spec.segments.push_back(line_to(Vec3(0.75, 0.5, 0.25)));
    pp::Path p = pp::generate(spec);
    expect_path_properties(spec, p);
    ASSERT_EQ(p.points(), 8u); // 0.75 / 0.1: seven full steps and a half one
    EXPECT_NEAR(p.waypoints[0].x(), 0.1, 1e-15);
    EXPECT_NEAR(p.waypoints[0].y(), 0.1 * 0.5 / 0.75, 1e-15);
    EXPECT_EQ(p.waypoints.back(), Vec3(0.75, 0.5, 0.25));
    // Per-axis maxima (MAXODX/Y/Z): y limited to 0.01 takes 50 steps.
    spec.max_step = Vec3(0.1, 0.01, 0.1);
    p = pp::generate(spec);
    expect_path_properties(spec, p);
    EXPECT_EQ(p.points(), 50u);
    EXPECT_NEAR(p.max_step_taken.y(), 0.01, 1e-15);
}

// FSTAR between coincident points inserts a repeat; keep_repeats = false drops it.
TEST(PathLine, RepeatsKeptOrDropped) {
    pp::PathSpec spec = pp::load_spec("circle");
    const std::size_t with = pp::generate(spec).points();
    spec.keep_repeats = false;
    const pp::Path without = pp::generate(spec);
    expect_path_properties(spec, without);
    EXPECT_EQ(without.points() + 1, with);
    EXPECT_EQ(without.segments[2].count, 0u);
    spec.keep_repeats = true;
    spec.segments[2].keep_repeats = false; // per segment
    EXPECT_EQ(pp::generate(spec).points() + 1, with);
}

// ACC: `slow` divides the maximum step of curve segments; lines keep theirs unless told.
TEST(PathSlow, DividesCurveSteps) {
    pp::PathSpec spec = pp::load_spec("helix-1");
    spec.dt = 1.0; // so the step limit, not DELT, sets the pace
    const pp::Path fast = pp::generate(spec);
    spec.slow = 2.0;
    const pp::Path slow = pp::generate(spec);
    expect_path_properties(spec, slow);
    EXPECT_EQ(slow.segments[1].max_step, Vec3::Constant(0.025));
    EXPECT_EQ(slow.segments[0].count, fast.segments[0].count); // HSTAR unchanged
    EXPECT_NEAR(static_cast<double>(slow.segments[1].count),
                2.0 * static_cast<double>(fast.segments[1].count), 3.0);
    spec.segments[0].slow = 2.0;
    EXPECT_EQ(pp::generate(spec).segments[0].count, 2 * fast.segments[0].count);
}

// CARSC (TRANSFOR calls CARSC(SF, MAX = 1)): with reference 1 a path inside the unit cube is only
// multiplied by SF; with reference 0 its largest coordinate becomes SF. Scaling up keeps every
// step within its maximum (the path is regenerated with finer steps).
TEST(PathScale, Carsc) {
    pp::PathSpec spec;
    spec.max_step = Vec3::Constant(0.02);
    spec.start = Vec3(0.5, 0.25, 0.0);
    spec.segments.push_back(
        parametric_seg(0.0, 2 * kPi, "0.25*cos(t) + 0.25", "0.25*sin(t) + 0.25", "t / (4*pi)"));
    spec.segments.push_back(line_to(Vec3(0.1, 0.1, 0.1)));
    const pp::Path plain = pp::generate(spec);
    EXPECT_NEAR(plain.bbox_max.maxCoeff(), 0.5, 1e-12);

    spec.scale = pp::Scale{1.0, 1.0}; // as TRANSFOR calls it: inside the cube, unchanged
    pp::Path p = pp::generate(spec);
    EXPECT_EQ(p.scale, 1.0);
    EXPECT_EQ(p.waypoints, plain.waypoints);

    spec.scale = pp::Scale{1.0, 0.0}; // normalise: largest coordinate -> 1
    p = pp::generate(spec);
    EXPECT_NEAR(p.scale, 2.0, 1e-9);
    EXPECT_NEAR(p.bbox_max.maxCoeff(), 1.0, 1e-12);
    expect_path_properties(spec, p);
    EXPECT_GT(p.points(), plain.points() * 19 / 10); // twice as far at the same step

    spec.scale = pp::Scale{0.5, 0.0};
    p = pp::generate(spec);
    EXPECT_NEAR(p.bbox_max.maxCoeff(), 0.5, 1e-12);
    EXPECT_EQ(p.points(), plain.points());
    expect_path_properties(spec, p);

    // A path beyond the cube is scaled down into it even with reference 1.
    pp::PathSpec big;
    big.segments.push_back(line_to(Vec3(1.0, 2.0, 4.0)));
    big.scale = pp::Scale{};
    p = pp::generate(big);
    EXPECT_NEAR(p.scale, 0.25, 1e-15);
    EXPECT_EQ(p.waypoints.back(), Vec3(0.25, 0.5, 1.0));
    expect_path_properties(big, p);
}

// CARLI: values beyond the workspace are clipped to it; without limiting they are an error.
TEST(PathScale, Carli) {
    pp::PathSpec spec;
    spec.max_step = Vec3::Constant(0.05);
    spec.start = Vec3(1.0, 0.5, 0.5);
    spec.segments.push_back(line_next());
    spec.segments.push_back(
        parametric_seg(0.0, 2 * kPi, "0.7*cos(t) + 0.5", "0.7*sin(t) + 0.5", "0.5"));
    EXPECT_THROW((void)pp::generate(spec), pp::PathError);
    spec.limit = true;
    const pp::Path p = pp::generate(spec);
    EXPECT_GT(p.limited, 0u);
    EXPECT_GE(p.bbox_min.minCoeff(), 0.0);
    EXPECT_LE(p.bbox_max.maxCoeff(), 1.0);
    Vec3 prev = p.start;
    for (const Vec3 &w : p.waypoints) {
        EXPECT_LE((w - prev).cwiseAbs().maxCoeff(), 0.05 * (1 + 1e-9));
        prev = w;
    }
    // Scaling and limiting together: SF 2 with reference 1 doubles, then clips to the cube.
    pp::PathSpec s2 = pp::load_spec("circle");
    s2.scale = pp::Scale{2.0, 1.0};
    s2.limit = true;
    const pp::Path c = pp::generate(s2);
    EXPECT_NEAR(c.scale, 2.0, 1e-12);
    EXPECT_EQ(c.bbox_max, Vec3::Ones());
    EXPECT_GT(c.limited, 0u);
}

TEST(PathLoad, NamesFilesAndList) {
    const auto list = pp::list_shipped();
    ASSERT_GE(list.size(), 7u);
    for (std::size_t i = 0; i < 7; ++i) {
        EXPECT_EQ(list[i].name, kGolden[i].name);
        EXPECT_FALSE(list[i].description.empty());
    }
    const std::string file = std::string(PFR_TEST_PATHS_DIR) + "/helix-1.toml";
    EXPECT_EQ(pp::load(file).points(), pp::load("helix-1").points());
    try {
        (void)pp::load("no-such-path");
        FAIL();
    } catch (const pp::PathError &e) {
        EXPECT_NE(std::string(e.what()).find("unknown path 'no-such-path'"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("helix-1"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)pp::load("missing/dir/x.toml"), pp::PathError);
}

TEST(PathLoad, PathsDirFromEnvironment) {
    const std::filesystem::path dir =
        std::filesystem::path(testing::TempDir()) / ("pfr-paths-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    {
        std::ofstream(dir / "tiny.toml") << "description = \"a tiny path\"\n"
                                            "[[segment]]\nkind = \"line\"\nto = [0.1, 0.2, 0.3]\n";
    }
    ::setenv("PFR_PATHS_DIR", dir.c_str(), 1);
    const pp::Path p = pp::load("tiny");
    const auto list = pp::list_shipped();
    ::unsetenv("PFR_PATHS_DIR");
    std::filesystem::remove_all(dir);
    EXPECT_EQ(p.points(), 3u);
    ASSERT_EQ(list.size(), 1u);
    EXPECT_EQ(list[0].description, "a tiny path");
}

// A spec built in code: constants, per-segment overrides, expression strings in numbers.
TEST(PathParse, ParseAndCodeAgree) {
    const std::string text = R"(
description = "code vs file"
max_step = [0.05, 0.04, 0.03]
dt = 0.2
[constants]
r = 0.25
turns = "2"
[[segment]]
kind = "line"
to = "next"
[[segment]]
kind = "parametric"
x = "r*cos(t) + 0.5"
y = "r*sin(t) + 0.5"
z = 0.5
t = [0, "2*pi*turns"]
max_step = 0.02
)";
    const pp::PathSpec fs = pp::parse_spec(text, "inline.toml");
    EXPECT_EQ(fs.name, "inline");
    ASSERT_EQ(fs.segments.size(), 2u);
    EXPECT_EQ(fs.segments[1].range[1], 4 * kPi);
    EXPECT_EQ(fs.segments[1].lines.x, 13);

    pp::PathSpec cs;
    cs.max_step = Vec3(0.05, 0.04, 0.03);
    cs.dt = 0.2;
    cs.constants = {{"r", 0.25}, {"turns", 2.0}};
    cs.segments.push_back(line_next());
    pp::SegmentSpec helix = parametric_seg(0.0, 4 * kPi, "r*cos(t) + 0.5", "r*sin(t) + 0.5", "0.5");
    helix.max_step = Vec3::Constant(0.02);
    cs.segments.push_back(helix);
    const pp::Path a = pp::generate(fs);
    const pp::Path b = pp::generate(cs);
    EXPECT_EQ(a.waypoints, b.waypoints);
    expect_path_properties(fs, a);
}

TEST(PathIo, CsvAndJson) {
    const pp::Path p = pp::load("linear-1");
    std::ostringstream csv;
    pp::write_csv(p, csv);
    const std::string c = csv.str();
    EXPECT_EQ(c.rfind("segment,x,y,z\n", 0), 0u);
    EXPECT_EQ(static_cast<std::size_t>(std::count(c.begin(), c.end(), '\n')), p.points() + 1);
    std::ostringstream json;
    pp::write_json(p, json);
    const std::string j = json.str();
    EXPECT_NE(j.find("\"points\":75"), std::string::npos);
    // every key with a length carries its unit (issue 12): inches
    EXPECT_NE(j.find("\"max_step_in\":["), std::string::npos);
    EXPECT_NE(j.find("\"start_in\":["), std::string::npos);
    EXPECT_NE(j.find("\"bbox_in\":{"), std::string::npos);
    EXPECT_NE(j.find("\"finish_in\":["), std::string::npos);
    EXPECT_EQ(j.find("\"max_step\":"), std::string::npos);
    EXPECT_NE(j.find("\"waypoints_in\":[[0.05,0.0125,0.025]"), std::string::npos)
        << j.substr(0, 400);

    const std::filesystem::path out = std::filesystem::path(testing::TempDir()) /
                                      ("pfr-io-" + std::to_string(::getpid()) + ".csv");
    pp::write_csv_file(p, out.string());
    std::ifstream in(out);
    std::stringstream back;
    back << in.rdbuf();
    EXPECT_EQ(back.str(), c);
    std::filesystem::remove(out);
}
