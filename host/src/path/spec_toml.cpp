// Path files: TOML (toml++) to PathSpec, with messages naming the file, line and key.
// SPDX-License-Identifier: MIT
#include "expr.hpp"
#include "pfr/path/io.hpp"
#include "pfr/path/path.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <vector>

namespace pfr::path {
namespace {

using detail::Constants;
using detail::Origin;

int line_of(const toml::node &n) {
    return static_cast<int>(n.source().begin.line);
}
int line_of(const toml::key &k) {
    return static_cast<int>(k.source().begin.line);
}

// "a table", "an integer", ... for messages.
const char *type_name(const toml::node &n) {
    switch (n.type()) {
    case toml::node_type::table:
        return "a table";
    case toml::node_type::array:
        return "an array";
    case toml::node_type::string:
        return "a string";
    case toml::node_type::integer:
        return "an integer";
    case toml::node_type::floating_point:
        return "a float";
    case toml::node_type::boolean:
        return "a boolean";
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time:
        return "a date/time";
    default:
        return "a value";
    }
}

std::string join(const std::vector<std::string> &v) {
    std::string s;
    for (const auto &x : v) {
        s += (s.empty() ? "" : ", ") + x;
    }
    return s;
}

class Reader {
  public:
    explicit Reader(std::string file) : file_(std::move(file)) {}

    [[noreturn]] void fail(int line, const std::string &key, const std::string &msg) const {
        throw PathError(file_, line, key, msg);
    }

    // A number, or a string holding an expression of the constants ("6*pi").
    double number(const toml::node &n, const std::string &key) const {
        if (n.is_integer() || n.is_floating_point()) {
            const double v = n.value<double>().value_or(0.0);
            if (!std::isfinite(v)) {
                fail(line_of(n), key, "must be finite, not " + format_number(v));
            }
            return v;
        }
        if (n.is_string()) {
            return detail::eval_constant(n.as_string()->get(), constants_,
                                         Origin{file_, line_of(n), key});
        }
        fail(line_of(n), key,
             std::string("must be a number or an expression string, not ") + type_name(n));
    }

    double positive(const toml::node &n, const std::string &key) const {
        const double v = number(n, key);
        if (!(v > 0.0)) {
            fail(line_of(n), key, "must be positive, not " + format_number(v));
        }
        return v;
    }

    Vec3 vec3(const toml::node &n, const std::string &key) const {
        const toml::array *a = n.as_array();
        if (a == nullptr || a->size() != 3) {
            fail(line_of(n), key, "must be an array of 3 numbers [x, y, z]");
        }
        Vec3 v;
        for (std::size_t k = 0; k < 3; ++k) {
            v[static_cast<Eigen::Index>(k)] =
                number(*a->get(k), key + "[" + std::to_string(k + 1) + "]");
        }
        return v;
    }

    std::array<double, 2> range(const toml::node &n, const std::string &key,
                                const char *what) const {
        const toml::array *a = n.as_array();
        if (a == nullptr || a->size() != 2) {
            fail(line_of(n), key, std::string("must be an array [start, finish] of ") + what);
        }
        return {number(*a->get(0), key + "[1]"), number(*a->get(1), key + "[2]")};
    }

    // One number for every axis, or [x, y, z]; each > 0 (MAXOD or MAXODX/Y/Z).
    Vec3 step(const toml::node &n, const std::string &key) const {
        Vec3 v = n.is_array() ? vec3(n, key) : Vec3::Constant(number(n, key));
        for (int k = 0; k < 3; ++k) {
            if (!(v[k] > 0.0)) {
                fail(line_of(n), key, "must be positive, not " + format_number(v[k]));
            }
        }
        return v;
    }

    bool boolean(const toml::node &n, const std::string &key) const {
        if (!n.is_boolean()) {
            fail(line_of(n), key, std::string("must be true or false, not ") + type_name(n));
        }
        return n.as_boolean()->get();
    }

