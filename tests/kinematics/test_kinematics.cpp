// Kinematics: TRANSFOR's routines against the listing (Goodway 1987, App. G) and hand-computed
// cases, round trips of the seven shipped paths and of seeded random points and joints, the CP1
// unwrap, the keep-out sphere, the reach check, option validation, the Jacobian, the cartesian
// robot. SPDX-License-Identifier: MIT
#include "pfr/kinematics/kinematics.hpp"
#include "pfr/path/path.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <string>

namespace pk = pfr::kinematics;
using pk::Elbow;
using pk::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;
const Vec3 kC(0.5, 0.5, 0.5);

const char *const kShipped[] = {"linear-1", "linear-2", "circle",  "helix-1",
                                "helix-2",  "linear-3", "sinusoid"};

pfr::path::Path shipped(const std::string &name) {
    return pfr::path::load(std::string(PFR_TEST_PATHS_DIR) + "/" + name + ".toml");
}

pk::ConversionOptions limited_opts(Elbow e = Elbow::kUp) {
    pk::ConversionOptions o;
    o.sph_limit = true;
    o.elbow = e;
    return o;
}

// SPHLI done independently: a point beyond the reach sphere moved radially onto it.
Vec3 sphere_limited(const Vec3 &p) {
    const Vec3 d = p - kC;
    const double r = d.norm();
    return r > 0.5 ? Vec3(kC + d * (0.5 / r)) : p;
}

void expect_vec_near(const Vec3 &a, const Vec3 &b, double tol, const std::string &what = "") {
    EXPECT_LE((a - b).cwiseAbs().maxCoeff(), tol)
        << what << ": (" << a.transpose() << ") vs (" << b.transpose() << ")";
}

std::string what_of(const std::function<void()> &f) {
    try {
        f();
    } catch (const std::exception &e) {
        return e.what();
    }
    return "<no exception>";
}

bool contains(const std::string &s, const std::string &sub) {
    return s.find(sub) != std::string::npos;
}

// A random point inside the reach sphere with lo <= rho <= hi.
Vec3 random_in_shell(std::mt19937_64 &rng, double lo, double hi) {
    std::normal_distribution<double> g;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Vec3 d(g(rng), g(rng), g(rng));
    d.normalize();
    const double r = std::cbrt(lo * lo * lo + u(rng) * (hi * hi * hi - lo * lo * lo));
    return kC + r * d;
}

} // namespace

// --- the listing's cases, hand-computed ------------------------------------------------------

// Source: App. G CARSP/SPART, eqns 7-1..7-6. (1, .5, .5): rho = .5; a = 0, b = c = .5 so
// theta = acos(1) = 0; f = sqrt(.5) so phi = acos(0) = pi/2; CP = (0, pi - pi/2 + acos(1), pi -
// 2 acos(1)) = (0, pi/2, pi): the arm straight and horizontal along +x.
TEST(Transfor, StraightHorizontalArm) {
    const Vec3 s = pk::carsp({1.0, 0.5, 0.5});
    expect_vec_near(s, {0.5, 0.0, kPi / 2}, 1e-15);
    expect_vec_near(pk::spart(s), {0.0, kPi / 2, kPi}, 1e-15);
    expect_vec_near(pk::carsp_listing({1.0, 0.5, 0.5}), s, 1e-12);
}

// (.5, .5, 1): b = 0 -> theta = 0 (listing); phi = acos(.5 / .5) = 0; CP = (0, pi, pi): the arm
// straight up.
TEST(Transfor, StraightUpAndDown) {
    const Vec3 up = pk::carsp({0.5, 0.5, 1.0});
    EXPECT_EQ(up[1], 0.0);
    EXPECT_EQ(up[2], 0.0);
    EXPECT_DOUBLE_EQ(up[0], 0.5);
    expect_vec_near(pk::spart(up), {0.0, kPi, kPi}, 1e-15);
    const Vec3 down = pk::carsp({0.5, 0.5, 0.0});
    EXPECT_EQ(down[1], 0.0);
    EXPECT_DOUBLE_EQ(down[2], kPi);
    expect_vec_near(pk::spart(down), {0.0, 0.0, kPi}, 1e-15);
    // The listing's b = 0 case gives exactly the same.
    EXPECT_EQ(pk::carsp_listing({0.5, 0.5, 1.0})[1], 0.0);
    EXPECT_EQ(pk::carsp_listing({0.5, 0.5, 0.0})[1], 0.0);
}

