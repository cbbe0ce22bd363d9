// CSV and JSON output of a generated path; the CSV file is written atomically.
// SPDX-License-Identifier: MIT
#include "pfr/path/io.hpp"

#include "pfr/common/atomic_write.hpp"

#include <charconv>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace pfr::path {
namespace {

std::string json_string(const std::string &s) {
    std::string o = "\"";
    for (const char c : s) {
        switch (c) {
        case '"':
            o += "\\\"";
            break;
        case '\\':
            o += "\\\\";
            break;
        case '\n':
            o += "\\n";
            break;
        case '\t':
            o += "\\t";
            break;
        case '\r':
            o += "\\r";
            break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
                o += buf;
            } else {
                o += c;
            }
        }
    }
    return o + "\"";
}

std::string json_vec(const Vec3 &v) {
    return "[" + format_number(v.x()) + "," + format_number(v.y()) + "," + format_number(v.z()) +
           "]";
}

} // namespace

std::string format_number(double v) {
    if (v == 0.0) {
        return "0"; // also -0
    }
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
}

void write_csv(const Path &path, std::ostream &out) {
    out << "segment,x,y,z\n";
    for (std::size_t si = 0; si < path.segments.size(); ++si) {
        const SegmentResult &r = path.segments[si];
        for (std::size_t k = r.first; k < r.first + r.count; ++k) {
            const Vec3 &p = path.waypoints[k];
            out << (si + 1) << ',' << format_number(p.x()) << ',' << format_number(p.y()) << ','
                << format_number(p.z()) << '\n';
        }
    }
}

void write_csv_file(const Path &path, const std::string &file) {
    std::ostringstream out;
    write_csv(path, out);
    // Whole or absent; a device, FIFO or a symbolic link's target written as pfr::io says.
    pfr::io::write_file_atomic(file, out.str(), ".tmp." + std::to_string(::getpid()));
}

void write_json(const Path &path, std::ostream &out, bool with_waypoints) {
    out << "{\"name\":" << json_string(path.name) << ",\"file\":" << json_string(path.file)
        << ",\"description\":" << json_string(path.description) << ",\"points\":" << path.points()
        << ",\"start_in\":" << json_vec(path.start) << ",\"home_in\":" << json_vec(path.home)
        << ",\"max_step_in\":" << json_vec(path.max_step_taken)
        << ",\"bbox_in\":{\"min\":" << json_vec(path.bbox_min)
        << ",\"max\":" << json_vec(path.bbox_max) << "}"
        << ",\"scale\":" << format_number(path.scale) << ",\"limited\":" << path.limited
        << ",\"segments\":[";
    for (std::size_t i = 0; i < path.segments.size(); ++i) {
        const SegmentResult &r = path.segments[i];
        out << (i ? "," : "") << "{\"index\":" << (i + 1) << ",\"kind\":\"" << kind_name(r.kind)
            << "\",\"label\":" << json_string(r.label) << ",\"points\":" << r.count
            << ",\"max_step_in\":" << json_vec(r.max_step)
            << ",\"finish_in\":" << json_vec(r.finish) << "}";
    }
    out << "]";
    if (with_waypoints) {
        out << ",\"waypoints_in\":[";
        for (std::size_t k = 0; k < path.waypoints.size(); ++k) {
            out << (k ? "," : "") << json_vec(path.waypoints[k]);
        }
        out << "]";
    }
    out << "}\n";
}

} // namespace pfr::path
