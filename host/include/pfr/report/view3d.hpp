// Orthographic 3-D -> 2-D projection for the cube view (the thesis' ROBCOMP1 plot).
// SPDX-License-Identifier: MIT
#pragma once

#include <array>

namespace pfr::report {

using Point3 = std::array<double, 3>;

// A viewer far away in direction (azimuth, elevation), looking at the box [lo, hi]. The box is
// first mapped to the unit cube (each axis on its own, like DISSPLA's VOLM3D 7 x 7 x 7 volume),
// then projected orthographically onto the screen: u to the right, v up, in unit-cube lengths.
//   azimuth:   degrees, the viewer's direction in the ground plane, from +x toward +y about +z;
//   elevation: degrees above the ground plane (0: level, 90: from straight above).
// The default (-125, 25) looks from the -x, -y, +z side, so the floor (z = lo) and the walls
// y = hi (XZ) and x = hi (YZ), where ROBCOMP1 drew the projections, are the far faces. The origin
// corner is nearest, at the bottom; +x runs into the picture to the right, +y into the picture to
// the left, +z up. (The thesis' commented-out VUABS(-30, -10, 23) is azimuth -161.6, elevation 36.)
struct View3D {
    double azimuth_deg = -125.0;
    double elevation_deg = 25.0;
    Point3 lo{0.0, 0.0, 0.0};
    Point3 hi{1.0, 1.0, 1.0};

    // Unit-cube coordinates of p (0..1 inside the box).
    Point3 normalize(const Point3 &p) const;
    // Screen position of p: {u, v}.
    std::array<double, 2> project(const Point3 &p) const;
};

} // namespace pfr::report