// theta around the XY plane: (.5, 1, .5) -> pi/2; (0, .5, .5) -> pi; (.5, 0, .5) -> 3 pi/2, the
// listing's POS(I,2) < .5 branch (2 pi - acos(0)).
TEST(Transfor, ThetaQuadrants) {
    EXPECT_NEAR(pk::carsp({0.5, 1.0, 0.5})[1], kPi / 2, 1e-15);
    EXPECT_NEAR(pk::carsp({0.0, 0.5, 0.5})[1], kPi, 1e-15);
    EXPECT_NEAR(pk::carsp({0.5, 0.0, 0.5})[1], 3 * kPi / 2, 1e-15);
    EXPECT_NEAR(pk::carsp({0.9, 0.1, 0.5})[1], 7 * kPi / 4, 1e-15);
    for (const Vec3 &p : {Vec3(0.5, 1.0, 0.5), Vec3(0.0, 0.5, 0.5), Vec3(0.5, 0.0, 0.5),
                          Vec3(0.9, 0.1, 0.5), Vec3(0.1, 0.1, 0.2)}) {
        expect_vec_near(pk::carsp_listing(p), pk::carsp(p), 1e-12, "listing");
    }
    // Just below the x axis: theta just below 2 pi (never 2 pi itself).
    const double t = pk::carsp({0.9, 0.5 - 1e-9, 0.5})[1];
    EXPECT_LT(t, 2 * kPi);
    EXPECT_NEAR(t, 2 * kPi - 2.5e-9, 1e-15);
    EXPECT_EQ(pk::carsp({0.9, 0.5 - 1e-300, 0.5})[1], 0.0);
}

// rho = .25: CP3 = pi - 2 acos(.5) = pi/3; CP2 = pi - pi/2 + pi/3 = 5 pi/6 (up), pi/6 (down).
TEST(Transfor, HalfReach) {
    const Vec3 s = pk::carsp({0.75, 0.5, 0.5});
    expect_vec_near(pk::spart(s, Elbow::kUp), {0.0, 5 * kPi / 6, kPi / 3}, 1e-15);
    expect_vec_near(pk::spart(s, Elbow::kDown), {0.0, kPi / 6, kPi / 3}, 1e-15);
}

// The centre: rho = 0 -> phi = 0 and b = 0 -> theta = 0 (listing); SPART gives the thesis' home
// "(0.0, 3pi/2, 0.0)" (Ch. VII.D): alpha = acos(0) = pi/2, CP2 = pi + pi/2, CP3 = pi - pi = 0.
TEST(Transfor, CentreIsTheThesisHome) {
    const Vec3 s = pk::carsp(kC);
    EXPECT_EQ(s, Vec3::Zero());
    EXPECT_EQ(pk::carsp_listing(kC), Vec3::Zero());
    expect_vec_near(pk::spart(s), {0.0, 3 * kPi / 2, 0.0}, 1e-15);
    expect_vec_near(pk::spart_listing(s), {0.0, 3 * kPi / 2, 0.0}, 1e-15);
    expect_vec_near(pk::spcar(pk::artsp({0.0, 3 * kPi / 2, 0.0})), kC, 1e-16);
}

// Elbow down changes only CP2, by -2 acos(2 rho) (Ch. VII.B assumption 2).
TEST(Transfor, ElbowDownChangesOnlyCp2) {
    std::mt19937_64 rng(7);
    for (int i = 0; i < 1000; ++i) {
        const Vec3 s = pk::carsp(random_in_shell(rng, 0.01, 0.5));
        const Vec3 up = pk::spart(s, Elbow::kUp), down = pk::spart(s, Elbow::kDown);
        EXPECT_EQ(up[0], down[0]);
        EXPECT_EQ(up[2], down[2]);
        EXPECT_NEAR(up[1] - down[1], 2 * std::acos(2 * s[0]), 1e-7);
    }
}

// Ordinary points: the well-conditioned forms agree with the listing's acos forms to ~1e-7
// (the acos forms themselves are only that good near +-1).
TEST(Transfor, AgreesWithListing) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worst = 0.0;
    for (int i = 0; i < 100000; ++i) {
        const Vec3 p(u(rng), u(rng), u(rng));
        const Vec3 a = pk::carsp(p), b = pk::carsp_listing(p);
        EXPECT_NEAR(a[0], b[0], 1e-15);
        double dt = std::abs(a[1] - b[1]);
        dt = std::min(dt, 2 * kPi - dt); // 0 and 2 pi are the same angle
        worst = std::max({worst, dt, std::abs(a[2] - b[2])});
        if (a[0] <= 0.5) {
            for (const Elbow e : {Elbow::kUp, Elbow::kDown}) {
                const Vec3 q = pk::spart(a, e);
                expect_vec_near(q, pk::spart_listing(a, e), 1e-7, "spart");
                expect_vec_near(pk::artsp(q, e), pk::artsp_listing(q, e), 1e-7, "artsp");
            }
        }
    }
    EXPECT_LT(worst, 1e-7);
}

// Why not the listing's forms: acos(1 - e) has error ~ sqrt(eps). A point 1e-10 off the x axis
// at b = .4: the exact theta is 2.5e-10; atan2 gets it to the last bit, the listing's acos
// cannot see it.
TEST(Transfor, ListingFormLosesDigitsNearOne) {
    const Vec3 p(0.9, 0.5 + 1e-10, 0.5);
    const double exact = std::atan((p.y() - 0.5) / 0.4); // p.y() - 0.5 is exact (Sterbenz)
    EXPECT_NEAR(pk::carsp(p)[1], exact, 1e-24);
    EXPECT_GT(std::abs(pk::carsp_listing(p)[1] - exact), 1e-10);
    // Same for alpha = acos(2 rho) near the sphere: the round trip of rho = .5 - 1e-14.
    const Vec3 s(0.5 - 1e-14, 1.0, 1.0);
    EXPECT_NEAR(pk::artsp(pk::spart(s))[0], s[0], 1e-16);
}

