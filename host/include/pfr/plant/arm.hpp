// The plant as the run layer sees it, whatever the robot: joint voltages in, motor state out.
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>

#include "pfr/plant/articulated.hpp"
#include "pfr/plant/cartesian.hpp"

namespace pfr::plant {

// One robot's plant: an immutable model stepped on a CartesianState (motor angle, velocity and
// current per joint). Implementations: the cartesian arm (decoupled joints) and the articulated
// arm (coupled RSIMREV1 / Lagrange dynamics).
class Arm {
  public:
    virtual ~Arm() = default;
    // "cartesian", "listing", "lagrange".
    virtual std::string dynamics() const = 0;
    // Advances `s` by dt from time t with `volts` held, in `substeps` RK4 steps.
    virtual StepStatus step(CartesianState &s, const Eigen::Vector3d &volts, double dt, double t,
                            int substeps) const = 0;
    // A run's step: dt and substeps fixed, checked once (std::invalid_argument), then each step()
    // gives bit for bit what Arm::step with them gives. The arm must outlive it.
    class Stepper {
      public:
        virtual ~Stepper() = default;
        virtual StepStatus step(CartesianState &s, const Eigen::Vector3d &volts,
                                double t) const = 0;
    };
    // The default calls Arm::step; the cartesian arm prepares its matrices once
    // (CartesianStepper).
    virtual std::unique_ptr<Stepper> stepper(double dt, int substeps) const;
    // Stall acceleration per volt of each joint at motor angles theta, rad/s^2 per V: the KM a
    // servo model matches at that pose (Kt / (R * JTOT)).
    virtual Eigen::Vector3d stall_km(const Eigen::Vector3d &theta) const = 0;
};

class CartesianArm final : public Arm {
  public:
    explicit CartesianArm(CartesianModel m) : m_(std::move(m)) {}
    std::string dynamics() const override { return "cartesian"; }
    StepStatus step(CartesianState &s, const Eigen::Vector3d &volts, double dt, double t,
                    int substeps) const override {
        return plant::step(m_, s, volts, dt, t, substeps);
    }
    std::unique_ptr<Stepper> stepper(double dt, int substeps) const override;
    Eigen::Vector3d stall_km(const Eigen::Vector3d &theta) const override {
        (void)theta; // the cartesian joints' inertia does not depend on the pose
        Eigen::Vector3d km;
        for (int j = 0; j < kNumJoints; ++j) {
            km(j) = m_.motor(j).kt / (m_.motor(j).r * m_.j_tot()(j));
        }
        return km;
    }
    const CartesianModel &model() const { return m_; }

  private:
    CartesianModel m_;
};

class ArticulatedArm final : public Arm {
  public:
    explicit ArticulatedArm(ArticulatedModel m) : m_(std::move(m)) {}
    std::string dynamics() const override { return to_string(m_.options().dynamics); }
    StepStatus step(CartesianState &s, const Eigen::Vector3d &volts, double dt, double t,
                    int substeps) const override {
        return plant::step(m_, s, volts, dt, t, substeps);
    }
    Eigen::Vector3d stall_km(const Eigen::Vector3d &theta) const override {
        return m_.stall_km(theta);
    }
    const ArticulatedModel &model() const { return m_; }

  private:
    ArticulatedModel m_;
};

} // namespace pfr::plant
