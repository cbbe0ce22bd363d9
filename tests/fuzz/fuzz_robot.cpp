// libFuzzer target: a robot file's text and --set overrides, as `pfr run --robot FILE --set K=V`
// takes them: robot::parse, then what the run layer builds from the result (kinematics, plant,
// stall and model KM). Input: the TOML text, then optionally NUL-separated --set strings
// ("KEY=VALUE"; a NUL cannot occur in TOML, so the split is unambiguous). Bad input must end in
// RobotError; anything else escaping, a crash, a sanitizer report, a leak, or a robot accepted
// with a value its checks exclude (non-finite, out of range) is a finding.
// SPDX-License-Identifier: MIT
#include "pfr/robot/robot.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

[[noreturn]] void finding(const char *what) {
    std::fprintf(stderr, "fuzz_robot: %s\n", what);
    std::abort();
}

bool finite3(const pfr::robot::Vec3d &v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// What robot.cpp's checks guarantee of an accepted robot (ranges as it reads them).
void check(const pfr::robot::Robot &rb) {
    const pfr::robot::Servo &s = rb.servo;
    for (const auto *v : {&s.k, &s.k1, &s.k2, &s.km, &s.vsat, &s.alpha, &s.omega, &rb.joint_min,
                          &rb.joint_max, &rb.rest_pose}) {
        if (!finite3(*v)) {
            finding("non-finite value accepted");
        }
    }
    for (std::size_t j = 0; j < 3; ++j) {
        if (!(s.km[j] > 0 && s.vsat[j] > 0 && s.k1[j] > 0 && s.k2[j] > 0)) {
            finding("servo gain out of range accepted");
        }
        if (!(rb.joint_min[j] <= rb.joint_max[j])) {
            finding("limits.min > limits.max accepted");
        }
    }
    if (!(s.tick_s > 0 && s.sample_divider >= 1 && s.valmin_rad > 0 && s.pos_limit_rad > 0)) {
        finding("timing out of range accepted");
    }
    if (rb.kinematics != "cartesian" && rb.kinematics != "articulated") {
        finding("unknown kinematics accepted");
    }
    if (!(rb.ro > 0 && std::isfinite(rb.ro))) {
        finding("ro out of range accepted");
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const std::string in(reinterpret_cast<const char *>(data), size);
    const std::size_t nul = in.find('\0');
    const std::string text = in.substr(0, nul);
    std::vector<std::string> sets;
    if (nul != std::string::npos) {
        std::size_t from = nul + 1;
        while (from <= in.size() && sets.size() < 16) {
            const std::size_t end = std::min(in.find('\0', from), in.size());
            sets.push_back(in.substr(from, end - from));
            from = end + 1;
        }
    }
    pfr::robot::Robot rb;
    try {
        rb = pfr::robot::parse(text, "fuzz.toml", sets);
    } catch (const pfr::robot::RobotError &) {
        return 0;
    }
    check(rb);
    const auto kin = rb.make_kinematics();
    const Eigen::Vector3d tip =
        kin->to_tip(Eigen::Vector3d(rb.rest_pose[0], rb.rest_pose[1], rb.rest_pose[2]));
    (void)tip;
    const auto arm = rb.make_arm();
    if (!arm) {
        finding("no plant");
    }
    const pfr::robot::Vec3d km = rb.model_km();
    if (!finite3(km) || !finite3(rb.stall_km())) {
        finding("non-finite model KM");
    }
    return 0;
}