    std::string string(const toml::node &n, const std::string &key) const {
        if (!n.is_string()) {
            fail(line_of(n), key, std::string("must be a string, not ") + type_name(n));
        }
        return n.as_string()->get();
    }

    // An expression: a string, or a plain number (z = 0.5).
    std::string expression(const toml::node &n, const std::string &key) const {
        if (n.is_integer() || n.is_floating_point()) {
            return format_number(n.value<double>().value_or(0.0));
        }
        if (!n.is_string()) {
            fail(line_of(n), key, std::string("must be an expression string, not ") + type_name(n));
        }
        return n.as_string()->get();
    }

    void read_constants(const toml::node &n) {
        const toml::table *t = n.as_table();
        if (t == nullptr) {
            fail(line_of(n), "constants", "must be a table of name = value");
        }
        if (t->size() > kMaxConstants) {
            fail(line_of(n), "constants",
                 "at most " + std::to_string(kMaxConstants) + " constants, not " +
                     std::to_string(t->size()));
        }
        struct Pending {
            std::string name, text;
            int line;
            std::vector<std::string> uses; // the names its expression uses
            std::vector<std::size_t> deps; // indices of the pending constants among them
        };
        std::vector<Pending> pending;
        std::unordered_map<std::string, double> known;
        for (auto &&[k, v] : *t) {
            const std::string name(k.str());
            check_constant_name(name, line_of(k));
            const std::string key = "constants." + name;
            if (detail::is_reserved_name(name)) {
                fail(line_of(k), key,
                     "'" + name + "' is a variable, built-in constant or function");
            }
            if (v.is_string()) {
                pending.push_back({name, v.as_string()->get(), line_of(v), {}, {}});
            } else {
                constants_.emplace_back(name, number(v, key));
                known.emplace(name, constants_.back().second);
            }
        }
        // Constants may use one another: evaluate each once, after those it uses (depth-first,
        // in file order), so the time is linear in their number; a cycle is named.
        std::unordered_map<std::string, std::size_t> index;
        for (std::size_t i = 0; i < pending.size(); ++i) {
            index.emplace(pending[i].name, i);
        }
        for (Pending &p : pending) {
            p.uses = detail::used_names(p.text);
            for (const std::string &u : p.uses) {
                const auto it = index.find(u);
                if (it != index.end()) {
                    p.deps.push_back(it->second);
                }
            }
        }
        enum class Mark { New, Open, Done };
        std::vector<Mark> mark(pending.size(), Mark::New);
        struct Frame {
            std::size_t node, next; // next: the index in deps to visit next
        };
        std::vector<Frame> stack;
        for (std::size_t root = 0; root < pending.size(); ++root) {
            if (mark[root] != Mark::New) {
                continue;
            }
            mark[root] = Mark::Open;
            stack.push_back({root, 0});
            while (!stack.empty()) {
                Frame &f = stack.back();
                const Pending &p = pending[f.node];
                if (f.next < p.deps.size()) {
                    const std::size_t d = p.deps[f.next++];
                    if (mark[d] == Mark::Open) {
                        fail_cycle(pending[d].name, pending[d].line, stack, d, pending);
                    }
                    if (mark[d] == Mark::New) {
                        mark[d] = Mark::Open;
                        stack.push_back({d, 0});
                    }
                    continue;
                }
                // Every constant it uses is known: only those are given to the parser.
                Constants used;
                for (const std::string &u : p.uses) {
                    const auto it = known.find(u);
                    if (it != known.end()) {
                        used.emplace_back(u, it->second);
                    }
                }
                const double v = detail::eval_constant(
                    p.text, used, Origin{file_, p.line, "constants." + p.name});
                constants_.emplace_back(p.name, v);
                known.emplace(p.name, v);
                mark[f.node] = Mark::Done;
                stack.pop_back();
            }
        }
    }

    const Constants &constants() const { return constants_; }