// The circle lies on the sphere: rho above 0.5 by round-off is no error and no NaN.
TEST(Transfor, OnTheSphere) {
    for (const double rho : {0.5, 0.5 + 1e-16, 0.5 * (1 + 4e-16), 0.5 + 1e-12}) {
        const Vec3 q = pk::spart({rho, 1.0, 1.0});
        ASSERT_TRUE(q.allFinite()) << rho;
        EXPECT_EQ(q[2], kPi);
        EXPECT_NEAR(pk::artsp(q)[0], 0.5, 1e-16);
    }
    EXPECT_THROW((void)pk::spart({0.5 + 1e-9, 1.0, 1.0}), std::domain_error);
    EXPECT_THROW((void)pk::spart({-0.1, 1.0, 1.0}), std::domain_error);
    EXPECT_THROW((void)pk::spart({std::nan(""), 1.0, 1.0}), std::domain_error);
    EXPECT_TRUE(std::isnan(pk::spart_listing({0.5 + 1e-9, 1.0, 1.0})[1])); // what acos does

    // The shipped circle's curve points (without the lines from home): no limiting needed.
    const auto path = shipped("circle");
    const auto &up = path.segments[1], &lo = path.segments[3];
    std::vector<Vec3> ring(path.waypoints.begin() + static_cast<long>(up.first),
                           path.waypoints.begin() + static_cast<long>(lo.first + lo.count));
    const pk::ArticulatedKinematics k;
    const pk::JointPath jp = k.to_joints(ring.front(), ring);
    EXPECT_EQ(jp.limited, 0u);
    for (std::size_t i = 0; i < ring.size(); ++i) {
        ASSERT_TRUE(jp.q[i].allFinite()) << i;
        EXPECT_NEAR(jp.q[i][2], kPi, 1e-7) << i; // CP3 = pi: the arm straight
        expect_vec_near(jp.tip[i], ring[i], 1e-12, "circle " + std::to_string(i));
    }
}

// --- scaling and limiting, the listing's semantics -------------------------------------------

TEST(Transfor, Carli) {
    std::vector<Vec3> p = {{1.2, -0.3, 0.5}, {0.2, 0.3, 0.4}, {1.0, 1.0, 3.0}};
    EXPECT_EQ(pk::carli(p), 2u);
    EXPECT_EQ(p[0], Vec3(1.0, -0.3, 0.5)); // only values > 1 are clipped
    EXPECT_EQ(p[1], Vec3(0.2, 0.3, 0.4));
    EXPECT_EQ(p[2], Vec3(1.0, 1.0, 1.0));
}

TEST(Transfor, Carsc) {
    // MAX = 1 (TRANSFOR's call): a path inside the unit cube is only multiplied by SF.
    std::vector<Vec3> p = {{0.2, 0.5, 0.25}, {0.1, 0.0, 0.4}};
    const auto p0 = p;
    EXPECT_EQ(pk::carsc(p, 1.0, 1.0), 1.0);
    EXPECT_EQ(p, p0);
    EXPECT_DOUBLE_EQ(pk::carsc(p, 0.5, 1.0), 0.5);
    EXPECT_EQ(p[0], Vec3(0.1, 0.25, 0.125));
    // MAX grows to the largest coordinate: normalised to SF.
    std::vector<Vec3> q = {{2.0, 0.5, 0.25}, {0.1, 4.0, 0.4}};
    EXPECT_DOUBLE_EQ(pk::carsc(q, 1.0, 1.0), 0.25);
    EXPECT_EQ(q[1], Vec3(0.025, 1.0, 0.1));
    // MAX = 0: the largest coordinate becomes SF; all zero: nothing happens.
    std::vector<Vec3> r = {{0.25, 0.5, 0.0}};
    EXPECT_DOUBLE_EQ(pk::carsc(r, 1.0, 0.0), 2.0);
    EXPECT_EQ(r[0], Vec3(0.5, 1.0, 0.0));
    std::vector<Vec3> z = {{0.0, -1.0, 0.0}};
    EXPECT_EQ(pk::carsc(z, 3.0, 0.0), 1.0);
    EXPECT_EQ(z[0], Vec3(0.0, -1.0, 0.0));
}

