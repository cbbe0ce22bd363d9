// Robot files: TOML (toml++) to Robot, every key checked, messages naming the file, line and key.
// SPDX-License-Identifier: MIT
#include "pfr/robot/robot.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace pfr::robot {
namespace {

std::string where(const std::string &file, int line, const std::string &key) {
    std::string s = file;
    if (line > 0) {
        s += ":" + std::to_string(line);
    }
    return s + ": " + key;
}

std::string num(double v) {
    std::ostringstream o;
    o.precision(10);
    o << v;
    return o.str();
}

// Reads one file's table. Keys set by --set are reported as "--set KEY" (their line is not in
// the file); every key read is remembered so that unknown keys can be named.
class Reader {
  public:
    Reader(std::string file, const toml::table &root, std::set<std::string> overridden)
        : file_(std::move(file)), root_(root), overridden_(std::move(overridden)) {}

    [[noreturn]] void fail(const std::string &key, const toml::node *n,
                           const std::string &msg) const {
        if (overridden_.count(key) != 0) {
            throw RobotError("--set", 0, key, msg);
        }
        const int line = n != nullptr ? static_cast<int>(n->source().begin.line) : 0;
        throw RobotError(file_, line, key, msg);
    }

    const toml::node *find(const std::string &key) {
        seen_.insert(key);
        return root_.at_path(key).node();
    }
    const toml::node &need(const std::string &key) {
        const toml::node *n = find(key);
        if (n == nullptr) {
            fail(key, nullptr, "missing (every robot file sets it; see robots/*.toml)");
        }
        return *n;
    }

    double number(const std::string &key, const toml::node &n) const {
        if (!(n.is_integer() || n.is_floating_point())) {
            fail(key, &n, "must be a number");
        }
        const double v = n.value<double>().value_or(NAN);
        if (!std::isfinite(v)) {
            fail(key, &n, "must be finite, not " + num(v));
        }
        return v;
    }
    double number(const std::string &key, double lo, double hi, bool lo_open = false) {
        const toml::node &n = need(key);
        const double v = number(key, n);
        if (v > hi || v < lo || (lo_open && v == lo)) {
            fail(key, &n,
                 "must be in " + std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) +
                     "], not " + num(v));
        }
        return v;
    }
    // One number for every joint, or [j1, j2, j3]; each in range.
    Vec3d vec3(const std::string &key, double lo, double hi, bool lo_open = false) {
        const toml::node &n = need(key);
        Vec3d v{};
        if (const toml::array *a = n.as_array()) {
            if (a->size() != 3) {
                fail(key, &n, "must be a number or an array of 3 numbers [j1, j2, j3]");
            }
            for (size_t i = 0; i < 3; i++) {
                v[i] = number(key, *a->get(i));
            }
        } else {
            v.fill(number(key, n));
        }
        for (size_t i = 0; i < 3; i++) {
            if (v[i] > hi || v[i] < lo || (lo_open && v[i] == lo)) {
                fail(key, &n,
                     "joint " + std::to_string(i + 1) + " must be in " + (lo_open ? "(" : "[") +
                         num(lo) + ", " + num(hi) + "], not " + num(v[i]));
            }
        }
        return v;
    }
    bool boolean(const std::string &key) {
        const toml::node &n = need(key);
        if (!n.is_boolean()) {
            fail(key, &n, "must be true or false");
        }
        return n.value<bool>().value_or(false);
    }
    std::string word(const std::string &key, const std::vector<std::string> &allowed) {
        const toml::node &n = need(key);
        const std::string s = n.is_string() ? n.as_string()->get() : std::string();
        if (!n.is_string() || std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
            std::string list;
            for (const auto &a : allowed) {
                list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
            }
            fail(key, &n, "must be one of " + list);
        }
        return s;
    }
    std::string text(const std::string &key) {
        const toml::node &n = need(key);
        if (!n.is_string()) {
            fail(key, &n, "must be a string");
        }
        return n.as_string()->get();
    }

    // Every key of the file must have been read: a misspelt key is an error, not ignored.
    void check_unknown() const { walk(root_, ""); }

