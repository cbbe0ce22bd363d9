// Robots as data: a robot file (robots/<name>.toml) holds a robot's motors, masses, links, servo
// gains, joint limits, kinematics and dynamics model; this reads and checks it once, like a path
// file, and builds the two interfaces the run layer sees (kinematics and plant).
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "pfr/kinematics/kinematics.hpp"
#include "pfr/plant/arm.hpp"

namespace pfr::robot {

// An error in a robot file or a --set override: "FILE:LINE: KEY: message" (LINE 0 when unknown,
// FILE "--set" for an override that is itself malformed).
class RobotError : public std::runtime_error {
  public:
    RobotError(std::string file, int line, std::string key, const std::string &message);
    const std::string &file() const noexcept { return file_; }
    int line() const noexcept { return line_; }
    const std::string &key() const noexcept { return key_; }

  private:
    std::string file_;
    int line_;
    std::string key_;
};

using Vec3d = std::array<double, 3>;

// The firmware's computer model and timing (RunOptions take these as their defaults).
struct Servo {
    Vec3d k{1, 1, 1}, k1{0.6, 0.6, 0.6}, k2{1e4, 1e4, 1e4};
    Vec3d km{59.29, 90.25, 77.44}, vsat{150, 150, 150};
    double tick_s = 50e-6;
    int sample_divider = 5;
    double valmin_rad = 0.001;
    double tv_s = 0.0075;
    double interval_s = 0.008; // velocity method: time per waypoint (TSTEP)
    double pos_limit_rad = 100.531;
    // "fixed": the KM above for the whole run; "pose": each waypoint carries the KM of the arm's
    // inertia at that waypoint's pose (plant::Arm::stall_km), clamped to the firmware's range.
    std::string km_schedule = "fixed";
    // "listing": no model resync while |V| < VALMIN (ROBSIM2T/RSIMREV1's SAMPLE); "always":
    // every T whatever the drive.
    std::string resync = "listing";
    // "thesis" (the listing's bang-bang on K1's parabola) or "ptos" (firmware/core/servo.c) with
    // its decel fraction alpha and linear-zone natural frequency omega (rad/s) per joint.
    std::string profile = "thesis";
    Vec3d alpha{0.9, 0.9, 0.9}, omega{2000, 2000, 2000};
    // The model KM the PTOS profile uses instead of `km` (the listing's, which the thesis profile
    // keeps): empty = "stall", the plant's own Kt/(R JTOT) at limits.rest_pose (Robot::stall_km).
    std::optional<Vec3d> ptos_km;
};

struct Robot {
    std::string name; // e.g. "articulated"
    std::string file; // the file it was read from
    std::string description;
    std::string kinematics; // "cartesian" or "articulated"
    std::string dynamics;   // the plant model's name ("cartesian", "listing", "lagrange")
    Servo servo;
    Vec3d joint_min{}, joint_max{}; // joint limits, rad
    Vec3d rest_pose{}; // limits.rest_pose: where pfr step --joint starts, rad (default 0)
    double ro = 0.5;   // cartesian: tip inches per motor rad
    kinematics::ConversionOptions conversion; // articulated
    plant::CartesianOptions cartesian;        // cartesian plant
    plant::ArticulatedOptions articulated;    // articulated plant
    std::vector<std::string> overrides;       // the --set KEY=VALUE applied, in order
    // The TOML text it was parsed from, before the overrides: parse(source, file, overrides) is
    // this robot again (a commands-only run log carries it, to replay the plant).
    std::string source;

    std::unique_ptr<kinematics::Kinematics> make_kinematics() const;
    std::unique_ptr<plant::Arm> make_arm() const;
    // The plant's stall acceleration per volt at the rest pose, per joint (plant::Arm::stall_km).
    Vec3d stall_km() const;
    // The model KM a run with this robot's servo profile uses: servo.km for the thesis profile;
    // servo.ptos_km (or stall_km()) for PTOS.
    Vec3d model_km() const;
    // mcu_config_t.robot: 0 cartesian, 1 articulated.
    int mcu_kind() const { return kinematics == "articulated" ? 1 : 0; }
    // Whether the conversion has spherical coordinates (a path file's [spherical] applies).
    bool spherical() const { return kinematics == "articulated"; }
};

// Directory of the shipped robots: $PFR_ROBOTS_DIR if set, else the source tree's robots/.
std::string robots_dir();
// The file a name refers to: an existing file as given, else <robots_dir()>/<name>.toml.
std::string resolve(const std::string &name_or_file);
// Names of the shipped robots, sorted.
std::vector<std::string> list_shipped();

// Reads a robot by name or file, applies `sets` ("KEY=VALUE", VALUE a TOML value: 0.5, [1,2,3],
// "lagrange" or a bare word taken as a string) in order, and checks every value. Throws
// RobotError naming the file, line and key (or "--set KEY") for bad input.
Robot load(const std::string &name_or_file, const std::vector<std::string> &sets = {});
// The same from text (tests); `file` names it in messages.
Robot parse(const std::string &toml_text, const std::string &file,
            const std::vector<std::string> &sets = {});

} // namespace pfr::robot
