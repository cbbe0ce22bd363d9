// `pfr path`: generate a path's waypoint table from a shipped name or a path file.
// SPDX-License-Identifier: MIT
#include "command.hpp"

#include "pfr/path/io.hpp"
#include "pfr/path/path.hpp"
#include "pfr/run/args.hpp"

#include <nlohmann/json.hpp>
#include <sstream>

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

namespace {

// Six significant digits for the human summary (--json and --csv keep every digit).
std::string format_number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

struct PathOptions {
    std::string target;
    bool list = false;
    bool json = false;
    std::string csv;
    std::optional<double> scale;
    std::optional<double> scale_ref;
    bool limit = false;
    std::optional<std::size_t> max_points;
};

std::string vec(const pfr::path::Vec3 &v) {
    return "(" + format_number(v.x()) + ", " + format_number(v.y()) + ", " + format_number(v.z()) +
           ")";
}

void print_list(bool json) {
    const auto shipped = pfr::path::list_shipped();
    if (json) {
        std::cout << "[";
        for (std::size_t i = 0; i < shipped.size(); ++i) {
            std::cout << (i ? "," : "") << "{\"name\":\"" << shipped[i].name
                      << "\",\"description\":\"";
            for (const char c : shipped[i].description) {
                if (c == '"' || c == '\\') {
                    std::cout << '\\';
                }
                std::cout << c;
            }
            std::cout << "\"}";
        }
        std::cout << "]\n";
        return;
    }
    std::size_t w = 4;
    for (const auto &s : shipped) {
        w = std::max(w, s.name.size());
    }
    for (const auto &s : shipped) {
        std::cout << s.name << std::string(w + 2 - s.name.size(), ' ') << s.description << "\n";
    }
    if (shipped.empty()) {
        std::cout << "(no path files in " << pfr::path::paths_dir() << ")\n";
    }
}

void print_summary(const pfr::path::Path &p) {
    std::cout << p.name << (p.description.empty() ? "" : ": " + p.description) << "\n";
    std::cout << "  file      " << p.file << "\n";
    std::cout << "  start     " << vec(p.start) << " in\n";
    std::cout << "  points    " << p.points() << "\n";
    std::cout << "  bbox      x [" << format_number(p.bbox_min.x()) << ", "
              << format_number(p.bbox_max.x()) << "]  y [" << format_number(p.bbox_min.y()) << ", "
              << format_number(p.bbox_max.y()) << "]  z [" << format_number(p.bbox_min.z()) << ", "
              << format_number(p.bbox_max.z()) << "] in\n";
    std::cout << "  max step  " << vec(p.max_step_taken) << " in (largest taken per axis)\n";
    if (p.scale != 1.0) {
        std::cout << "  scaled    x" << format_number(p.scale) << " (CARSC)\n";
    }
    if (p.limited > 0) {
        std::cout << "  limited   " << p.limited << " waypoints clipped to the workspace (CARLI)\n";
    }
    std::cout << "  segments\n";
    for (std::size_t i = 0; i < p.segments.size(); ++i) {
        const auto &s = p.segments[i];
        char head[64];
        std::snprintf(head, sizeof head, "    %2zu %-10s %7zu points  max step ", i + 1,
                      pfr::path::kind_name(s.kind), s.count);
        std::cout << head << vec(s.max_step) << "  to " << vec(s.finish)
                  << (s.label.empty() ? "" : "  " + s.label) << "\n";
    }
}

const char *const kFooter = R"FOOTER(
A path is a chain of segments in a TOML file (Goodway 1987, Ch. V and App. E):
  line        to = [x, y, z] | "home" | "next"   (HSTAR / FSTAR / FHOME)
  explicit    x = [start, finish], y = "f(x)", z = "g(x, y)"   (STARF)
  parametric  x, y, z = "...(t)", t = [ts, tf], dt   (SFPAR)
with max_step (inches per step per axis), slow (ACC), keep_repeats, [constants] and
[scale] factor/reference (CARSC), limit (CARLI). The shipped files in paths/ are
commented examples. Positions are inches; waypoints exclude the start point.
Exit status: 0 ok, 2 bad input (the message names file, line and key).)FOOTER";

