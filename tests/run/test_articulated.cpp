// The articulated robot end to end in SIL: robot files, the seven shipped paths through the arm,
// joint steps, the servo settings the default needs (and what happens without them), bad input.
// SPDX-License-Identifier: MIT
#include <cmath>
#include <cstdio>
#include <fstream>
#include <gtest/gtest.h>
#include <memory>
#include <string>

#include "pfr/common/fixq.hpp"
#include "pfr/robot/robot.hpp"
#include "pfr/run/args.hpp"
#include "pfr/run/sil.hpp"
#include "pfr/run/steps.hpp"

extern "C" {
#include "config.h"
}

using namespace pfr::run;

namespace {

RunArgs articulated(const std::string &path) {
    RunArgs a;
    a.path = path;
    a.robot = "articulated";
    // The shipped paths start at (0, 0, 0), outside the reach sphere: their [spherical] table
    // asks for SPHLI (Ch. VII.C makes it mandatory).
    a.run_id = 7;
    // linear-3 (ROBPATH6, equation 4: y = 1 - x, z = y) goes through the arm's centre.
    a.no_keep_out = path == "linear-3";
    return a;
}

struct RunOut {
    RunResult r;
    Vec3 joint_err{};
    Vec3 model_err{}; // waypoint - the firmware model at advances (the thesis' Path Error)
    Vec3 tip_err{};
    size_t advances = 0;
    size_t points = 0;
};

RunOut run(const RunArgs &a) {
    Session s(make_spec(a));
    RunOut o;
    o.r = run_sil(s);
    o.joint_err = s.peak_joint_error_rad();
    o.tip_err = s.peak_path_error_in();
    o.advances = s.trace().advances.size();
    o.points = s.spec().waypoints_in.size();
    for (size_t i = 0; i < s.trace().advances.size(); i++) {
        const auto &adv = s.trace().advances[i];
        EXPECT_EQ(adv.index, i) << "advance " << i << " out of order";
        for (size_t j = 0; j < 3; j++) {
            o.model_err[j] =
                std::max(o.model_err[j], std::fabs(adv.waypoint_q[j] - adv.model_q[j]));
        }
    }
    return o;
}

double max3(const Vec3 &v) {
    return std::max({v[0], v[1], v[2]});
}

} // namespace

// ---------------------------------------------------------------------------------------------
// Robot files.

// GIVEN robots/cartesian.toml (every value from the ROBSIM2T PARAM cards), WHEN it configures the
// MCU, THEN the integers equal ctl_config_default's (the firmware's own copy of the same listing
// values): the cartesian runs and their hashes are unchanged by moving the values into a file.
TEST(RobotFiles, CartesianFileGivesTheFirmwareDefaults) {
    const auto rb = pfr::robot::load("cartesian");
    RunOptions o;
    apply_robot(rb, o);
    const auto m = make_mcu_config(o, 1, {0, 0, 0}, 1);
    ctl_config_t d;
    ctl_config_default(&d);
    EXPECT_EQ(m.version, static_cast<int32_t>(d.version));
    EXPECT_EQ(m.tick_ns, static_cast<int32_t>(d.tick_ns));
    EXPECT_EQ(m.sample_divider, static_cast<int32_t>(d.sample_divider));
    EXPECT_EQ(m.tv_ticks, static_cast<int32_t>(d.tv_ticks));
    EXPECT_EQ(m.valmin, d.valmin);
    EXPECT_EQ(m.pos_limit, d.pos_limit);
    EXPECT_EQ(m.resync_always, 0);
    EXPECT_EQ(m.robot, 0);
    for (int j = 0; j < 3; j++) {
        EXPECT_EQ(m.k[j], d.joint[j].k) << j;
        EXPECT_EQ(m.k1[j], d.joint[j].k1) << j;
        EXPECT_EQ(m.k2[j], d.joint[j].k2) << j;
        EXPECT_EQ(m.km[j], d.joint[j].km) << j;
        EXPECT_EQ(m.vsat[j], d.joint[j].vsat) << j;
    }
}

