// The synthetic circle run used by the report's tests and benchmark.
// SPDX-License-Identifier: MIT
#include "pfr/report/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pfr::report {

run::Trace synthetic_circle_trace(size_t samples, size_t waypoints, double tick_s) {
    using run::Vec3;
    run::Trace tr;
    tr.name = "synthetic circle";
    tr.tick_s = tick_s;
    waypoints = std::max<size_t>(waypoints, 8);
    const Vec3 home{0.0, 0.0, 0.0};
    const Vec3 start{1.0, 0.5, 0.5};
    const size_t leg = std::clamp<size_t>(waypoints / 10, 1, 13); // 13 steps: <= 0.1 in each
    const size_t circle = waypoints - 1 - 2 * leg;
    auto lerp = [](const Vec3 &a, const Vec3 &b, double f) {
        return Vec3{a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f};
    };
    tr.waypoints_in.push_back(home);
    for (size_t i = 1; i <= leg; ++i) {
        tr.waypoints_in.push_back(
            lerp(home, start, static_cast<double>(i) / static_cast<double>(leg)));
    }
    const double two_pi = 6.283185307179586;
    for (size_t i = 1; i < circle; ++i) {
        const double a = two_pi * static_cast<double>(i) / static_cast<double>(circle - 1);
        tr.waypoints_in.push_back({0.5 + 0.5 * std::cos(a), 0.5 + 0.5 * std::sin(a), 0.5});
    }
    tr.waypoints_in.push_back(start);
    for (size_t i = 1; i <= leg; ++i) {
        tr.waypoints_in.push_back(
            lerp(start, home, static_cast<double>(i) / static_cast<double>(leg)));
    }

    const size_t nwp = tr.waypoints_in.size();
    const size_t every = std::max<size_t>(1, samples / nwp);
    const double w = 700.0; // rad/s
    const double zeta = 0.9;
    const double vsat = 12.0; // V
    Vec3 x = home;
    Vec3 v{};
    Vec3 cur{};
    size_t wp = 0;
    tr.samples.reserve(samples);
    for (size_t k = 0; k < samples; ++k) {
        const Vec3 &r = tr.waypoints_in[std::min(wp, nwp - 1)];
        run::TraceSample s;
        s.tick = k;
        s.t = static_cast<double>(k) * tick_s;
        s.ref_in = r;
        s.tip_in = x;
        s.model_in = x;
        s.tip_vel_in_s = v;
        s.wp_index = static_cast<uint32_t>(std::min(wp, nwp - 1));
        for (int a = 0; a < 3; ++a) {
            const double acc = w * w * (r[a] - x[a]) - 2.0 * zeta * w * v[a];
            // A saturating amplifier: about VSAT at the largest accelerations of a 0.1 in step.
            s.volt[a] = std::clamp(acc / 2500.0, -vsat, vsat);
            cur[a] += tick_s / 1e-3 * (s.volt[a] / 2.0 - cur[a]); // 2 ohm, 1 ms armature lag
            s.current_a[a] = cur[a];
            v[a] += acc * tick_s;
            x[a] += v[a] * tick_s;
        }
        tr.samples.push_back(s);
        if (wp < nwp && (k + 1) % every == 0) {
            run::Advance adv;
            adv.index = static_cast<uint32_t>(wp);
            adv.tick = k;
            adv.t = s.t;
            adv.waypoint_in = tr.waypoints_in[wp];
            adv.tip_in = s.tip_in;
            tr.advances.push_back(adv);
            ++wp;
        }
    }
    return tr;
}

} // namespace pfr::report