  private:
    // [A-Za-z_][A-Za-z0-9_]*, at most kMaxConstantNameLength characters (a plain loop: a regex
    // match recurses per character and overflowed the stack on a 50,000-character name).
    void check_constant_name(const std::string &name, int line) const {
        if (name.size() > kMaxConstantNameLength) {
            fail(line, "constants." + name.substr(0, 16) + "...",
                 "a constant's name must be at most " + std::to_string(kMaxConstantNameLength) +
                     " characters, not " + std::to_string(name.size()));
        }
        auto letter = [](char c) {
            return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
        };
        bool ok = !name.empty() && letter(name[0]);
        for (std::size_t i = 1; ok && i < name.size(); ++i) {
            ok = letter(name[i]) || (name[i] >= '0' && name[i] <= '9');
        }
        if (!ok) {
            fail(line, "constants." + name,
                 "a constant's name must be an identifier ([A-Za-z_][A-Za-z0-9_]*)");
        }
    }

    // "constants a -> b -> a refer to one another in a cycle", at the first one's line.
    template <class Frames, class PendingList>
    [[noreturn]] void fail_cycle(const std::string &name, int line, const Frames &stack,
                                 std::size_t closing, const PendingList &pending) const {
        std::string chain;
        bool in = false;
        for (const auto &f : stack) {
            in = in || f.node == closing;
            if (in) {
                chain += pending[f.node].name + " -> ";
            }
        }
        chain += name;
        fail(line, "constants." + name, "constants refer to one another in a cycle: " + chain);
    }

    std::string file_;
    Constants constants_;
};

const std::vector<std::string> kTopKeys = {"name",       "description", "home",     "start",
                                           "max_step",   "slow",        "dt",       "keep_repeats",
                                           "max_points", "workspace",   "limit",    "scale",
                                           "constants",  "segment",     "spherical"};
const std::vector<std::string> kCommonSegKeys = {"kind", "label", "max_step", "slow",
                                                 "keep_repeats"};

SegmentSpec read_segment(const Reader &r, const toml::node &node, std::size_t i) {
    const std::string base = "segment[" + std::to_string(i + 1) + "]";
    const toml::table *t = node.as_table();
    if (t == nullptr) {
        r.fail(line_of(node), base, "must be a table");
    }
    SegmentSpec s;
    s.lines.segment = line_of(node);
    const toml::node *kind = t->get("kind");
    if (kind == nullptr) {
        r.fail(s.lines.segment, base, "missing key 'kind' (line, explicit or parametric)");
    }
    const std::string k = r.string(*kind, base + ".kind");
    std::vector<std::string> allowed = kCommonSegKeys;
    std::vector<std::string> required;
    if (k == "line") {
        s.kind = SegmentKind::Line;
        allowed.insert(allowed.end(), {"to"});
        required = {"to"};
    } else if (k == "explicit") {
        s.kind = SegmentKind::Explicit;
        allowed.insert(allowed.end(), {"x", "y", "z"});
        required = {"x", "y", "z"};
    } else if (k == "parametric") {
        s.kind = SegmentKind::Parametric;
        allowed.insert(allowed.end(), {"x", "y", "z", "t", "dt"});
        required = {"x", "y", "z", "t"};
    } else {
        r.fail(line_of(*kind), base + ".kind",
               "unknown segment kind '" + k + "' (expected line, explicit or parametric)");
    }
    for (auto &&[key, v] : *t) {
        const std::string name(key.str());
        if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
            r.fail(line_of(key), base + "." + name,
                   "unknown key '" + name + "' for a " + k + " segment (allowed: " + join(allowed) +
                       ")");
        }
    }
    for (const auto &name : required) {
        if (t->get(name) == nullptr) {
            r.fail(s.lines.segment, base, "missing key '" + name + "' for a " + k + " segment");
        }
    }
    if (const toml::node *v = t->get("label")) {
        s.label = r.string(*v, base + ".label");
    }
    if (const toml::node *v = t->get("max_step")) {
        s.max_step = r.step(*v, base + ".max_step");
    }
    if (const toml::node *v = t->get("slow")) {
        s.slow = r.positive(*v, base + ".slow");
    }
    if (const toml::node *v = t->get("keep_repeats")) {
        s.keep_repeats = r.boolean(*v, base + ".keep_repeats");
    }
    switch (s.kind) {
    case SegmentKind::Line: {
        const toml::node &to = *t->get("to");
        s.lines.to = line_of(to);
        if (to.is_string()) {
            const std::string where = to.as_string()->get();
            if (where == "home") {
                s.target = LineTarget::Home;
            } else if (where == "next") {
                s.target = LineTarget::Next;
            } else {
                r.fail(s.lines.to, base + ".to",
                       "must be [x, y, z], \"home\" or \"next\", not \"" + where + "\"");
            }
        } else {
            s.target = LineTarget::Point;
            s.to = r.vec3(to, base + ".to");
        }
        break;
    }
    case SegmentKind::Explicit: {
        const toml::node &x = *t->get("x");
        s.lines.range = line_of(x);
        s.lines.x = s.lines.range;
        s.range =
            r.range(x, base + ".x", "x (y = f(x) and z = g(x, y) run from x start to finish)");
        const toml::node &y = *t->get("y");
        s.lines.y = line_of(y);
        s.y = r.expression(y, base + ".y");
        const toml::node &z = *t->get("z");
        s.lines.z = line_of(z);
        s.z = r.expression(z, base + ".z");
        break;
    }
    case SegmentKind::Parametric: {
        const toml::node &tr = *t->get("t");
        s.lines.range = line_of(tr);
        s.range = r.range(tr, base + ".t", "t [ts, tf]");
        const char *names[3] = {"x", "y", "z"};
        std::string *dst[3] = {&s.x, &s.y, &s.z};
        int *lines[3] = {&s.lines.x, &s.lines.y, &s.lines.z};
        for (int a = 0; a < 3; ++a) {
            const toml::node &e = *t->get(names[a]);
            *lines[a] = line_of(e);
            *dst[a] = r.expression(e, base + "." + names[a]);
        }
        if (const toml::node *v = t->get("dt")) {
            s.dt = r.positive(*v, base + ".dt");
        }
        break;
    }
    }
    return s;
}

} // namespace