// GIVEN robots/articulated.toml WHEN read THEN it holds the RSIMREV1 PARAM values (App. D):
// KM1 = KM2 = 0.4225, KM3 = 4.0, VSAT 150, K1 0.6, K2 10000, T 250 us, VALMIN 0.001, masses and
// links, the listing's dynamics.
TEST(RobotFiles, ArticulatedFileHoldsTheRsimrev1Values) {
    const auto rb = pfr::robot::load("articulated");
    EXPECT_EQ(rb.kinematics, "articulated");
    EXPECT_EQ(rb.dynamics, "listing");
    EXPECT_DOUBLE_EQ(rb.servo.km[0], 0.4225);
    EXPECT_DOUBLE_EQ(rb.servo.km[1], 0.4225);
    EXPECT_DOUBLE_EQ(rb.servo.km[2], 4.0);
    EXPECT_DOUBLE_EQ(rb.servo.vsat[0], 150.0);
    EXPECT_DOUBLE_EQ(rb.servo.k1[1], 0.6);
    EXPECT_DOUBLE_EQ(rb.servo.k2[2], 10000.0);
    EXPECT_DOUBLE_EQ(rb.servo.tick_s * rb.servo.sample_divider, 250e-6);
    EXPECT_DOUBLE_EQ(rb.servo.valmin_rad, 0.001);
    EXPECT_DOUBLE_EQ(rb.articulated.m1, 0.268);
    EXPECT_DOUBLE_EQ(rb.articulated.m2, 0.227);
    EXPECT_DOUBLE_EQ(rb.articulated.m3, 0.041);
    EXPECT_DOUBLE_EQ(rb.articulated.d2, 10.0);
    EXPECT_DOUBLE_EQ(rb.articulated.gravity_in_s2, 386.4);
    EXPECT_FALSE(rb.articulated.gravity);
}

// GIVEN --set overrides WHEN applied THEN one value changes (a scalar sets every joint, an array
// each), a bare word is a string, and the overrides are recorded.
TEST(RobotFiles, SetOverridesOneValue) {
    const auto rb = pfr::robot::load("articulated",
                                     {"servo.k1=0.5", "servo.km=[1,2,3]", "arm.dynamics=lagrange",
                                      "arm.gravity=true", "kinematics_options.elbow=down"});
    EXPECT_DOUBLE_EQ(rb.servo.k1[0], 0.5);
    EXPECT_DOUBLE_EQ(rb.servo.k1[2], 0.5);
    EXPECT_DOUBLE_EQ(rb.servo.km[1], 2.0);
    EXPECT_EQ(rb.dynamics, "lagrange");
    EXPECT_TRUE(rb.articulated.gravity);
    EXPECT_EQ(rb.conversion.elbow, pfr::kinematics::Elbow::kDown);
    EXPECT_EQ(rb.overrides.size(), 5u);
}

