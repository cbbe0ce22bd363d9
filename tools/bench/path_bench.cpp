// pfr-bench-path: generated waypoints per second for a long parametric helix, as one JSON object.
// SPDX-License-Identifier: MIT
#include "pfr/common/version.hpp"
#include "pfr/path/io.hpp"
#include "pfr/path/path.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

// Usage: pfr-bench-path [--turns N] [--max-step INCH] [--dt T] [--repeat R]
// The helix is Figure 6.9's (radius 0.5 about (0.5, 0.5), rising 0 -> 1 in z) with many more
// turns and a fine step. dt is chosen larger than the step allows, so every step goes through the
// eqn 5.1 shrink as well as the midpoint check: this is the generator's full per-point cost.
int main(int argc, char **argv) {
    if (pfr::print_version_if_asked(argc, argv, "pfr-bench-path")) {
        return 0;
    }
    double turns = 1000;
    double max_step = 0.001;
    double dt = 0.01;
    int repeat = 3;
    for (int i = 1; i < argc; ++i) {
        const bool has = i + 1 < argc;
        if (std::strcmp(argv[i], "--turns") == 0 && has) {
            turns = std::atof(argv[++i]);
        } else if (std::strcmp(argv[i], "--max-step") == 0 && has) {
            max_step = std::atof(argv[++i]);
        } else if (std::strcmp(argv[i], "--dt") == 0 && has) {
            dt = std::atof(argv[++i]);
        } else if (std::strcmp(argv[i], "--repeat") == 0 && has) {
            repeat = std::atoi(argv[++i]);
        } else {
            const bool help =
                std::strcmp(argv[i], "-h") == 0 || std::strcmp(argv[i], "--help") == 0;
            std::fprintf(help ? stdout : stderr,
                         "usage: pfr-bench-path [--turns N] [--max-step INCH] [--dt T] "
                         "[--repeat R]\nTimes the generation of a parametric helix (default 1000 "
                         "turns, max step 0.001, dt 0.01, best of 3); prints JSON with "
                         "path_points_per_s.\n");
            return help ? 0 : 2;
        }
    }
    using pfr::path::SegmentKind;
    pfr::path::PathSpec spec;
    spec.name = "bench-helix";
    spec.start = pfr::path::Vec3(1.0, 0.5, 0.0);
    spec.max_step = pfr::path::Vec3::Constant(max_step);
    spec.dt = dt;
    spec.max_points = pfr::path::kMaxPointsLimit; // 2.8 M points: well inside
    spec.constants = {{"turns", turns}};
    pfr::path::SegmentSpec s;
    s.kind = SegmentKind::Parametric;
    s.x = "0.5*cos(t)+0.5";
    s.y = "0.5*sin(t)+0.5";
    s.z = "t/(2*pi*turns)";
    s.range = {0.0, 2.0 * 3.14159265358979323846 * turns};
    spec.segments.push_back(s);

    double best = 0.0;
    std::size_t points = 0;
    for (int r = 0; r < repeat; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        const pfr::path::Path path = pfr::path::generate(spec);
        const double sec =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        points = path.points();
        const double rate = static_cast<double>(points) / sec;
        best = rate > best ? rate : best;
    }
    std::printf("{\"path_points_per_s\": %.4g, \"points\": %zu, \"turns\": %s, \"max_step\": %s, "
                "\"dt\": %s, \"repeat\": %d}\n",
                best, points, pfr::path::format_number(turns).c_str(),
                pfr::path::format_number(max_step).c_str(), pfr::path::format_number(dt).c_str(),
                repeat);
    return 0;
}