PathSpec parse_spec(const std::string &toml_text, const std::string &file) {
    toml::table root;
    try {
        root = toml::parse(toml_text, file);
    } catch (const toml::parse_error &err) {
        const auto &b = err.source().begin;
        throw PathError(file, static_cast<int>(b.line), "",
                        "TOML syntax error at column " + std::to_string(b.column) + ": " +
                            std::string(err.description()));
    }
    Reader r(file);
    for (auto &&[key, v] : root) {
        const std::string name(key.str());
        if (std::find(kTopKeys.begin(), kTopKeys.end(), name) == kTopKeys.end()) {
            r.fail(line_of(key), name,
                   "unknown key '" + name + "' (allowed: " + join(kTopKeys) + ")");
        }
    }
    if (const toml::node *c = root.get("constants")) {
        r.read_constants(*c);
    }
    PathSpec spec;
    spec.file = file;
    spec.constants = r.constants();
    spec.name = std::filesystem::path(file).stem().string();
    if (const toml::node *v = root.get("name")) {
        spec.name = r.string(*v, "name");
    }
    if (const toml::node *v = root.get("description")) {
        spec.description = r.string(*v, "description");
    }
    if (const toml::node *v = root.get("home")) {
        spec.home = r.vec3(*v, "home");
    }
    if (const toml::node *v = root.get("start")) {
        if (v->is_string()) {
            if (v->as_string()->get() != "home") {
                r.fail(line_of(*v), "start", "must be [x, y, z] or \"home\"");
            }
        } else {
            spec.start = r.vec3(*v, "start");
        }
    }
    if (const toml::node *v = root.get("max_step")) {
        spec.max_step = r.step(*v, "max_step");
    }
    if (const toml::node *v = root.get("slow")) {
        spec.slow = r.positive(*v, "slow");
    }
    if (const toml::node *v = root.get("dt")) {
        spec.dt = r.positive(*v, "dt");
    }
    if (const toml::node *v = root.get("keep_repeats")) {
        spec.keep_repeats = r.boolean(*v, "keep_repeats");
    }
    if (const toml::node *v = root.get("max_points")) {
        // The type first: value<int64_t>() converts a float, undefined past int64's range
        // (max_points = 1e300; found by tests/fuzz).
        if (!v->is_integer() || v->as_integer()->get() < 1) {
            r.fail(line_of(*v), "max_points", "must be a positive integer");
        }
        const int64_t n = v->as_integer()->get();
        if (n > static_cast<int64_t>(kMaxPointsLimit)) {
            r.fail(line_of(*v), "max_points",
                   "must be at most " + std::to_string(kMaxPointsLimit) + ", not " +
                       std::to_string(n) + "; raise the maximum step instead");
        }
        spec.max_points = static_cast<std::size_t>(n);
    }
    if (const toml::node *v = root.get("workspace")) {
        spec.workspace = r.step(*v, "workspace");
    }
    if (const toml::node *v = root.get("limit")) {
        spec.limit = r.boolean(*v, "limit");
    }
    if (const toml::node *v = root.get("scale")) {
        const toml::table *t = v->as_table();
        if (t == nullptr) {
            r.fail(line_of(*v), "scale", "must be a table with factor and reference");
        }
        Scale sc;
        for (auto &&[key, sv] : *t) {
            const std::string name(key.str());
            if (name == "factor") {
                sc.factor = r.positive(sv, "scale.factor");
            } else if (name == "reference") {
                sc.reference = r.number(sv, "scale.reference");
                if (sc.reference < 0.0) {
                    r.fail(line_of(sv), "scale.reference", "must be >= 0");
                }
            } else {
                r.fail(line_of(key), "scale." + name,
                       "unknown key '" + name + "' (allowed: factor, reference)");
            }
        }
        spec.scale = sc;
    }
    if (const toml::node *v = root.get("spherical")) {
        const toml::table *t = v->as_table();
        if (t == nullptr) {
            r.fail(line_of(*v), "spherical",
                   "must be a table (limit, scale, scale_max, unscale: SPHLI, SPHSC, USPSC)");
        }
        Spherical sp;
        for (auto &&[key, sv] : *t) {
            const std::string name(key.str());
            if (name == "limit") {
                sp.limit = r.boolean(sv, "spherical.limit");
            } else if (name == "scale") {
                sp.scale = r.number(sv, "spherical.scale");
                if (!(*sp.scale >= 0.0 && *sp.scale <= 1000.0)) {
                    r.fail(line_of(sv), "spherical.scale", "must be 0 (off) .. 1000");
                }
            } else if (name == "scale_max") {
                sp.scale_max = r.positive(sv, "spherical.scale_max");
            } else if (name == "unscale") {
                sp.unscale = r.positive(sv, "spherical.unscale");
            } else {
                r.fail(line_of(key), "spherical." + name,
                       "unknown key '" + name + "' (allowed: limit, scale, scale_max, unscale)");
            }
        }
        spec.spherical = sp;
    }
    if (const toml::node *v = root.get("segment")) {
        const toml::array *a = v->as_array();
        if (a == nullptr || (!a->empty() && !a->is_array_of_tables())) {
            r.fail(line_of(*v), "segment",
                   "must be an array of tables: write each segment as [[segment]]");
        }
        for (std::size_t i = 0; i < a->size(); ++i) {
            spec.segments.push_back(read_segment(r, *a->get(i), i));
        }
    }
    return spec;
}

} // namespace pfr::path