TEST(Transfor, SphliSphscUspsc) {
    std::vector<Vec3> s = {{0.6, 1.0, 2.0}, {0.4, 1.0, 2.0}, {0.5, 0.0, 0.0}};
    EXPECT_EQ(pk::sphli(s), 1u);
    EXPECT_EQ(s[0], Vec3(0.5, 1.0, 2.0));
    EXPECT_EQ(s[1], Vec3(0.4, 1.0, 2.0));

    // SPHSC(1, .5): max rho <= .5 -> unchanged; max rho .866 -> every rho times .5 / .866.
    std::vector<Vec3> in = {{0.3, 1.0, 1.0}, {0.5, 2.0, 2.0}};
    auto a = in;
    EXPECT_EQ(pk::sphsc(a, 1.0, 0.5), 1.0);
    EXPECT_EQ(a, in);
    const double r0 = std::sqrt(0.75);
    std::vector<Vec3> b = {{r0, 1.0, 1.0}, {0.25, 2.0, 2.0}};
    EXPECT_DOUBLE_EQ(pk::sphsc(b, 1.0, 0.5), 1.0 / (2 * r0));
    EXPECT_DOUBLE_EQ(b[0][0], 0.5);
    EXPECT_DOUBLE_EQ(b[1][0], 0.25 * 0.5 / r0);
    EXPECT_EQ(b[1][1], 2.0); // angles untouched
    // SF / (2 MAX): SF = .5 halves a path reaching the sphere.
    auto c = in;
    EXPECT_DOUBLE_EQ(pk::sphsc(c, 0.5, 0.5), 0.5);
    EXPECT_DOUBLE_EQ(c[0][0], 0.15);
    // MAX = 0 and rho all 0: nothing.
    std::vector<Vec3> z = {{0.0, 1.0, 1.0}};
    EXPECT_EQ(pk::sphsc(z, 1.0, 0.0), 1.0);

    std::vector<Vec3> u = {{0.25, 1.0, 2.0}};
    pk::uspsc(u, 2.0);
    EXPECT_EQ(u[0], Vec3(0.5, 1.0, 2.0));
}

// --- unwrap ------------------------------------------------------------------------------------

TEST(Unwrap, BothWays) {
    EXPECT_NEAR(pk::unwrap_near(0.1, 2 * kPi - 0.1), 2 * kPi + 0.1, 1e-15); // up through 2 pi
    EXPECT_NEAR(pk::unwrap_near(2 * kPi - 0.1, 0.1), -0.1, 1e-15);          // down through 0
    EXPECT_NEAR(pk::unwrap_near(0.2, 6 * kPi + 0.1), 6 * kPi + 0.2, 1e-14);
    EXPECT_NEAR(pk::unwrap_near(3.0, 3.1), 3.0, 0.0);
    EXPECT_EQ(pk::unwrap_near(1.0, std::nan("")), 1.0);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-50.0, 50.0);
    for (int i = 0; i < 10000; ++i) {
        const double a = u(rng), p = u(rng), w = pk::unwrap_near(a, p);
        EXPECT_LE(std::abs(w - p), kPi + 1e-12);
        const double k = (w - a) / (2 * kPi);
        EXPECT_NEAR(k, std::round(k), 1e-12);
    }
}

// A circle in z = .6 crossing theta = 0 both ways: CP1 continuous, no 2 pi jump.
TEST(Unwrap, PathThroughZeroBothWays) {
    const pk::ArticulatedKinematics k;
    for (const double dir : {1.0, -1.0}) {
        std::vector<Vec3> w;
        for (int i = 1; i <= 200; ++i) {
            const double t = 5.5 + dir * 0.01 * i; // up: 5.5 -> 7.5; down: 5.5 -> 3.5
            w.emplace_back(0.5 + 0.3 * std::cos(t), 0.5 + 0.3 * std::sin(t), 0.6);
        }
        const Vec3 s(0.5 + 0.3 * std::cos(5.5), 0.5 + 0.3 * std::sin(5.5), 0.6);
        const pk::JointPath jp = k.to_joints(s, w);
        EXPECT_NEAR(jp.start_q[0], 5.5, 1e-12);
        for (int i = 0; i < 200; ++i) {
            EXPECT_NEAR(jp.q[static_cast<std::size_t>(i)][0], 5.5 + dir * 0.01 * (i + 1), 1e-12);
        }
        EXPECT_NEAR(jp.max_joint_step[0], 0.01, 1e-12);
    }
}

// helix-1 goes round 3 times: CP1 grows by 6 pi over the helix, never stepping by more than a
// small angle. With the lines: home (0, 0, 0) is at theta 5 pi/4, HSTAR to (1, .5, 0) turns on
// to 2 pi, the helix to 8 pi, FHOME back by 3 pi/4: a range of 6.75 pi.
TEST(Unwrap, HelixGoesRound) {
    const auto path = shipped("helix-1");
    const pk::JointPath jp =
        pk::ArticulatedKinematics(limited_opts()).to_joints(path.start, path.waypoints);
    double lo = jp.start_q[0], hi = jp.start_q[0];
    for (const auto &q : jp.q) {
        lo = std::min(lo, q[0]);
        hi = std::max(hi, q[0]);
    }
    EXPECT_NEAR(hi - lo, 6.75 * kPi, 1e-9);
    EXPECT_NEAR(jp.q.back()[0] - jp.start_q[0], 6 * kPi, 1e-9); // home again, 3 turns on
    EXPECT_LT(jp.max_joint_step[0], 0.5); // DELT = 0.1 rad per helix step; the lines are smaller
}

