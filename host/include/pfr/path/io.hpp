// Writing a generated path as CSV (the waypoint table) or JSON (summary plus waypoints).
// SPDX-License-Identifier: MIT
#pragma once

#include "pfr/path/path.hpp"

#include <ostream>
#include <string>

namespace pfr::path {

// Header `segment,x,y,z`, then one row per waypoint (segment is 1-based; positions in inches,
// shortest round-trip decimal).
void write_csv(const Path &path, std::ostream &out);

// Writes the CSV to `file` through a temporary in the same directory, renamed into place only when
// complete: on any failure no partial file is left. Throws std::runtime_error on I/O failure.
void write_csv_file(const Path &path, const std::string &file);

// One JSON object: name, file, description, points, start, home, max_step [x,y,z] actually taken,
// bbox {min,max}, scale, limited, segments [{index, kind, label, points, max_step, finish}] and,
// when `with_waypoints`, waypoints [[x,y,z], ...].
void write_json(const Path &path, std::ostream &out, bool with_waypoints = true);

// Shortest decimal that reads back as the same double (std::to_chars).
std::string format_number(double v);

} // namespace pfr::path
