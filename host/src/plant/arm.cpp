// The run layer's plant: each arm's prepared step.
// SPDX-License-Identifier: MIT
#include "pfr/plant/arm.hpp"

namespace pfr::plant {
namespace {

// Any arm: Arm::step with the run's dt and substeps, checked once here.
class ArmStepper final : public Arm::Stepper {
  public:
    ArmStepper(const Arm &arm, double dt, int substeps) : arm_(arm), dt_(dt), substeps_(substeps) {
        detail::check_step_size(dt, substeps);
    }
    StepStatus step(CartesianState &s, const Eigen::Vector3d &volts, double t) const override {
        return arm_.step(s, volts, dt_, t, substeps_);
    }

  private:
    const Arm &arm_;
    double dt_;
    int substeps_;
};

class CartesianArmStepper final : public Arm::Stepper {
  public:
    CartesianArmStepper(const CartesianModel &m, double dt, int substeps) : s_(m, dt, substeps) {}
    StepStatus step(CartesianState &s, const Eigen::Vector3d &volts, double t) const override {
        return s_.step(s, volts, t);
    }

  private:
    CartesianStepper s_;
};

} // namespace

std::unique_ptr<Arm::Stepper> Arm::stepper(double dt, int substeps) const {
    return std::make_unique<ArmStepper>(*this, dt, substeps);
}

std::unique_ptr<Arm::Stepper> CartesianArm::stepper(double dt, int substeps) const {
    return std::make_unique<CartesianArmStepper>(m_, dt, substeps);
}

} // namespace pfr::plant