// On the vertical axis theta is arbitrary (CARSP: 0): the base keeps its angle.
TEST(Unwrap, VerticalAxisKeepsBaseAngle) {
    const Vec3 s(0.5 + 0.3 * std::cos(2.0), 0.5 + 0.3 * std::sin(2.0), 0.5);
    const std::vector<Vec3> w = {{0.5, 0.5, 0.9},
                                 {0.5 + 0.3 * std::cos(2.1), 0.5 + 0.3 * std::sin(2.1), 0.5}};
    const pk::JointPath jp = pk::ArticulatedKinematics().to_joints(s, w);
    EXPECT_NEAR(jp.q[0][0], 2.0, 1e-12);
    EXPECT_NEAR(jp.q[1][0], 2.1, 1e-12);
    expect_vec_near(jp.tip[0], w[0], 1e-12);
}

// --- round trips -------------------------------------------------------------------------------

// Every waypoint of the seven shipped paths (spherical limiting, both elbows): the direct
// conversion to_tip(q[i]) is the limited point to 1e-12 in.
TEST(RoundTrip, ShippedPaths) {
    for (const char *name : kShipped) {
        const auto path = shipped(name);
        std::size_t outside = (path.start - kC).norm() > 0.5 + 1e-12 ? 1 : 0;
        for (const auto &w : path.waypoints) {
            outside += (w - kC).norm() > 0.5 + 1e-12 ? 1 : 0;
        }
        for (const Elbow e : {Elbow::kUp, Elbow::kDown}) {
            pk::ConversionOptions o = limited_opts(e);
            if (std::string(name) == "linear-3") {
                o.keep_out = 0.0; // it passes through the centre (see KeepOutDefault)
            }
            const pk::ArticulatedKinematics k(o);
            const pk::JointPath jp = k.to_joints(path.start, path.waypoints);
            ASSERT_EQ(jp.q.size(), path.points());
            ASSERT_EQ(jp.tip.size(), path.points());
            EXPECT_LE(jp.roundtrip_error, 1e-12) << name;
            EXPECT_EQ(jp.limited, outside) << name;
            expect_vec_near(jp.start_tip, sphere_limited(path.start), 1e-12, name);
            for (std::size_t i = 0; i < path.points(); ++i) {
                expect_vec_near(jp.tip[i], sphere_limited(path.waypoints[i]), 1e-12,
                                std::string(name) + " " + std::to_string(i));
                EXPECT_EQ(jp.tip[i], k.to_tip(jp.q[i]));
            }
        }
    }
}

// 10^5 seeded random points inside the sphere, outside the keep-out: tip -> joints -> tip to
// 1e-12 in, pointwise and as one path, both elbows.
TEST(RoundTrip, RandomPoints) {
    std::mt19937_64 rng(20240601);
    std::vector<Vec3> w(100000);
    for (auto &p : w) {
        p = random_in_shell(rng, 0.1, 0.5);
    }
    for (const Elbow e : {Elbow::kUp, Elbow::kDown}) {
        double worst = 0.0;
        for (const auto &p : w) {
            worst = std::max(
                worst,
                (pk::spcar(pk::artsp(pk::spart(pk::carsp(p), e), e)) - p).cwiseAbs().maxCoeff());
        }
        EXPECT_LE(worst, 1e-12);
        pk::ConversionOptions o;
        o.elbow = e;
        const pk::JointPath jp = pk::ArticulatedKinematics(o).to_joints(w.front(), w);
        EXPECT_LE(jp.roundtrip_error, 1e-12);
        EXPECT_EQ(jp.limited, 0u);
        for (std::size_t i = 0; i < w.size(); ++i) {
            ASSERT_LE((jp.tip[i] - w[i]).norm(), 1e-12) << i;
        }
    }
}

// Joints -> tip -> joints: random joints in range (CP3 in (0, pi), phi = pi - CP2 +- a in
// (0, pi), margins keeping theta and phi defined) come back, CP1 modulo 2 pi.
TEST(RoundTrip, RandomJoints) {
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> cp1(-20.0, 20.0), cp3(1e-3, kPi - 1e-3),
        phi(1e-3, kPi - 1e-3);
    for (const Elbow e : {Elbow::kUp, Elbow::kDown}) {
        pk::ConversionOptions o;
        o.elbow = e;
        const pk::ArticulatedKinematics k(o);
        const double sgn = e == Elbow::kUp ? 1.0 : -1.0;
        for (int i = 0; i < 100000; ++i) {
            const double q3 = cp3(rng), a = 0.5 * (kPi - q3);
            const Vec3 q(cp1(rng), kPi - phi(rng) + sgn * a, q3);
            const Vec3 back = pk::spart(pk::carsp(k.to_tip(q)), e);
            const double d1 = pk::unwrap_near(back[0], q[0]) - q[0];
            ASSERT_LE(std::abs(d1), 1e-9) << i;
            ASSERT_LE(std::abs(back[1] - q[1]), 1e-9) << i;
            ASSERT_LE(std::abs(back[2] - q[2]), 1e-9) << i;
        }
    }
}