  private:
    void walk(const toml::table &t, const std::string &prefix) const {
        for (const auto &[k, v] : t) {
            const std::string key = prefix + std::string(k.str());
            if (const toml::table *sub = v.as_table()) {
                walk(*sub, key + ".");
            } else if (seen_.count(key) == 0) {
                fail(key, &v, "unknown key (the " + std::string(root_kind()) + " robot has none)");
            }
        }
    }
    const char *root_kind() const {
        const toml::node *n = root_.get("kinematics");
        return n != nullptr && n->is_string() ? n->as_string()->get().c_str() : "?";
    }

    std::string file_;
    const toml::table &root_;
    std::set<std::string> overridden_;
    std::set<std::string> seen_;
};

// KEY=VALUE into the table: VALUE is parsed as a TOML value, else taken as a bare string.
std::string apply_set(toml::table &root, const std::string &set) {
    const size_t eq = set.find('=');
    if (eq == std::string::npos || eq == 0) {
        throw RobotError("--set", 0, set, "must be KEY=VALUE (e.g. servo.k1=0.5)");
    }
    const std::string key = set.substr(0, eq);
    const std::string value = set.substr(eq + 1);
    if (key.size() > 200 || value.size() > 1000) {
        throw RobotError("--set", 0, key.substr(0, 200), "too long");
    }
    std::vector<std::string> parts;
    std::stringstream ks(key);
    for (std::string p; std::getline(ks, p, '.');) {
        const bool ok = !p.empty() && std::all_of(p.begin(), p.end(), [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
        });
        if (!ok) {
            throw RobotError("--set", 0, key, "KEY must be dotted names, e.g. servo.k1");
        }
        parts.push_back(p);
    }
    toml::table *t = &root;
    for (size_t i = 0; i + 1 < parts.size(); i++) {
        toml::node *n = t->get(parts[i]);
        if (n == nullptr || !n->is_table()) {
            throw RobotError("--set", 0, key,
                             "no table [" + parts[i] + "] in the robot file to set a key in");
        }
        t = n->as_table();
    }
    try {
        const toml::table v = toml::parse("v = " + value);
        if (const toml::node *n = v.get("v"); n != nullptr) {
            if (n->is_table()) {
                throw RobotError("--set", 0, key, "VALUE must be a number, array or string");
            }
            t->insert_or_assign(parts.back(), *n);
            return key;
        }
    } catch (const toml::parse_error &) {
        // not a TOML value: a bare word, taken as a string (arm.dynamics=lagrange)
    }
    t->insert_or_assign(parts.back(), value);
    return key;
}

} // namespace

RobotError::RobotError(std::string file, int line, std::string key, const std::string &message)
    : std::runtime_error(where(file, line, key) + ": " + message), file_(std::move(file)),
      line_(line), key_(std::move(key)) {}

std::string robots_dir() {
    if (const char *d = std::getenv("PFR_ROBOTS_DIR"); d != nullptr && *d != '\0') {
        return d;
    }
    return PFR_ROBOTS_DIR;
}

std::string resolve(const std::string &name_or_file) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(name_or_file, ec)) {
        return name_or_file;
    }
    return robots_dir() + "/" + name_or_file + ".toml";
}

std::vector<std::string> list_shipped() {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto &e : std::filesystem::directory_iterator(robots_dir(), ec)) {
        if (e.path().extension() == ".toml") {
            names.push_back(e.path().stem().string());
        }
    }
    std::sort(names.begin(), names.end());
    return names;
}

Robot load(const std::string &name_or_file, const std::vector<std::string> &sets) {
    const std::string file = resolve(name_or_file);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) {
        std::string known;
        for (const auto &n : list_shipped()) {
            known += (known.empty() ? "" : ", ") + n;
        }
        throw RobotError(name_or_file, 0, "--robot",
                         "no such robot file or shipped robot (shipped: " + known + ")");
    }
    if (std::filesystem::file_size(file, ec) > (1u << 20)) {
        throw RobotError(file, 0, "--robot", "larger than 1 MiB: not a robot file");
    }
    std::ifstream in(file, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    if (!in.good() && !in.eof()) {
        throw RobotError(file, 0, "--robot", "cannot be read");
    }
    return parse(ss.str(), file, sets);
}

