// Deterministic decimation of long series for drawing: what is dropped cannot change the image.
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <vector>

namespace pfr::report {

// True when the finite values of x never decrease (a time axis).
bool is_monotone(const std::vector<double> &x);

enum class Thinning {
    // Per pixel column (floor(px)) keep the first, the lowest, the highest and the last point, in
    // input order. A column then looks the same (a vertical stroke from min to max joined to its
    // neighbours) whatever the number of samples: 80 000 samples on 1400 columns draw at most
    // 5600 points. For lines whose x never decreases.
    min_max_per_column,
    // Drop a point when it lies within `tol` pixels of the straight line drawn between the kept
    // points around it (Zhao-Saalfeld sleeve fitting, one pass, with a no-backtracking rule so a
    // spike that returns along itself keeps its tip). For any line: phase-plane loops, paths.
    line_tolerance,
    // Keep a point when it is at least `tol` pixels (in x or y) from the last kept one. For
    // markers.
    point_spacing,
};

// The points worth drawing of a polyline already mapped to pixels (px, py of equal length), as runs
// of input indices, ascending; a non-finite point ends a run (a gap in the line). The first and
// last point of a run are always kept. Every kept point is an input sample (nothing is averaged),
// so a CSV of them holds real samples. Pure function of its input.
std::vector<std::vector<size_t>> decimate_for_drawing(const std::vector<double> &px,
                                                      const std::vector<double> &py, Thinning how,
                                                      double tol = 0.5);

} // namespace pfr::report
