// Orthographic projection of the cube view.
// SPDX-License-Identifier: MIT
#include "pfr/report/view3d.hpp"

#include <cmath>

namespace pfr::report {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

Point3 View3D::normalize(const Point3 &p) const {
    Point3 n{};
    for (int i = 0; i < 3; ++i) {
        const double span = hi[i] - lo[i];
        n[i] = span != 0.0 ? (p[i] - lo[i]) / span : 0.5;
    }
    return n;
}

std::array<double, 2> View3D::project(const Point3 &p) const {
    const Point3 n = normalize(p);
    const double az = azimuth_deg * kDeg;
    const double el = elevation_deg * kDeg;
    // Screen right r = (-sin az, cos az, 0); screen up w = (-sin el cos az, -sin el sin az, cos
    // el), both perpendicular to the viewing direction (cos el cos az, cos el sin az, sin el).
    const double u = -std::sin(az) * n[0] + std::cos(az) * n[1];
    const double v = -std::sin(el) * std::cos(az) * n[0] - std::sin(el) * std::sin(az) * n[1] +
                     std::cos(el) * n[2];
    return {u, v};
}

} // namespace pfr::report
