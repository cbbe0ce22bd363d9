// `pfr step`: single-axis and joint step responses via SIL (`pfr sweep steps` is cmd_sweep.cpp).
// SPDX-License-Identifier: MIT
#include "command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "pfr/run/args.hpp"
#include "pfr/run/steps.hpp"
#include "pfr/common/text.hpp"

#include <sstream>

namespace {
using pfr::cli::BadInput;

const char *axis_name(int a) {
    return a == 0 ? "x" : (a == 1 ? "y" : "z");
}

std::string fmt_ms(double s) {
    char b[40];
    std::snprintf(b, sizeof b, "%.2f ms", s * 1e3);
    return b;
}

// "q1,q2,q3" in radians.
pfr::run::Vec3 parse_pose(const std::string &text) {
    pfr::run::Vec3 v{};
    std::stringstream ss(text);
    std::string item;
    size_t n = 0;
    while (std::getline(ss, item, ',')) {
        if (n >= 3) {
            throw BadInput("--pose: give three numbers q1,q2,q3 (rad), not \"" + text + "\"");
        }
        char *end = nullptr;
        const double x = std::strtod(item.c_str(), &end);
        if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(x)) {
            throw BadInput("--pose: \"" + item + "\" is not a finite number (rad)");
        }
        v[n++] = x;
    }
    if (n != 3) {
        throw BadInput("--pose: give three numbers q1,q2,q3 (rad), not \"" + text + "\"");
    }
    return v;
}

struct StepArgs {
    std::string axis;
    int joint = 0; // 1..3: a joint step (any robot)
    std::string pose;
    std::string robot = "cartesian";
    std::vector<std::string> sets;
    std::string dynamics;
    double size = 0.1;
    std::string excitation = "step";
    double tv = 0.0075;
    double tick = 50e-6;
    int divider = 5;
    bool json = false;
    bool adapt = false;
    std::string servo;
    double alpha = NAN, omega = NAN;
    double km_scale = 1.0;
    double settle = 0.02;
    std::string figure;
};

// --servo, --alpha, --omega, --km-scale over what the robot (or the defaults) gave.
void apply_servo(const StepArgs &a, pfr::run::RunOptions &o) {
    if (!a.servo.empty()) {
        o.profile =
            a.servo == "ptos" ? pfr::run::ServoProfile::kPtos : pfr::run::ServoProfile::kThesis;
    }
    if (!std::isnan(a.alpha)) {
        o.alpha.fill(a.alpha);
    }
    if (!std::isnan(a.omega)) {
        o.omega.fill(a.omega);
    }
    for (double &km : o.km) {
        km *= a.km_scale;
    }
}

