// Path generator: a chain of line / explicit / parametric segments turned into tip waypoints.
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

// Goodway 1987, Ch. V and App. E (ROBPATH: HSTAR, FSTAR, FHOME, STARF, SFPAR) and Ch. VI.B /
// VII.C (CARSC, CARLI), rebuilt. The user describes the tip path as a chain of segments; the
// generator turns it into a table of waypoints in which no axis moves more than its maximum step
// from one waypoint to the next.
//
// Units and frame: every position, step and workspace size is in inches, in the cartesian robot's
// base frame (x, y, z of Ch. II; the workspace is the first octant, [0, W] per axis, W = 1 by
// default: the thesis' unit cube). Curve parameters (`t`) are unit-free.
//
// Start and home: the robot's home point defaults to the origin, as in the listings (HSTAR starts
// "AT ZERO", FHOME returns to zero, HSPOS(1) = (0,0,0)). A path starts at `start`, which defaults
// to home; the tip is there before the first waypoint, so a simulator must initialise the plant at
// Path::start (the thesis' DSL programs took the first tuple as their initial state, Ch. VII.D).
// The waypoint table does not repeat the start: waypoints[0] is the first point after it.
namespace pfr::path {

// A tip position or a per-axis quantity (x, y, z), inches.
using Vec3 = Eigen::Vector3d;

// An error in a path file or spec: which file, line and key, and what is wrong.
class PathError : public std::runtime_error {
  public:
    // `line` is 1-based (0: unknown or built in code); `position` is the 1-based character
    // position inside the offending expression (0: not an expression error).
    PathError(std::string file, int line, std::string key, std::string message, int position = 0);

    const std::string &file() const noexcept { return file_; }
    int line() const noexcept { return line_; }
    const std::string &key() const noexcept { return key_; }
    const std::string &message() const noexcept { return message_; }
    int position() const noexcept { return position_; }

  private:
    std::string file_;
    int line_;
    std::string key_;
    std::string message_;
    int position_;
};

enum class SegmentKind : int {
    Line = 0,       // HSTAR / FSTAR / FHOME: straight line to a point
    Explicit = 1,   // STARF: y = f(x), z = g(x, y), x from start to finish
    Parametric = 2, // SFPAR: x(t), y(t), z(t), t from ts to tf
};

// "line", "explicit", "parametric".
const char *kind_name(SegmentKind kind);

// Where a line segment goes.
enum class LineTarget : int {
    Point = 0, // SegmentSpec::to
    Home = 1,  // PathSpec::home (FHOME)
    Next = 2,  // the start of the following (curve) segment (HSTAR / FSTAR)
};

// One segment of a path. Options left empty inherit the path's.
struct SegmentSpec {
    SegmentKind kind = SegmentKind::Line;
    std::string label; // optional, for listings and messages

    // Maximum step per axis (MAXODX/Y/Z), inches, > 0.
    std::optional<Vec3> max_step;
    // Slow-motion factor (the listing's ACC, "MAXODX=MAXODX/ACC"): the maximum step is divided by
    // it. Unset: the path's `slow` for curve segments, 1 for lines (the listings restore the "FAST"
    // step around FSTAR/FHOME).
    std::optional<double> slow;
    // Whether a zero-length line still emits its (repeated) end point, as FSTAR does.
    std::optional<bool> keep_repeats;

    // Line: the target.
    LineTarget target = LineTarget::Point;
    Vec3 to = Vec3::Zero();

    // Curves: expressions (muparser syntax, `^` for powers). Explicit uses y (of x) and z (of x
    // and y); parametric uses x, y, z (of t). Path constants, `pi` and `e` are available.
    std::string x, y, z;
    // Explicit: {x start, x finish} (must differ). Parametric: {ts, tf} (ts < tf).
    std::array<double, 2> range{0.0, 0.0};
    // Parametric: starting parameter increment of every step (DELT); unset: the path's `dt`.
    std::optional<double> dt;