// USPSC in to_tip scales rho; the round-trip error is measured without it.
TEST(RoundTrip, UspscScalesTheTip) {
    pk::ConversionOptions o;
    o.sph_scale = 0.5; // rho *= .5 / (2 * .5)
    o.usp_scale = 2.0; // undone on the way back (TRANSFOR's SF = 1 / SMAX idea)
    const pk::ArticulatedKinematics k(o);
    const std::vector<Vec3> w = {{0.9, 0.5, 0.5}, {0.5, 0.2, 0.7}};
    const pk::JointPath jp = k.to_joints({0.5, 0.8, 0.5}, w);
    EXPECT_LE(jp.roundtrip_error, 1e-12);
    expect_vec_near(jp.tip[0], w[0], 1e-12);
    expect_vec_near(jp.tip[1], w[1], 1e-12);
    expect_vec_near(jp.start_tip, {0.5, 0.8, 0.5}, 1e-12);
    EXPECT_NEAR(jp.q[0][2], pk::spart({0.2, 0.0, kPi / 2})[2], 1e-15); // commanded rho .2
}

// --- options in to_joints ------------------------------------------------------------------------

TEST(Conversion, ScalingMakesShippedPathsReachable) {
    const auto path = shipped("linear-1");
    pk::ConversionOptions o;
    o.sph_scale = 1.0; // SPHSC(1, .5): the start's rho .866 -> .5, the rest in proportion
    const pk::JointPath jp = pk::ArticulatedKinematics(o).to_joints(path.start, path.waypoints);
    EXPECT_EQ(jp.limited, 0u);
    const double k = 0.5 / std::sqrt(0.75);
    expect_vec_near(jp.start_tip, kC + (path.start - kC) * k, 1e-12);
    for (std::size_t i = 0; i < path.points(); ++i) {
        expect_vec_near(jp.tip[i], kC + (path.waypoints[i] - kC) * k, 1e-12);
    }
}

TEST(Conversion, CartesianLimitAndScale) {
    pk::ConversionOptions o;
    o.car_limit = true;
    o.car_scale = 1.0;
    o.car_scale_max = 1.0;
    // CARLI clips 1.3 -> 1; CARSC(1, 1) then leaves the unit cube alone: (1, .5, .5).
    const pk::JointPath jp =
        pk::ArticulatedKinematics(o).to_joints({0.7, 0.5, 0.5}, {{1.3, 0.5, 0.5}});
    EXPECT_EQ(jp.limited, 1u);
    expect_vec_near(jp.tip[0], {1.0, 0.5, 0.5}, 1e-15);
    // CARSC(.8, 0): the largest coordinate becomes .8.
    o.car_limit = false;
    o.car_scale = 0.8;
    o.car_scale_max = 0.0;
    const pk::JointPath j2 =
        pk::ArticulatedKinematics(o).to_joints({0.5, 0.5, 0.8}, {{0.5, 0.5, 1.0}});
    expect_vec_near(j2.tip[0], {0.4, 0.4, 0.8}, 1e-12);
    expect_vec_near(j2.start_tip, {0.4, 0.4, 0.64}, 1e-12);
}

TEST(Conversion, OutsideTheReachSphere) {
    const auto path = shipped("helix-1");
    try {
        (void)pk::ArticulatedKinematics().to_joints(path.start, path.waypoints);
        FAIL();
    } catch (const pk::KinematicsError &e) {
        EXPECT_EQ(e.index, pk::KinematicsError::kStart);
        EXPECT_EQ(std::string(e.what()),
                  "start (0, 0, 0): rho 0.866025 > 0.5: outside the reach sphere; use spherical "
                  "limiting (--sph-limit) or scaling (--sph-scale)");
    }
    // A waypoint: the first one past the sphere.
    const std::vector<Vec3> w = {
        {0.65, 0.5, 0.5}, {0.75, 0.5, 0.5}, {1.1, 0.5, 0.5}, {1.2, 0.5, 0.5}};
    try {
        (void)pk::ArticulatedKinematics().to_joints(kC + Vec3(0.2, 0, 0), w);
        FAIL();
    } catch (const pk::KinematicsError &e) {
        EXPECT_EQ(e.index, 2u);
        EXPECT_EQ(e.point, w[2]);
        EXPECT_TRUE(contains(e.what(), "waypoint 3 (1.1, 0.5, 0.5): rho 0.6 > 0.5")) << e.what();
    }
    // Scaling past the sphere without limiting: the message says so.
    pk::ConversionOptions o;
    o.sph_scale = 1.5;
    const std::string m =
        what_of([&] { (void)pk::ArticulatedKinematics(o).to_joints(path.start, path.waypoints); });
    EXPECT_TRUE(contains(m, "start (0, 0, 0): rho 0.75 > 0.5 after spherical scaling "
                            "(--sph-scale 1.5)"))
        << m;
    o.sph_limit = true; // ... and limiting after the scaling brings it back (SPHLI, SPHSC, SPHLI)
    const pk::JointPath jp = pk::ArticulatedKinematics(o).to_joints(path.start, path.waypoints);
    EXPECT_LE(jp.roundtrip_error, 1e-12);
}