// GIVEN a bad robot file or override WHEN read THEN RobotError names the file, the line and the
// key (or "--set KEY"), and says what is wrong.
TEST(RobotFiles, BadInputNamesFileLineAndKey) {
    const std::string good = pfr::robot::resolve("cartesian");
    struct Bad {
        std::vector<std::string> sets;
        std::string expect;
    };
    const std::vector<Bad> cases = {
        {{"servo.km=-1"}, "--set: servo.km: joint 1 must be in (0, 1000]"},
        {{"servo.k1=[1,2]"}, "--set: servo.k1: must be a number or an array of 3"},
        {{"servo.nosuch=1"}, "--set: servo.nosuch"},
        {{"nosuch.key=1"}, "no table [nosuch]"},
        {{"servo.km_schedule=maybe"}, "servo.km_schedule: must be one of"},
        {{"arm.dynamics=lagrange"}, "arm.dynamics"}, // a cartesian robot has no such key
        {{"novalue"}, "must be KEY=VALUE"},
        {{"motor.r=0"}, "motor.r"},
    };
    for (const auto &c : cases) {
        try {
            (void)pfr::robot::load(good, c.sets);
            ADD_FAILURE() << c.sets[0] << ": accepted";
        } catch (const pfr::robot::RobotError &e) {
            EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos)
                << c.sets[0] << ": " << e.what();
        }
    }
    // In a file: the line of the offending key.
    const std::string text = "name = \"x\"\nkinematics = \"cartesian\"\n[servo]\nk = 1\n"
                             "k1 = 5\n";
    try {
        (void)pfr::robot::parse(text, "x.toml");
        ADD_FAILURE() << "accepted";
    } catch (const pfr::robot::RobotError &e) {
        EXPECT_NE(std::string(e.what()).find("x.toml:5: servo.k1"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)pfr::robot::load("nosuchrobot"), pfr::robot::RobotError);
}

// ---------------------------------------------------------------------------------------------
// The seven paths through the arm.

class RunSilArticulated : public ::testing::TestWithParam<std::string> {};

// GIVEN a shipped path, the articulated arm (listing dynamics, spherical limiting, the robot
// file's servo: KM scheduled per waypoint, resync every T), position method, STEP, WHEN it runs
// in SIL, THEN every waypoint is done once, in order, and at every advance each joint's Path Error
// as the thesis computes it (CERR: waypoint minus the computer model, Ch. VII.D) is within
// VALMIN: "All of the Path errors are within the desired VALMIN"; the motor angle's error is
// within VALMIN up to the model's drift between resyncs (measured <= 1.03 VALMIN at T = 250 us;
// asserted 1.05 VALMIN).
TEST_P(RunSilArticulated, PositionStepEveryWaypointOnceWithinValmin) {
    const RunArgs a = articulated(GetParam());
    const RunOut o = run(a);
    ASSERT_EQ(o.r.outcome, pfr::run::Outcome::kDone) << o.r.message;
    EXPECT_EQ(o.advances, o.points);
    const double valmin = 0.001;
    for (size_t j = 0; j < 3; j++) {
        EXPECT_LT(o.model_err[j], valmin) << GetParam() << " joint " << j + 1;
        EXPECT_LT(o.joint_err[j], 1.05 * valmin) << GetParam() << " joint " << j + 1;
    }
    std::printf("%s: %.3f s, peak joint error %.4f %.4f %.4f mrad, tip %.3f %.3f %.3f mil\n",
                GetParam().c_str(), o.r.completion_time_s, o.joint_err[0] * 1e3,
                o.joint_err[1] * 1e3, o.joint_err[2] * 1e3, o.tip_err[0] * 1e3, o.tip_err[1] * 1e3,
                o.tip_err[2] * 1e3);
}

INSTANTIATE_TEST_SUITE_P(Paths, RunSilArticulated,
                         ::testing::Values("linear-1", "linear-2", "circle", "helix-1", "helix-2",
                                           "linear-3", "sinusoid"),
                         [](const ::testing::TestParamInfo<std::string> &i) {
                             std::string n = i.param;
                             std::replace(n.begin(), n.end(), '-', '_');
                             return n;
                         });

// GIVEN linear-1 WHEN the model resyncs only while |V| >= VALMIN (the listing's SAMPLE) THEN a
// joint ends far from its waypoint at an advance (the model sits on its target at V = 0 and is
// never corrected while the coupling torques move the joint: > 100 VALMIN measured 148 mrad on
// joint 3 with the scheduled KM), which is why the articulated robot resyncs every T.
TEST(RunSilArticulatedServo, ListingResyncLeavesJointsOffTheirWaypoints) {
    RunArgs a = articulated("linear-1");
    a.sets = {"servo.resync=listing"};
    const RunOut listing = run(a);
    ASSERT_EQ(listing.r.outcome, pfr::run::Outcome::kDone) << listing.r.message;
    EXPECT_GT(max3(listing.joint_err), 0.1);
    const RunOut always = run(articulated("linear-1"));
    EXPECT_LT(max3(always.joint_err), 1.05e-3);
}