    // 1-based lines of the segment and its keys in PathSpec::file, for messages (0: unknown).
    struct Lines {
        int segment = 0, to = 0, x = 0, y = 0, z = 0, range = 0;
    } lines;
};

// CARSC: coordinates are multiplied by factor / max(reference, largest coordinate of the path).
// reference = 1 is how TRANSFOR calls it (CARSC(SF, MAX) with MAX = 1.0: a path already inside the
// unit cube is only multiplied by SF); reference = 0 normalises the largest coordinate to SF.
struct Scale {
    double factor = 1.0;    // SF, > 0
    double reference = 1.0; // the listing's MAX argument, >= 0
};

// TRANSFOR's spherical routines for the articulated arm (App. G), as a path file asks for them
// (`[spherical]`); the cartesian robot has no spherical coordinates and does not use them. A key
// the file does not set leaves the robot's value.
struct Spherical {
    std::optional<bool> limit;       // SPHLI: rho > 0.5 -> 0.5
    std::optional<double> scale;     // SPHSC SF; 0 = off
    std::optional<double> scale_max; // SPHSC MAX (TRANSFOR's SMAX)
    std::optional<double> unscale;   // USPSC SF, converting back to the tip (1 = none)
};

// Largest allowed PathSpec::max_points: bounds memory and time, and keeps waypoint indices in
// int32 downstream.
inline constexpr std::size_t kMaxPointsLimit = 10000000;

// Limits on a path file's [constants]: at most kMaxConstants of them, each name an identifier
// ([A-Za-z_][A-Za-z0-9_]*) of at most kMaxConstantNameLength characters. They resolve in time
// linear in their number (each expression evaluated once, after the constants it uses).
inline constexpr std::size_t kMaxConstants = 10000;
inline constexpr std::size_t kMaxConstantNameLength = 64;

struct PathSpec {
    std::string name;        // shipped name or file stem
    std::string description; // one line
    std::string file;        // for messages; empty when built in code

    Vec3 home = Vec3::Zero();  // robot home point (Line target "home")
    std::optional<Vec3> start; // tip position before the first waypoint; unset: home

    Vec3 max_step = Vec3::Constant(0.1); // MAXOD per axis, inches (Ch. V restriction 7: 0.10)
    double slow = 1.0;                   // ACC for curve segments (see SegmentSpec::slow)
    double dt = 0.1;                     // DELT for parametric segments (Figure 6.9)
    bool keep_repeats = true;            // the thesis inserts repeats; the sequencer skips them
    // Cap on the steps a path takes: its waypoints plus the repeats keep_repeats = false drops
    // (a curve that stays still still takes steps); taking more is an error. At most
    // kMaxPointsLimit.
    std::size_t max_points = 1000000;

    Vec3 workspace = Vec3::Ones();      // upper corner of the reachable box [0, W], inches
    std::optional<Scale> scale;         // CARSC (applied after generation; step limits still hold)
    bool limit = false;                 // CARLI: clip to the workspace instead of rejecting points
    std::optional<Spherical> spherical; // SPHLI / SPHSC / USPSC for the articulated arm

    // Named constants usable in every expression, resolved to numbers.
    std::vector<std::pair<std::string, double>> constants;
    std::vector<SegmentSpec> segments;
};

struct SegmentResult {
    SegmentKind kind = SegmentKind::Line;
    std::string label;
    std::size_t first = 0; // index of its first waypoint
    std::size_t count = 0; // number of waypoints it emitted
    Vec3 max_step;         // the per-axis maximum its steps honour (after slow)
    Vec3 finish;           // where it ends (after scaling and limiting)
};

struct Path {
    std::string name, description, file;
    Vec3 home = Vec3::Zero();
    Vec3 start = Vec3::Zero(); // the tip before waypoints[0]
    // Tip positions in order, inches.
    std::vector<Vec3> waypoints;
    // Curve parameter of each waypoint: x (explicit), t (parametric), or the fraction 0..1 along a
    // line. Lets callers check a waypoint against its equation.
    std::vector<double> param;
    std::vector<SegmentResult> segments;
    Vec3 max_step_taken = Vec3::Zero(); // largest |step| per axis, start included
    Vec3 bbox_min = Vec3::Zero();       // over start and waypoints
    Vec3 bbox_max = Vec3::Zero();
    double scale = 1.0;                 // factor CARSC applied (1: none)
    std::optional<Spherical> spherical; // the spec's, for the articulated conversion
    std::size_t limited = 0;            // waypoints CARLI clipped

    std::size_t points() const { return waypoints.size(); }
};

// Generates the waypoint table. Throws PathError (naming the segment and key) for bad
// expressions, non-finite values, an empty result, the point cap, points outside the workspace
// (unless limiting), or a curve that cannot advance.
Path generate(const PathSpec &spec);

// Parses a path file's text (TOML). `file` is used in messages and for the default name.
PathSpec parse_spec(const std::string &toml_text, const std::string &file = "<string>");

// Reads a path file, or a shipped path by name (see paths_dir()).
PathSpec load_spec(const std::string &name_or_file);

// load_spec + generate.
Path load(const std::string &name_or_file);

// Directory of the shipped paths: $PFR_PATHS_DIR if set, else the source tree's paths/.
std::string paths_dir();

// The file a name refers to: an existing file as given, else <paths_dir()>/<name>.toml.
std::string resolve(const std::string &name_or_file);

struct ShippedPath {
    std::string name, description, file;
};
// The shipped paths, thesis ones first in Table 7.1 order, then any others by name.
std::vector<ShippedPath> list_shipped();

} // namespace pfr::path