Robot parse(const std::string &toml_text, const std::string &file,
            const std::vector<std::string> &sets) {
    toml::table root;
    try {
        root = toml::parse(toml_text, file);
    } catch (const toml::parse_error &e) {
        throw RobotError(file, static_cast<int>(e.source().begin.line), "toml",
                         std::string(e.description()));
    }
    Robot rb;
    std::set<std::string> overridden;
    for (const auto &s : sets) {
        overridden.insert(apply_set(root, s));
        rb.overrides.push_back(s);
    }
    Reader r(file, root, overridden);
    rb.file = file;
    rb.source = toml_text;
    rb.name = r.text("name");
    if (r.find("description") != nullptr) {
        rb.description = r.text("description");
    }
    rb.kinematics = r.word("kinematics", {"cartesian", "articulated"});
    const bool artic = rb.kinematics == "articulated";

    Servo &s = rb.servo;
    s.k = r.vec3("servo.k", 0.0, 10.0);
    s.k1 = r.vec3("servo.k1", 0.0, 2.0, true);
    s.k2 = r.vec3("servo.k2", 0.0, 32767.0, true);
    s.km = r.vec3("servo.km", 0.0, 1000.0, true);
    s.vsat = r.vec3("servo.vsat", 0.0, 200.0, true);
    s.tick_s = r.number("servo.tick", 1e-6, 1e-3);
    const double div = r.number("servo.sample_divider", 1.0, 10000.0);
    if (div != std::floor(div)) {
        r.fail("servo.sample_divider", r.find("servo.sample_divider"), "must be an integer");
    }
    s.sample_divider = static_cast<int>(div);
    s.valmin_rad = r.number("servo.valmin", 1.0 / 65536.0, 1.0);
    s.tv_s = r.number("servo.tv", 1e-6, 10.0);
    s.interval_s = r.number("servo.interval", 1e-6, 10.0);
    s.pos_limit_rad = r.number("servo.pos_limit", 0.0, 16000.0, true);
    s.km_schedule = r.word("servo.km_schedule", {"fixed", "pose"});
    s.resync = r.word("servo.resync", {"listing", "always"});
    // Optional (robot files before the PTOS profile have none): the defaults of robot.hpp.
    if (r.find("servo.profile") != nullptr) {
        s.profile = r.word("servo.profile", {"thesis", "ptos"});
    }
    if (r.find("servo.alpha") != nullptr) {
        s.alpha = r.vec3("servo.alpha", 1.0 / 64.0, 1.0);
    }
    if (r.find("servo.omega") != nullptr) {
        s.omega = r.vec3("servo.omega", 1.0, 20000.0);
    }
    if (const toml::node *n = r.find("servo.ptos_km"); n != nullptr) {
        if (n->is_string()) {
            r.word("servo.ptos_km", {"stall"});
        } else {
            s.ptos_km = r.vec3("servo.ptos_km", 0.0, 1000.0, true);
        }
    }

    std::array<plant::DcMotorParams, 3> motors{};
    {
        plant::DcMotorParams p;
        p.kt = r.number("motor.kt", 0.0, 1e6);
        p.j = r.number("motor.j", 0.0, 1e6);
        p.bm = r.number("motor.bm", 0.0, 1e6);
        p.kv = r.number("motor.kv", 0.0, 1e6);
        p.l = r.number("motor.l", 0.0, 1.0, true);
        p.r = r.number("motor.r", 0.0, 1e6, true);
        motors.fill(p);
    }
    rb.joint_min = r.vec3("limits.min", -s.pos_limit_rad, s.pos_limit_rad);
    rb.joint_max = r.vec3("limits.max", -s.pos_limit_rad, s.pos_limit_rad);
    if (r.find("limits.rest_pose") != nullptr) {
        rb.rest_pose = r.vec3("limits.rest_pose", -s.pos_limit_rad, s.pos_limit_rad);
    }
    for (size_t j = 0; j < 3; j++) {
        if (!(rb.joint_min[j] < rb.joint_max[j])) {
            r.fail("limits.max", r.find("limits.max"),
                   "joint " + std::to_string(j + 1) + ": max must be above limits.min");
        }
    }

    if (!artic) {
        rb.ro = r.number("kinematics_options.ro", 0.0, 10.0, true);
        plant::CartesianOptions &c = rb.cartesian;
        c.motors = motors;
        c.masses.m1 = r.number("arm.m1", 0.0, 1e6);
        c.masses.m2 = r.number("arm.m2", 0.0, 1e6);
        c.masses.m3 = r.number("arm.m3", 0.0, 1e6);
        c.masses.mm = r.number("arm.mm", 0.0, 1e6);
        c.load = r.number("arm.load", 0.0, 1e6);
        c.gravity_on_z = r.boolean("arm.gravity");
        c.gravity_in_s2 = r.number("arm.g", 0.0, 1e5);
        c.ro = rb.ro;
        rb.dynamics = "cartesian";
        const auto made = plant::CartesianModel::create(c);
        if (made.status != plant::ModelStatus::kOk) {
            r.fail("arm", nullptr, made.message);
        }
    } else {
        kinematics::ConversionOptions &k = rb.conversion;
        k.elbow = r.word("kinematics_options.elbow", {"up", "down"}) == "down"
                      ? kinematics::Elbow::kDown
                      : kinematics::Elbow::kUp;
        k.keep_out = r.number("kinematics_options.keep_out", 0.0, 0.5); // 0: off
        if (k.keep_out >= 0.5) {
            r.fail("kinematics_options.keep_out", r.find("kinematics_options.keep_out"),
                   "must be below 0.5 (the reach sphere's radius)");
        }
        k.car_limit = r.boolean("kinematics_options.car_limit");
        k.car_scale = r.number("kinematics_options.car_scale", 0.0, 1e3);
        k.car_scale_max = r.number("kinematics_options.car_scale_max", 0.0, 1e6, true);
        k.sph_limit = r.boolean("kinematics_options.sph_limit");
        k.sph_scale = r.number("kinematics_options.sph_scale", 0.0, 1e3);
        k.sph_scale_max = r.number("kinematics_options.sph_scale_max", 0.0, 1e6, true);
        k.usp_scale = r.number("kinematics_options.usp_scale", 0.0, 1e3, true);
        plant::ArticulatedOptions &a = rb.articulated;
        a.motors = motors;
        a.m1 = r.number("arm.m1", 0.0, 1e6);
        a.m2 = r.number("arm.m2", 0.0, 1e6);
        a.m3 = r.number("arm.m3", 0.0, 1e6);
        a.d1 = r.number("arm.d1", 0.0, 1e6);
        a.d2 = r.number("arm.d2", 0.0, 1e6);
        a.d3 = r.number("arm.d3", 0.0, 1e6);
        a.load = r.number("arm.load", 0.0, 1e6);
        a.gravity_in_s2 = r.number("arm.g", 0.0, 1e5);
        a.gravity = r.boolean("arm.gravity");
        a.dynamics = *plant::parse_dynamics(r.word("arm.dynamics", {"listing", "lagrange"}));
        const Vec3d off = r.vec3("arm.cp_offset", -100.0, 100.0);
        a.cp_offset = Eigen::Vector3d(off[0], off[1], off[2]);
        rb.dynamics = plant::to_string(a.dynamics);
        const auto made = plant::ArticulatedModel::create(a);
        if (made.status != plant::ModelStatus::kOk) {
            r.fail("arm", nullptr, made.message);
        }
    }
    r.check_unknown();
    return rb;
}