// GIVEN linear-1 WHEN the model KM is the listing's fixed one rather than scheduled from the
// arm's inertia at each waypoint THEN the run still completes but takes longer (measured 8.45 s
// against 6.68 s: the model is up to ~450x slower than the folded arm, so it brakes late and
// hunts): the schedule is the default.
TEST(RunSilArticulatedServo, ScheduledKmFinishesSoonerThanFixed) {
    RunArgs a = articulated("linear-1");
    a.km_schedule = "fixed";
    const RunOut fixed = run(a);
    const RunOut pose = run(articulated("linear-1"));
    ASSERT_EQ(fixed.r.outcome, pfr::run::Outcome::kDone) << fixed.r.message;
    ASSERT_EQ(pose.r.outcome, pfr::run::Outcome::kDone) << pose.r.message;
    EXPECT_LT(pose.r.completion_time_s, 0.9 * fixed.r.completion_time_s);
}

// GIVEN the same articulated run twice WHEN run THEN the command stream is identical.
TEST(RunSilArticulatedServo, Deterministic) {
    RunArgs a = articulated("linear-1");
    a.dynamics = "lagrange";
    a.gravity = true;
    const RunOut x = run(a);
    const RunOut y = run(a);
    ASSERT_EQ(x.r.outcome, pfr::run::Outcome::kDone) << x.r.message;
    EXPECT_EQ(x.r.command_hash, y.r.command_hash);
    EXPECT_EQ(x.r.ticks, y.r.ticks);
}

