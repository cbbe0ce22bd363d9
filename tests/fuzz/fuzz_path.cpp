// libFuzzer target: a path file's text, as `pfr path FILE --robot R` and `pfr run FILE` take it:
// parse_spec (TOML, constants, expressions), generate, the CSV and JSON writers, and the joint
// conversion of both shipped robots (with the file's [spherical] settings for the articulated
// arm). Bad input must end in PathError (or, for the conversion, KinematicsError /
// std::invalid_argument, which the CLI reports as bad input); anything else escaping, a crash, a
// sanitizer report, a leak or a broken invariant of the waypoint table is a finding.
// SPDX-License-Identifier: MIT
#include "pfr/kinematics/kinematics.hpp"
#include "pfr/path/io.hpp"
#include "pfr/path/path.hpp"
#include "pfr/robot/robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <ostream>
#include <streambuf>
#include <string>

namespace {

using pfr::path::Vec3;

// The generator's point cap for fuzzing: a file may ask for up to 10^7 points (seconds each);
// the code paths are the same at this size, and the cap's own error is reached sooner.
constexpr std::size_t kFuzzMaxPoints = 2000;

// Discards what the writers produce (they run for their formatting code only).
class NullBuf : public std::streambuf {
  protected:
    int overflow(int c) override { return traits_type::not_eof(c); }
    std::streamsize xsputn(const char *, std::streamsize n) override { return n; }
};

[[noreturn]] void finding(const char *what, const std::string &detail) {
    std::fprintf(stderr, "fuzz_path: %s: %s\n", what, detail.c_str());
    std::abort();
}

bool finite(const Vec3 &v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// What generate() promises (path.hpp): a non-empty table within the cap, every point finite and
// inside the workspace (clipped there with `limit`), and every step from the start on within its
// segment's maximum per axis.
void check_path(const pfr::path::PathSpec &spec, const pfr::path::Path &p) {
    if (p.waypoints.empty() || p.waypoints.size() > spec.max_points) {
        finding("point count", std::to_string(p.waypoints.size()));
    }
    if (p.param.size() != p.waypoints.size()) {
        finding("param count", std::to_string(p.param.size()));
    }
    const double tol = 1e-9;
    for (std::size_t i = 0; i < p.waypoints.size(); ++i) {
        const Vec3 &w = p.waypoints[i];
        if (!finite(w)) {
            finding("non-finite waypoint", std::to_string(i));
        }
        for (int k = 0; k < 3; ++k) {
            if (w[k] < -tol || w[k] > spec.workspace[k] + tol) {
                finding("waypoint outside the workspace", std::to_string(i));
            }
        }
    }
    std::size_t next = 0;
    Vec3 prev = p.start;
    for (const pfr::path::SegmentResult &r : p.segments) {
        if (r.first != next || r.first + r.count > p.waypoints.size()) {
            finding("segment table", std::to_string(r.first) + "+" + std::to_string(r.count));
        }
        for (std::size_t i = r.first; i < r.first + r.count; ++i) {
            for (int k = 0; k < 3; ++k) {
                const double step = std::abs(p.waypoints[i][k] - prev[k]);
                if (step > r.max_step[k] * (1.0 + tol) + 1e-12) {
                    finding("step larger than the segment's maximum",
                            "waypoint " + std::to_string(i) + " axis " + std::to_string(k));
                }
            }
            prev = p.waypoints[i];
        }
        next = r.first + r.count;
    }
    if (next != p.waypoints.size()) {
        finding("segments do not cover the table", std::to_string(next));
    }
}

// The shipped robots' conversions, read once (the robot files are not what is fuzzed here).
struct Robots {
    pfr::kinematics::ConversionOptions articulated;
    double ro = 0.5;
};
const Robots &robots() {
    static const Robots r = [] {
        Robots x;
        x.articulated = pfr::robot::load("articulated").conversion;
        x.ro = pfr::robot::load("cartesian").ro;
        return x;
    }();
    return r;
}

void convert(const pfr::kinematics::Kinematics &kin, const pfr::path::Path &p) {
    try {
        const pfr::kinematics::JointPath jp = kin.to_joints(p.start, p.waypoints);
        if (jp.q.size() != p.waypoints.size() || jp.tip.size() != p.waypoints.size()) {
            finding("joint path size", std::to_string(jp.q.size()));
        }
    } catch (const pfr::kinematics::KinematicsError &) {
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const std::string text(reinterpret_cast<const char *>(data), size);
    pfr::path::PathSpec spec;
    pfr::path::Path path;
    try {
        spec = pfr::path::parse_spec(text, "fuzz.toml");
        spec.max_points = std::min(spec.max_points, kFuzzMaxPoints);
        path = pfr::path::generate(spec);
    } catch (const pfr::path::PathError &) {
        return 0;
    }
    check_path(spec, path);
    NullBuf nb;
    std::ostream null(&nb);
    pfr::path::write_csv(path, null);
    pfr::path::write_json(path, null);

    convert(pfr::kinematics::CartesianKinematics(robots().ro), path);
    pfr::kinematics::ConversionOptions o = robots().articulated;
    if (path.spherical) {
        const pfr::path::Spherical &s = *path.spherical;
        o.sph_limit = s.limit.value_or(o.sph_limit);
        o.sph_scale = s.scale.value_or(o.sph_scale);
        o.sph_scale_max = s.scale_max.value_or(o.sph_scale_max);
        o.usp_scale = s.unscale.value_or(o.usp_scale);
    }
    try {
        pfr::kinematics::validate(o);
    } catch (const std::invalid_argument &) {
        return 0; // `pfr path --robot articulated` refuses these options (exit 2)
    }
    convert(pfr::kinematics::ArticulatedKinematics(o), path);
    return 0;
}