TEST(Conversion, KeepOut) {
    // A line through the centre, 0.01 in steps: the first waypoint inside 0.1 in is rejected.
    std::vector<Vec3> w;
    for (int i = 1; i <= 60; ++i) {
        w.emplace_back(0.205 + 0.01 * i, 0.5, 0.5);
    }
    std::size_t first = 0;
    while ((w[first] - kC).norm() >= 0.1) {
        ++first;
    }
    try {
        (void)pk::ArticulatedKinematics().to_joints({0.205, 0.5, 0.5}, w);
        FAIL();
    } catch (const pk::KinematicsError &e) {
        EXPECT_EQ(e.index, first);
        EXPECT_EQ(first, 19u); // x = .405
        EXPECT_TRUE(contains(e.what(), "waypoint 20 (0.405, 0.5, 0.5): 0.095 in from the arm's "
                                       "centre (0.5, 0.5, 0.5): inside the keep-out sphere of "
                                       "radius 0.1 in (--keep-out)"))
            << e.what();
    }
    // A smaller sphere lets it pass closer; the start inside is named as the start.
    pk::ConversionOptions o;
    o.keep_out = 0.05;
    try {
        (void)pk::ArticulatedKinematics(o).to_joints(kC, w);
        FAIL();
    } catch (const pk::KinematicsError &e) {
        EXPECT_EQ(e.index, pk::KinematicsError::kStart);
        EXPECT_TRUE(contains(e.what(), "start (0.5, 0.5, 0.5): 0 in from")) << e.what();
        EXPECT_TRUE(contains(e.what(), "radius 0.05 in")) << e.what();
    }
    // What the arm is commanded counts: SPHSC shrinking a point into the sphere.
    o.keep_out = 0.1;
    o.sph_scale = 0.3; // rho *= .3 / (2 * .5)
    const std::string m = what_of([&] {
        (void)pk::ArticulatedKinematics(o).to_joints({1.0, 0.5, 0.5}, {{0.5, 0.5, 0.8}});
    });
    EXPECT_TRUE(contains(m, "waypoint 1 (0.5, 0.5, 0.8): 0.09 in from")) << m;
    EXPECT_TRUE(contains(m, "commanded as (0.5, 0.5, 0.59)")) << m;
}

TEST(Conversion, NonFinite) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    const std::vector<Vec3> w = {{0.6, 0.5, 0.5}, {0.7, 0.5, 0.5}, {0.7, nan, 0.5}};
    const pk::ArticulatedKinematics a;
    const pk::CartesianKinematics c;
    for (const pk::Kinematics *k :
         {static_cast<const pk::Kinematics *>(&a), static_cast<const pk::Kinematics *>(&c)}) {
        try {
            (void)k->to_joints({0.8, 0.5, 0.5}, w);
            FAIL() << k->name();
        } catch (const pk::KinematicsError &e) {
            EXPECT_EQ(e.index, 2u);
            EXPECT_EQ(std::string(e.what()), "waypoint 3 (0.7, nan, 0.5): non-finite coordinate");
        }
        const std::string m = what_of([&] { (void)k->to_joints({inf, 0.5, 0.5}, {}); });
        EXPECT_EQ(m, "start (inf, 0.5, 0.5): non-finite coordinate");
    }
}

TEST(Conversion, BadOptions) {
    const auto bad = [](const std::function<void(pk::ConversionOptions &)> &set) {
        pk::ConversionOptions o;
        set(o);
        return what_of([&] { (void)pk::ArticulatedKinematics(o); });
    };
    const double nan = std::nan("");
    for (const double v : {0.5, 0.7, -0.1, nan}) {
        EXPECT_TRUE(contains(bad([&](auto &o) { o.keep_out = v; }),
                             "--keep-out: must be in [0, 0.5) (0 = off)"));
    }
    EXPECT_TRUE(contains(bad([](auto &o) { o.keep_out = 0.0; }), "<no exception>"));
    EXPECT_TRUE(contains(bad([](auto &o) { o.sph_scale = -1; }), "--sph-scale: "));
    EXPECT_TRUE(contains(bad([&](auto &o) { o.sph_scale = nan; }), "--sph-scale: "));
    EXPECT_TRUE(contains(bad([](auto &o) { o.car_scale = -0.5; }), "--car-scale: "));
    EXPECT_TRUE(contains(bad([](auto &o) { o.car_scale_max = -1; }), "--car-scale-max: "));
    EXPECT_TRUE(contains(bad([](auto &o) { o.sph_scale_max = -1; }), "--sph-scale-max: "));
    EXPECT_TRUE(contains(bad([](auto &o) { o.usp_scale = 0; }), "--usp-scale: "));
    EXPECT_TRUE(contains(bad([](auto &) {}), "<no exception>"));
    EXPECT_THROW(pk::validate([] {
                     pk::ConversionOptions o;
                     o.usp_scale = -2;
                     return o;
                 }()),
                 std::invalid_argument);
    EXPECT_THROW((void)pk::CartesianKinematics{0.0}, std::invalid_argument);
    EXPECT_THROW((void)pk::CartesianKinematics{nan}, std::invalid_argument);
}

// --- velocity ----------------------------------------------------------------------------------

