// Cartesian plant model: per-joint inertia from the ROBSIM2T masses, options, parameter checks.
// SPDX-License-Identifier: MIT
#include "pfr/plant/cartesian.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace pfr::plant {
namespace {

// Golden: ROBSIM2T (App. C) TM1..TM3 and JTOT = J + TM*RO with J = 0.033, RO = 0.5.
TEST(PlantModel, InertiaFromListingMasses) {
    // GIVEN the default model (Table 3.1 motors, listing masses, LOAD = 0)
    const CartesianModel m;
    // THEN TM and JTOT are the listing's
    EXPECT_DOUBLE_EQ(m.moving_mass()(kJointX), 0.082 + 0.041 + 0.041 + 2 * 0.186);
    EXPECT_DOUBLE_EQ(m.moving_mass()(kJointY), 0.041);
    EXPECT_DOUBLE_EQ(m.moving_mass()(kJointZ), 0.041 + 0.041 + 0.186);
    EXPECT_NEAR(m.j_tot()(kJointX), 0.301, 1e-15);
    EXPECT_NEAR(m.j_tot()(kJointY), 0.0535, 1e-15);
    EXPECT_NEAR(m.j_tot()(kJointZ), 0.167, 1e-15);
    EXPECT_DOUBLE_EQ(m.ro(), 0.5);
    EXPECT_TRUE(m.gravity_torque().isZero(0.0));
    EXPECT_FALSE(m.has_disturbance());
}

TEST(PlantModel, PayloadAddsToEveryJoint) {
    // GIVEN LOAD = 0.1
    CartesianOptions o;
    o.load = 0.1;
    const CartesianModel m(o);
    const CartesianModel m0;
    // THEN every JTOT grows by LOAD*RO = 0.05 (each TM counts LOAD once)
    for (int j = 0; j < kNumJoints; ++j) {
        EXPECT_NEAR(m.j_tot()(j) - m0.j_tot()(j), 0.05, 1e-15) << "joint " << j;
    }
}

TEST(PlantModel, TipIsMotorTimesRo) {
    // GIVEN a state with known motor angles and speeds
    const CartesianModel m;
    CartesianState s;
    s.theta << 2.0, -1.0, 0.25;
    s.omega << 4.0, 0.0, -8.0;
    s.current << 1.0, 2.0, 3.0;
    // THEN tip = motor * RO (inches), torque = Kt i, back-EMF = Kv w
    EXPECT_TRUE(tip_position_in(m, s).isApprox(Eigen::Vector3d(1.0, -0.5, 0.125)));
    EXPECT_TRUE(tip_velocity_in_s(m, s).isApprox(Eigen::Vector3d(2.0, 0.0, -4.0)));
    EXPECT_TRUE(motor_torque(m, s).isApprox(Eigen::Vector3d(14.4, 28.8, 43.2)));
    EXPECT_TRUE(back_emf(m, s).isApprox(Eigen::Vector3d(0.4048, 0.0, -0.8096)));
}

TEST(PlantModel, BadParameterIsNamed) {
    // GIVEN a zero armature resistance on Y
    CartesianOptions o;
    o.motors[1].r = 0.0;
    // WHEN the model is created
    const ModelResult r = CartesianModel::create(o);
    // THEN creation fails with a typed status and a message naming the field
    EXPECT_EQ(r.status, ModelStatus::kBadParameter);
    EXPECT_FALSE(r.model.has_value());
    EXPECT_NE(r.message.find("motors[1].r"), std::string::npos) << r.message;
    EXPECT_THROW(CartesianModel{o}, std::invalid_argument);

    CartesianOptions neg;
    neg.load = -1.0;
    EXPECT_NE(CartesianModel::create(neg).message.find("load"), std::string::npos);
    CartesianOptions ro;
    ro.ro = 0.0;
    EXPECT_NE(CartesianModel::create(ro).message.find("ro"), std::string::npos);

    const ModelResult ok = CartesianModel::create({});
    EXPECT_EQ(ok.status, ModelStatus::kOk);
    EXPECT_TRUE(ok.message.empty());
    ASSERT_TRUE(ok.model.has_value());
    EXPECT_NEAR(ok.model->j_tot()(kJointX), 0.301, 1e-15);
}

} // namespace
} // namespace pfr::plant