// GIVEN the arm straight and horizontal (0, pi/2, pi), WHEN each joint steps by +-0.2 rad, with
// both dynamics models, THEN the step completes and ends within a few VALMIN of its target.
TEST(RunSilArticulatedServo, JointStepsCompleteWithBothModels) {
    for (const std::string dyn : {"listing", "lagrange"}) {
        RunArgs ra;
        ra.robot = "articulated";
        ra.dynamics = dyn;
        auto rb = std::make_shared<pfr::robot::Robot>(load_robot(ra));
        RunOptions o;
        apply_robot(*rb, o);
        for (int j = 0; j < 3; j++) {
            for (double size : {0.2, -0.2}) {
                const Vec3 pose{0.3, M_PI / 2, M_PI - 0.5};
                const auto r = run_joint_step(rb, j, size, pose, o);
                EXPECT_TRUE(r.completed) << dyn << " joint " << j + 1 << ": " << r.message;
                EXPECT_LT(std::fabs(r.final_error_in), 3e-3) << dyn << " joint " << j + 1;
                EXPECT_LT(r.overshoot_in, std::fabs(size)) << dyn << " joint " << j + 1;
                EXPECT_GT(r.time_s, 0.0);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Bad input: a clear error before anything runs.

TEST(RunSilArticulatedBadInput, ClearErrorsNamingThePointOrOption) {
    struct Bad {
        RunArgs a;
        std::string expect;
    };
    std::vector<Bad> cases;
    {
        // A path file that does not ask for spherical limiting: its start (0, 0, 0) is outside
        // the reach sphere.
        const std::string f = ::testing::TempDir() + "/no_sphli.toml";
        std::ofstream(f) << "[[segment]]\nkind = \"line\"\nto = [0.9, 0.5, 0.5]\n";
        RunArgs a = articulated(f);
        cases.push_back({a, "start (0, 0, 0): rho 0.866025 > 0.5: outside the reach sphere"});
        a.sph_limit = true; // the command line asks for it: converts
        EXPECT_NO_THROW((void)make_spec(a));
    }
    {
        // NaN coordinates from an expression.
        const std::string f = ::testing::TempDir() + "/nan.toml";
        std::ofstream(f) << "[spherical]\nlimit = true\n[[segment]]\nkind = \"line\"\n"
                            "to = [\"sqrt(-1)\", 0.5, 0.5]\n";
        cases.push_back({articulated(f), "nan.toml"});
    }
    {
        RunArgs a = articulated("linear-3");
        a.no_keep_out = false;
        cases.push_back({a, "waypoint 168 (0.45, 0.55, 0.55)"});
    }
    {
        RunArgs a = articulated("circle");
        a.dynamics = "newton";
        cases.push_back({a, "--dynamics: must be one of"});
    }
    for (double ko : {0.0, 0.5, -1.0}) {
        RunArgs a = articulated("circle");
        a.keep_out = ko;
        cases.push_back({a, "--keep-out: must be in (0, 0.5)"});
    }
    {
        RunArgs a = articulated("circle");
        a.elbow = "sideways";
        cases.push_back({a, "--elbow"});
    }
    for (const auto &c : cases) {
        try {
            (void)make_spec(c.a);
            ADD_FAILURE() << c.expect << ": accepted";
        } catch (const std::invalid_argument &e) {
            EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
        }
    }
    // A pose outside the joint limits (CP3 in [0, pi]).
    RunArgs ra;
    ra.robot = "articulated";
    auto rb = std::make_shared<pfr::robot::Robot>(load_robot(ra));
    RunOptions o;
    apply_robot(*rb, o);
    try {
        (void)run_joint_step(rb, 0, 0.1, Vec3{0.0, M_PI / 2, 4.0}, o);
        ADD_FAILURE() << "pose accepted";
    } catch (const std::invalid_argument &e) {
        EXPECT_NE(std::string(e.what()).find("--pose: joint 3"), std::string::npos) << e.what();
    }
}

// ---------------------------------------------------------------------------------------------
// The plant simulates the pose the kinematics commands, for either elbow.

// GIVEN tip points inside the reach sphere, converted to joints (SPART) with elbow up and down,
// WHEN the robot's plant evaluates its arm at those motor angles (a unit point mass at the tip,
// links 0.25 in: the kinematics' own arm), THEN the tip's distance from the waist axis (from
// D11 = M3 r3^2 + J) and its height above the shoulder (from the potential G M3 h3) are the
// point's own: the dynamics' q convention follows the elbow (q3 = CP3 - pi up, pi - CP3 down).
TEST(RunSilArticulatedPose, PlantArmMatchesTheCommandedPoseBothElbows) {
    for (const std::string elbow : {"up", "down"}) {
        auto rb =
            pfr::robot::load("articulated", {"arm.dynamics=lagrange", "arm.gravity=true",
                                             "arm.m2=0", "arm.m3=1", "arm.d2=0.25", "arm.d3=0.25",
                                             "arm.g=1", "kinematics_options.elbow=" + elbow});
        const auto kin = rb.make_kinematics();
        const auto arm = rb.make_arm();
        const auto *a = dynamic_cast<const pfr::plant::ArticulatedArm *>(arm.get());
        ASSERT_NE(a, nullptr);
        const double j = rb.articulated.motors[0].j;
        for (const auto &p :
             {pfr::kinematics::Vec3(0.8, 0.5, 0.7), pfr::kinematics::Vec3(0.3, 0.7, 0.35),
              pfr::kinematics::Vec3(0.6, 0.2, 0.55)}) {
            const auto jp = kin->to_joints(p, {p});
            const auto &q = jp.q[0];
            const double r3 = std::sqrt(a->model().inertia(q)(0, 0) - j);
            const double b = std::hypot(p[0] - 0.5, p[1] - 0.5);
            EXPECT_NEAR(r3, b, 1e-9) << elbow << " " << p.transpose();
            EXPECT_NEAR(a->model().potential_energy(q), p[2] - 0.5, 1e-9)
                << elbow << " " << p.transpose();
        }
    }
}