TEST(Velocity, MatchesFiniteDifferences) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-4.0, 4.0), q3(0.1, 3.0);
    for (const Elbow e : {Elbow::kUp, Elbow::kDown}) {
        for (const double usp : {1.0, 2.0}) {
            pk::ConversionOptions o;
            o.elbow = e;
            o.usp_scale = usp;
            const pk::ArticulatedKinematics k(o);
            for (int i = 0; i < 1000; ++i) {
                const Vec3 q(u(rng), u(rng), q3(rng)), qd(u(rng), u(rng), u(rng));
                const double h = 1e-6;
                const Vec3 fd = (k.to_tip(q + h * qd) - k.to_tip(q - h * qd)) / (2 * h);
                expect_vec_near(k.tip_velocity(q, qd), fd, 1e-8, "velocity");
            }
        }
    }
    const pk::CartesianKinematics c(0.5);
    EXPECT_EQ(c.tip_velocity(Vec3::Zero(), {2.0, -4.0, 1.0}), Vec3(1.0, -2.0, 0.5));
}

// --- the cartesian robot -----------------------------------------------------------------------

TEST(Cartesian, LeadScrew) {
    const pk::CartesianKinematics k(0.5);
    EXPECT_EQ(k.name(), "cartesian");
    EXPECT_EQ(pk::ArticulatedKinematics().name(), "articulated");
    const auto path = shipped("linear-1");
    const pk::JointPath jp = k.to_joints(path.start, path.waypoints);
    EXPECT_EQ(jp.start_q, path.start * 2.0);
    for (std::size_t i = 0; i < path.points(); ++i) {
        EXPECT_EQ(jp.q[i], path.waypoints[i] / 0.5);
        EXPECT_EQ(jp.tip[i], path.waypoints[i]);
    }
    EXPECT_EQ(jp.roundtrip_error, 0.0);
    EXPECT_EQ(jp.limited, 0u);
    for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(jp.max_joint_step[j], path.max_step_taken[j] / 0.5, 1e-12);
        const std::size_t i = jp.max_step_index[j];
        const Vec3 prev = i == 0 ? path.start : path.waypoints[i - 1];
        EXPECT_NEAR(std::abs(path.waypoints[i][j] - prev[j]) / 0.5, jp.max_joint_step[j], 1e-15);
    }
}

// --- the keep-out default against the shipped paths --------------------------------------------

// Closest approach to the centre and the largest joint step of every shipped path (spherical
// limiting, elbow up): the default keep-out (0.1 in) rejects none of them but linear-3, which
// passes through the centre. Printed for the comment in kinematics.hpp.
TEST(KeepOutDefault, ShippedPaths) {
    const pk::ConversionOptions def;
    EXPECT_EQ(def.keep_out, 0.1);
    std::printf("%-9s %6s %7s %20s %9s\n", "path", "points", "closest", "max |dq| CP1 CP2 CP3",
                "step (in)");
    for (const char *name : kShipped) {
        const auto path = shipped(name);
        double closest = (path.start - kC).norm();
        std::size_t first_inside = SIZE_MAX;
        for (std::size_t i = 0; i < path.points(); ++i) {
            const double r = (path.waypoints[i] - kC).norm();
            closest = std::min(closest, r);
            if (r < def.keep_out && first_inside == SIZE_MAX) {
                first_inside = i;
            }
        }
        pk::ConversionOptions o = limited_opts();
        if (std::string(name) == "linear-3") {
            // ROBPATH6's equation 4 goes through (.5, .5, .5): rejected by default, naming the
            // first waypoint inside; converts with the check off (--keep-out 0).
            EXPECT_EQ(first_inside, 167u);
            const std::string m = what_of(
                [&] { (void)pk::ArticulatedKinematics(o).to_joints(path.start, path.waypoints); });
            EXPECT_EQ(m, "waypoint 168 (0.45, 0.55, 0.55): 0.0866025 in from the arm's centre "
                         "(0.5, 0.5, 0.5): inside the keep-out sphere of radius 0.1 in "
                         "(--keep-out)");
            EXPECT_LT(closest, 1e-15);
            o.keep_out = 0.0;
        } else {
            EXPECT_GT(closest, def.keep_out) << name;
            EXPECT_EQ(first_inside, SIZE_MAX) << name;
        }
        const pk::JointPath jp = pk::ArticulatedKinematics(o).to_joints(path.start, path.waypoints);
        EXPECT_NEAR(jp.closest_approach, closest, 1e-15) << name;
        std::printf("%-9s %6zu %7.4f %6.4f %6.4f %6.4f %9.3f\n", name, path.points(), closest,
                    jp.max_joint_step[0], jp.max_joint_step[1], jp.max_joint_step[2],
                    path.max_step_taken.maxCoeff());
        if (std::string(name) == "linear-3") {
            // Through the centre the arm whips to home (CP2 3 pi/2, CP3 0) and back.
            EXPECT_NEAR(jp.q[169][1], 3 * kPi / 2, 1e-12);
            EXPECT_NEAR(jp.q[169][2], 0.0, 1e-12);
            EXPECT_GT(jp.max_joint_step[1], 1.0);
        } else {
            for (int j = 0; j < 3; ++j) {
                EXPECT_LT(jp.max_joint_step[j], 1.2) << name << " joint " << j;
            }
        }
    }
}