// The path through a robot's kinematics: the joint waypoints the MCU would get, the largest
// joint step per axis, the round trip (tip -> joints -> tip) and the closest approach to the
// articulated arm's centre.
nlohmann::json joints_json(const pfr::kinematics::JointPath &jp, const pfr::robot::Robot &rb,
                           bool with_waypoints) {
    auto v3 = [](const pfr::kinematics::Vec3 &v) { return nlohmann::json{v[0], v[1], v[2]}; };
    nlohmann::json j = {{"robot", rb.name},
                        {"kinematics", rb.kinematics},
                        {"start_q_rad", v3(jp.start_q)},
                        {"max_joint_step_rad", v3(jp.max_joint_step)},
                        {"max_joint_step_waypoint",
                         {jp.max_step_index[0], jp.max_step_index[1], jp.max_step_index[2]}},
                        {"roundtrip_error_in", jp.roundtrip_error},
                        {"closest_approach_in", jp.closest_approach},
                        {"limited", jp.limited}};
    if (with_waypoints) {
        j["waypoints_q_rad"] = nlohmann::json::array();
        j["direct_conversion_in"] = nlohmann::json::array();
        for (size_t i = 0; i < jp.q.size(); i++) {
            j["waypoints_q_rad"].push_back(v3(jp.q[i]));
            j["direct_conversion_in"].push_back(v3(jp.tip[i]));
        }
    }
    return j;
}

void print_joints(const pfr::kinematics::JointPath &jp, const pfr::robot::Robot &rb) {
    std::cout << "  robot     " << rb.name << " (" << rb.kinematics << ", " << rb.file << ")\n";
    std::cout << "  start q   " << vec(jp.start_q) << " rad\n";
    std::cout << "  max joint step " << vec(jp.max_joint_step) << " rad (into waypoints "
              << jp.max_step_index[0] << ", " << jp.max_step_index[1] << ", "
              << jp.max_step_index[2] << ")\n";
    std::cout << "  round trip     " << format_number(jp.roundtrip_error)
              << " in (tip -> joints -> tip, largest)\n";
    if (rb.spherical()) {
        std::cout << "  closest approach " << format_number(jp.closest_approach)
                  << " in to the centre (keep-out " << format_number(rb.conversion.keep_out)
                  << ")\n";
        std::cout << "  limited   " << jp.limited << " points (CARLI/SPHLI)\n";
    }
}

} // namespace

