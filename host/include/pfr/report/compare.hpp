// Several runs on one page (`pfr report A B ...`): the tip paths overlaid in each coordinate plane
// and the distance to the desired path over time, one colour per run, e.g. SIL against HIL or two
// input intervals.
// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "pfr/report/figures.hpp"
#include "pfr/report/plot.hpp"
#include "pfr/run/trace.hpp"

namespace pfr::report {

// One run of a comparison: its trace and the name it goes by in legends and the table.
struct ComparedRun {
    const run::Trace *trace = nullptr;
    std::string label;
};

// The desired path of the first run (dashed black) under every run's tip path (palette(i)),
// equal scales, in `plane`.
Figure compare_plane_figure(const std::vector<ComparedRun> &runs, Plane plane,
                            const Options &o = {});
// Each run's distance from its tip to its desired path against time, mil: the 20 ms running
// mean bold, every tick faint beneath when it chatters; the tolerance (o.tolerance_in) dotted.
Figure compare_distance_figure(const std::vector<ComparedRun> &runs, const Options &o = {});

} // namespace pfr::report