const bool registered_step = pfr::cli::add_command("step", [](CLI::App &app) {
    auto a = std::make_shared<StepArgs>();
    auto *sub = app.add_subcommand(
        "step", "One step from rest on one axis through SIL: completion time (first tick with "
                "|E| < VALMIN on that joint), overshoot, final error");
    sub->footer("Exit status: 0 the step completed; 1 it did not (the message says why) or an "
                "error; 2 bad input (options, robot, a pose or target outside the joint limits).");
    sub->add_option("--axis", a->axis, "cartesian robot: axis x, y or z (a tip step in inches)")
        ->check(CLI::IsMember({"x", "y", "z"}));
    sub->add_option("--joint", a->joint, "a joint step on joint 1, 2 or 3 (radians; any robot)")
        ->check(CLI::Range(1, 3));
    sub->add_option(
        "--pose", a->pose,
        "joint step: the pose it starts from, q1,q2,q3 in rad (default: the robot file's "
        "limits.rest_pose: articulated 0,pi/2,pi, the straight horizontal arm)");
    sub->add_option("--robot", a->robot, "robot: cartesian, articulated or a robot file")
        ->capture_default_str();
    sub->add_option("--set", a->sets, "override a robot-file value, KEY=VALUE (repeatable)");
    sub->add_option("--dynamics", a->dynamics, "articulated plant model: listing or lagrange");
    sub->add_option("--size", a->size,
                    "step size: inches (--axis) or radians (--joint); negative steps allowed")
        ->required();
    sub->add_option("--excitation", a->excitation, "step or ramp")
        ->check(CLI::IsMember({"step", "ramp"}));
    auto *tv = sub->add_option("--tv", a->tv, "RAMP rise time TV, s (--joint: the robot's)")
                   ->capture_default_str();
    auto *tick = sub->add_option("--tick", a->tick,
                                 "servo tick, s (ROBSIM1 5e-5, ROBSIM2 1e-5, ROBSIM3 2.5e-6; "
                                 "--joint: the robot's)")
                     ->capture_default_str();
    auto *div = sub->add_option("--sample-divider", a->divider,
                                "model resync every N ticks (--joint: the robot's)")
                    ->capture_default_str();
    sub->add_flag("--json", a->json, "print JSON instead of text");
    sub->add_flag("--adapt-km", a->adapt, "the listing's KM adaptation (off by default)");
    sub->add_option("--servo", a->servo, "servo profile: thesis (default) or ptos")
        ->check(CLI::IsMember({"thesis", "ptos"}));
    sub->add_option("--alpha", a->alpha, "PTOS decel fraction, every joint (default 0.9)")
        ->check(CLI::Range(1.0 / 64.0, 1.0));
    sub->add_option("--omega", a->omega,
                    "PTOS linear-zone natural frequency, rad/s, every joint (default 2000)")
        ->check(CLI::Range(1.0, 20000.0));
    sub->add_option("--km-scale", a->km_scale,
                    "the firmware model's KM times this (the plant unchanged): a model that is "
                    "wrong by a known factor")
        ->check(CLI::Range(0.01, 100.0))
        ->capture_default_str();
    sub->add_option("--settle", a->settle,
                    "keep simulating this long after completion, s (overshoot, final error and "
                    "the settle time are measured over it)")
        ->check(CLI::Range(0.0, 10.0))
        ->capture_default_str();
    sub->add_option("--figure", a->figure,
                    "--axis: also run the step with both servo profiles and draw their phase "
                    "planes, curves and the time-optimal move into this PNG (and its .csv)");
    return [a, tv, tick, div] {
        if (a->axis.empty() == (a->joint == 0)) {
            throw BadInput("pfr step: give either --axis (a cartesian tip step) or --joint");
        }
        pfr::run::RunOptions o;
        o.excitation =
            a->excitation == "ramp" ? pfr::run::Excitation::kRamp : pfr::run::Excitation::kStep;
        o.tv_s = a->tv;
        o.tick_s = a->tick;
        o.sample_divider = a->divider;
        o.adapt_km = a->adapt;
        const bool joint = a->joint != 0;
        const int axis = joint ? a->joint - 1 : (a->axis == "x" ? 0 : (a->axis == "y" ? 1 : 2));
        pfr::run::StepResult r;
        try {
            if (joint) {
                pfr::run::RunArgs ra;
                ra.robot = a->robot;
                ra.sets = a->sets;
                ra.dynamics = a->dynamics;
                ra.servo = a->servo; // the robot's servo.profile (and with it its model KM)
                auto rb = std::make_shared<pfr::robot::Robot>(pfr::run::load_robot(ra));
                pfr::run::apply_robot(*rb, o);
                // The robot file's timing unless the command line gives one.
                o.tv_s = tv->count() > 0 ? a->tv : o.tv_s;
                o.tick_s = tick->count() > 0 ? a->tick : o.tick_s;
                o.sample_divider = div->count() > 0 ? a->divider : o.sample_divider;
                apply_servo(*a, o);
                pfr::run::Vec3 pose = rb->rest_pose;
                if (!a->pose.empty()) {
                    pose = parse_pose(a->pose);
                }
                pfr::run::validate(o);
                r = pfr::run::run_joint_step(rb, axis, a->size, pose, o, a->settle);
            } else {
                pfr::run::RunArgs ra;
                ra.robot = a->robot;
                ra.servo = a->servo;
                const pfr::robot::Robot rb = pfr::run::load_robot(ra);
                if (!rb.make_kinematics()->joints_are_tip_axes()) {
                    throw BadInput("--axis: a tip step needs a robot whose joints are its tip "
                                   "axes (cartesian); use --joint");
                }
                // The profile's model KM (PTOS: the robot file's servo.ptos_km) and its gains;
                // the rest as the listing's program (--tick, --sample-divider, ...).
                pfr::run::apply_servo_profile(rb, o);
                apply_servo(*a, o);
                pfr::run::validate(o);
                r = pfr::run::run_step(axis, a->size, o, a->settle);
                if (!a->figure.empty()) {
                    // The other profile with the same timing: PTOS's gains and model KM from the
                    // robot file, the thesis' the listing's.
                    pfr::run::RunOptions th = o, pt = o;
                    pfr::run::RunArgs rt = ra, rpt = ra;
                    rt.servo = "thesis";
                    rpt.servo = "ptos";
                    pfr::run::apply_servo_profile(pfr::run::load_robot(rt), th);
                    pfr::run::apply_servo_profile(pfr::run::load_robot(rpt), pt);
                    try {
                        pfr::run::write_step_profiles_figure(axis, a->size, th, pt, a->figure);
                    } catch (const std::runtime_error &e) {
                        std::cerr << "pfr step: " << pfr::printable(e.what()) << "\n";
                        return pfr::cli::kFailed;
                    }
                }
            }
        } catch (const std::invalid_argument &e) {
            throw BadInput(e.what());
        }
        if (joint) {
            if (a->json) {
                nlohmann::json j = {{"joint", axis + 1},
                                    {"robot", a->robot},
                                    {"size_rad", r.size_in},
                                    {"time_s", r.time_s},
                                    {"overshoot_rad", r.overshoot_in},
                                    {"final_error_rad", r.final_error_in},
                                    {"completed", r.completed}};
                std::cout << j.dump(2) << "\n";
            } else {
                std::printf(
                    "joint %d, step %.4g rad (%s, %s): %s, overshoot %.5f rad, final "
                    "error %.6f rad%s\n",
                    axis + 1, r.size_in, a->robot.c_str(), a->excitation.c_str(),
                    r.time_s >= 0 ? ("completion " + fmt_ms(r.time_s)).c_str() : "no completion",
                    r.overshoot_in, r.final_error_in, r.completed ? "" : "  (NOT COMPLETED)");
            }
            if (!r.completed) {
                std::cerr << "pfr step: " << r.message << "\n";
                return pfr::cli::kFailed;
            }
            return pfr::cli::kOk;
        }
        if (a->json) {
            auto num = [](double v) {
                return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
            };
            nlohmann::json j = {
                {"axis", axis_name(axis)},
                {"servo", a->servo.empty() ? "thesis" : a->servo},
                {"size_in", r.size_in},
                {"time_s", r.time_s},
                {"overshoot_in", r.overshoot_in},
                {"final_error_in", r.final_error_in},
                {"settle_s", r.settle_s >= 0 ? nlohmann::json(r.settle_s) : nlohmann::json()},
                {"bound_s", num(r.bound_s)},
                {"time_over_bound", num(r.time_over_bound())},
                {"settle_over_bound", num(r.settle_over_bound())},
                {"completed", r.completed}};
            std::cout << j.dump(2) << "\n";
        } else {
            char completion[64];
            if (r.time_s >= 0) {
                std::snprintf(completion, sizeof completion, "completion %.2f ms", r.time_s * 1e3);
            } else {
                std::snprintf(completion, sizeof completion, "no completion");
            }
            std::printf(
                "axis %s, step %.4g in (%s, %s servo): %s, overshoot %.4f in, final error %.5f "
                "in%s\n",
                axis_name(axis), r.size_in, a->excitation.c_str(),
                a->servo.empty() ? "thesis" : a->servo.c_str(), completion, r.overshoot_in,
                r.final_error_in, r.completed ? "" : "  (NOT COMPLETED)");
            char settle[96] = "never settled within VALMIN";
            if (r.settle_s >= 0) {
                std::snprintf(settle, sizeof settle,
                              "settled within VALMIN at %.2f ms, / bound %.3f", r.settle_s * 1e3,
                              r.settle_over_bound());
            }
            std::printf("  time-optimal bound %.3f ms: completion / bound %.3f; %s\n",
                        r.bound_s * 1e3, r.time_over_bound(), settle);
        }
        if (!r.completed) {
            std::cerr << "pfr step: " << r.message << "\n";
            return pfr::cli::kFailed;
        }
        return pfr::cli::kOk;
    };
});

} // namespace