std::unique_ptr<kinematics::Kinematics> Robot::make_kinematics() const {
    if (kinematics == "articulated") {
        return std::make_unique<kinematics::ArticulatedKinematics>(conversion);
    }
    return std::make_unique<kinematics::CartesianKinematics>(ro);
}

Vec3d Robot::stall_km() const {
    const Eigen::Vector3d km =
        make_arm()->stall_km(Eigen::Vector3d(rest_pose[0], rest_pose[1], rest_pose[2]));
    return {km[0], km[1], km[2]};
}

Vec3d Robot::model_km() const {
    if (servo.profile != "ptos") {
        return servo.km;
    }
    Vec3d km = servo.ptos_km ? *servo.ptos_km : stall_km();
    for (double &k : km) { // the firmware's range (0, 1000]
        k = std::min(std::max(k, 1.0 / 65536.0), 1000.0);
    }
    return km;
}

std::unique_ptr<plant::Arm> Robot::make_arm() const {
    if (kinematics == "articulated") {
        // The dynamics' q3 follows the elbow the kinematics commands (articulated.hpp).
        plant::ArticulatedOptions o = articulated;
        o.cp3_sign = conversion.elbow == kinematics::Elbow::kDown ? -1.0 : 1.0;
        return std::make_unique<plant::ArticulatedArm>(plant::ArticulatedModel(o));
    }
    return std::make_unique<plant::CartesianArm>(plant::CartesianModel(cartesian));
}

} // namespace pfr::robot