static const bool registered = pfr::cli::add_command("path", [](CLI::App &app) {
    auto opt = std::make_shared<PathOptions>();
    auto ra = std::make_shared<pfr::run::RunArgs>();
    auto *sub = app.add_subcommand(
        "path", "Generate a path's tip waypoint table (no axis steps more than its maximum)");
    sub->add_option("path", opt->target, "Shipped path name (see --list) or a path file (.toml)")
        ->type_name("NAME|FILE");
    sub->add_flag("--list", opt->list, "List the shipped paths with a one-line description");
    sub->add_flag("--json", opt->json,
                  "Print JSON (points, max_step_in [x,y,z] taken, bbox_in, segments, waypoints_in; "
                  "inches) instead of the summary");
    auto *csv = sub->add_option("--csv", opt->csv,
                                "Write the waypoints to this CSV file (segment,x,y,z; inches); "
                                "written whole or not at all");
    sub->add_option("--scale", opt->scale,
                    "CARSC: scale so the largest coordinate becomes SF (overrides the file)")
        ->check(CLI::PositiveNumber);
    sub->add_option("--scale-ref", opt->scale_ref,
                    "CARSC reference: divide by max(REF, largest coordinate); 1 as in TRANSFOR, "
                    "0 to always normalise (default: the file's, else 1)")
        ->check(CLI::NonNegativeNumber);
    sub->add_flag("--limit", opt->limit,
                  "CARLI: clip points to the workspace instead of rejecting them");
    sub->add_option("--max-points", opt->max_points, "Cap on the number of waypoints")
        ->check(CLI::PositiveNumber);
    pfr::run::add_robot_options(sub, *ra);
    sub->footer(kFooter);
    return [opt, ra, sub, csv]() -> int {
        // Issue 16: these were ignored silently.
        if (opt->list && !opt->target.empty()) {
            throw pfr::cli::BadInput("--list lists the shipped paths: give it alone, not with " +
                                     opt->target + " (pfr path " + opt->target + " shows one)");
        }
        if (csv->count() > 0 && opt->csv.empty()) {
            throw pfr::cli::BadInput("--csv: give a file name, not an empty one");
        }
        if (opt->list) {
            print_list(opt->json);
            return pfr::cli::kOk;
        }
        if (opt->target.empty()) {
            throw pfr::cli::BadInput("path: give a path NAME or FILE (see pfr path --list)");
        }
        pfr::path::Path path;
        try {
            pfr::path::PathSpec spec = pfr::path::load_spec(opt->target);
            if (opt->scale || opt->scale_ref) {
                pfr::path::Scale sc = spec.scale.value_or(pfr::path::Scale{});
                if (opt->scale) {
                    sc.factor = *opt->scale;
                }
                if (opt->scale_ref) {
                    sc.reference = *opt->scale_ref;
                }
                spec.scale = sc;
            }
            if (opt->limit) {
                spec.limit = true;
            }
            if (opt->max_points) {
                spec.max_points = *opt->max_points;
            }
            path = pfr::path::generate(spec);
        } catch (const pfr::path::PathError &e) {
            throw pfr::cli::BadInput(e.what());
        }
        // Through a robot's kinematics only when one is asked for (the path alone otherwise).
        bool robot_given = false;
        for (const auto *o : sub->get_options()) {
            const std::string n = o->get_name();
            robot_given =
                robot_given || (o->count() > 0 && n != "path" && n != "--list" && n != "--json" &&
                                n != "--csv" && n != "--scale" && n != "--scale-ref" &&
                                n != "--limit" && n != "--max-points" && n != "--help");
        }
        std::optional<pfr::robot::Robot> rb;
        pfr::kinematics::JointPath jp;
        if (robot_given) {
            try {
                rb = pfr::run::load_robot(*ra, path);
                const auto kin = rb->make_kinematics();
                jp = kin->to_joints(path.start, path.waypoints);
            } catch (const pfr::kinematics::KinematicsError &e) {
                throw pfr::cli::BadInput(path.file + ": " + e.what());
            } catch (const std::invalid_argument &e) {
                throw pfr::cli::BadInput(e.what());
            } catch (const pfr::robot::RobotError &e) {
                throw pfr::cli::BadInput(e.what());
            }
        }
        if (!opt->csv.empty()) {
            std::error_code ec;
            if (std::filesystem::is_directory(opt->csv, ec)) {
                throw pfr::cli::BadInput("--csv: " + opt->csv +
                                         " is a directory; give a file name");
            }
            try {
                pfr::path::write_csv_file(path, opt->csv);
            } catch (const std::exception &e) {
                throw pfr::cli::BadInput(std::string("--csv: ") + e.what());
            }
        }
        if (opt->json && !rb) {
            pfr::path::write_json(path, std::cout);
        } else if (opt->json) {
            std::ostringstream js;
            pfr::path::write_json(path, js);
            auto j = nlohmann::json::parse(js.str());
            j["joints"] = joints_json(jp, *rb, true);
            std::cout << j.dump() << "\n";
        } else {
            print_summary(path);
            if (rb) {
                print_joints(jp, *rb);
            }
            if (!opt->csv.empty()) {
                std::cout << "  csv       " << opt->csv << "\n";
            }
        }
        return pfr::cli::kOk;
    };
});
