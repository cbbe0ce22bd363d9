// Property checks shared by the path tests: step limits, exact finishes, continuity, residuals.
// SPDX-License-Identifier: MIT
#pragma once

#include "pfr/path/path.hpp"

#include <functional>

namespace pfr::path::test {

// The point of segment `seg` of `spec` at curve parameter u, evaluated with a fresh muparser
// (independently of the library's wrapper). Lines are not curves: do not call for them.
Vec3 curve_point(const PathSpec &spec, const SegmentSpec &seg, double u);

// Expects, for `path` generated from `spec` (not limited):
//  - every step, from the start on, within its segment's maximum per axis (rounding: 1e-9 rel.);
//  - every segment ends exactly at its finish (lines: the target; curves: the curve at the end
//    of its range, reached with the parameter exactly at that end);
//  - the chain is continuous: each curve starts (within 1e-9) where the previous segment ended;
//  - every waypoint lies on its curve or line: residual <= `residual_tol` (scaled by CARSC);
//  - the reported counts, maximum step taken and bounding box are right.
void expect_path_properties(const PathSpec &spec, const Path &path, double residual_tol = 1e-9);

} // namespace pfr::path::test
