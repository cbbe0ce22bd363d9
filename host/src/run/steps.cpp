// Step responses and the Table 4.2 sweep.
// SPDX-License-Identifier: MIT
#include "pfr/run/steps.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "pfr/common/fixq.hpp"
#include "pfr/plant/time_optimal.hpp"
#include "pfr/report/figures.hpp"
#include "pfr/report/plot.hpp"
#include "pfr/report/render.hpp"
#include "pfr/run/sil.hpp"

namespace pfr::run {

namespace {
// Completion (the first tick with |E| < VALMIN on joint `a` once the reference is the step's end:
// with RAMP, E is only the ramp increment while it ramps, and the sequencer too waits for the end),
// overshoot and errors of a one-waypoint session, in the units of `value(sample)`.
template <typename Value>
StepResult measure_step(Session &s, size_t a, double target, const RunOptions &opt, double scale,
                        Value value) {
    StepResult r;
    const q16_t valmin = fixq::from_double(opt.valmin_rad);
    struct Tick {
        int64_t tick;
        int32_t err;
        int32_t ref;
    };
    std::vector<Tick> ticks;
    const auto res = run_sil(s, [&](const pfr::drive_command_t &cmd) {
        ticks.push_back({cmd.tick, cmd.err[a], cmd.ref[a]});
    });
    if (!ticks.empty()) {
        const int32_t end_ref = ticks.back().ref;
        for (const auto &t : ticks) {
            if (t.ref == end_ref && std::abs(t.err) < valmin) {
                r.time_s = static_cast<double>(t.tick) * opt.tick_s;
                break;
            }
        }
    }
    const auto &smp = s.trace().samples;
    const double dir = smp.empty() || target >= value(smp.front()) ? 1.0 : -1.0;
    for (const auto &x : smp) {
        r.overshoot_in = std::max(r.overshoot_in, (value(x) - target) * dir);
        r.max_error_in = std::max(r.max_error_in, std::fabs(target - value(x)));
    }
    if (!smp.empty()) {
        r.final_error_in = target - value(smp.back());
    }
    // Settled: inside VALMIN (in the units of value: motor rad times `scale`) from a sample on.
    const double band = opt.valmin_rad * scale;
    for (size_t i = smp.size(); i-- > 0;) {
        if (!(std::fabs(target - value(smp[i])) < band)) {
            if (i + 1 < smp.size()) {
                r.settle_s = smp[i + 1].t;
            }
            break;
        }
        if (i == 0) {
            r.settle_s = smp[0].t;
        }
    }
    r.completed = res.outcome == Outcome::kDone;
    r.message = res.message;
    return r;
}
} // namespace

namespace {
RunSpec step_spec(int axis, double size_in, const RunOptions &opt, double settle_s) {
    if (axis < 0 || axis > 2) {
        throw std::invalid_argument("--axis: must be x, y or z");
    }
    if (!std::isfinite(size_in) || size_in == 0.0 || std::fabs(size_in) > 20.0) {
        throw std::invalid_argument("--size: must be non-zero and within +-20 inches");
    }
    RunSpec spec;
    spec.name = "step";
    Vec3 target{0, 0, 0};
    target[static_cast<size_t>(axis)] = size_in;
    spec.waypoints_in = {target};
    spec.options = opt;
    spec.options.settle_s = settle_s;
    return spec;
}
} // namespace

StepResult run_step(int axis, double size_in, const RunOptions &opt, double settle_s) {
    Session s(step_spec(axis, size_in, opt, settle_s));
    const auto a = static_cast<size_t>(axis);
    StepResult r =
        measure_step(s, a, size_in, opt, opt.ro, [a](const TraceSample &x) { return x.tip_in[a]; });
    r.axis = axis;
    r.size_in = size_in;
    // The plant run_step simulates: the default cartesian model (Table 3.1, the listing's masses).
    const plant::TimeOptimalMove m =
        plant::time_optimal_move(plant::CartesianModel(), axis, opt.vsat[a], size_in / opt.ro);
    r.bound_s = m.ok ? m.time_s : NAN;
    return r;
}

StepResult run_joint_step(const std::shared_ptr<const robot::Robot> &rb, int joint, double size_rad,
                          const Vec3 &pose, const RunOptions &opt, double settle_s) {
    if (joint < 0 || joint > 2) {
        throw std::invalid_argument("--joint: must be 1, 2 or 3");
    }
    if (!std::isfinite(size_rad) || size_rad == 0.0) {
        throw std::invalid_argument("--size: must be a non-zero number of radians");
    }
    const auto j = static_cast<size_t>(joint);
    for (size_t k = 0; k < 3; k++) {
        if (!(pose[k] >= rb->joint_min[k] && pose[k] <= rb->joint_max[k])) {
            char m[200];
            std::snprintf(m, sizeof m,
                          "--pose: joint %zu = %.6g rad is outside the %s robot's joint limits "
                          "[%.6g, %.6g]",
                          k + 1, pose[k], rb->name.c_str(), rb->joint_min[k], rb->joint_max[k]);
            throw std::invalid_argument(m);
        }
    }
    Vec3 target = pose;
    target[j] += size_rad;
    if (!(target[j] >= rb->joint_min[j] && target[j] <= rb->joint_max[j])) {
        char m[200];
        std::snprintf(m, sizeof m,
                      "--size: the target joint %zu = %.6g rad is outside the joint limits "
                      "[%.6g, %.6g]",
                      j + 1, target[j], rb->joint_min[j], rb->joint_max[j]);
        throw std::invalid_argument(m);
    }
    RunSpec spec;
    spec.name = "joint-step";
    spec.robot = rb;
    spec.options = opt;
    spec.options.settle_s = settle_s;
    const auto kin = rb->make_kinematics();
    kinematics::JointPath jp;
    jp.start_q = kinematics::Vec3(pose[0], pose[1], pose[2]);
    jp.q = {kinematics::Vec3(target[0], target[1], target[2])};
    jp.start_tip = kin->to_tip(jp.start_q);
    jp.tip = {kin->to_tip(jp.q[0])};
    jp.max_joint_step = (jp.q[0] - jp.start_q).cwiseAbs();
    spec.joints = jp;
    spec.waypoints_in = {{jp.tip[0][0], jp.tip[0][1], jp.tip[0][2]}};
    spec.options.start_in = {jp.start_tip[0], jp.start_tip[1], jp.start_tip[2]};
    Session s(spec);
    StepResult r =
        measure_step(s, j, target[j], opt, 1.0, [j](const TraceSample &x) { return x.joint_q[j]; });
    r.axis = joint;
    r.size_in = size_rad;
    return r;
}

void write_step_profiles_figure(int axis, double size_in, const RunOptions &thesis,
                                const RunOptions &ptos, const std::string &png_path) {
    namespace rp = pfr::report;
    const auto a = static_cast<size_t>(axis);
    const double d = size_in / thesis.ro; // motor rad
    const double sg = d < 0 ? -1.0 : 1.0;
    rp::Figure fig(1600, 1000);
    char title[160];
    std::snprintf(title, sizeof title,
                  "%c axis, a %.4g in step (%.4g rad): phase plane of both servo profiles",
                  "XYZ"[a], size_in, d);
    fig.set_title(title);
    rp::Axes &ax = fig.add_axes();
    ax.set_xlabel("motor position (rad)");
    ax.set_ylabel("motor velocity (rad/s)");
    ax.set_legend(rp::LegendLoc::best);
    // Each profile's step as run (the plant's truth) and its curve into the target.
    struct Run {
        const RunOptions *o;
        rp::Color color;
        const char *name;
        double settle_s;
    };
    std::vector<Run> runs = {{&thesis, rp::okabe_ito::vermillion, "thesis", -1.0},
                             {&ptos, rp::okabe_ito::blue, "PTOS", -1.0}};
    for (auto &r : runs) {
        Session s(step_spec(axis, size_in, *r.o, 0.0));
        const auto res = run_sil(s);
        (void)res;
        std::vector<double> x, v;
        for (const auto &smp : s.trace().samples) {
            x.push_back(smp.joint_q[a]);
            v.push_back(smp.joint_vel[a]);
        }
        rp::Style st;
        st.color = r.color;
        st.width = 3.0;
        ax.plot(std::move(x), std::move(v), st, std::string(r.name) + " servo, as run");
        // Its curve: the velocity it commands at distance E from the target (the model's KM),
        // the report's law (ServoCurves) in motor units (ro = 1).
        rp::ServoCurves sc;
        sc.km = r.o->km;
        sc.vsat = r.o->vsat;
        sc.k1 = r.o->k1;
        sc.k = r.o->k;
        sc.ptos = r.o->profile == ServoProfile::kPtos;
        sc.alpha = r.o->alpha;
        sc.omega = r.o->omega;
        sc.ro_in_per_rad = 1.0;
        std::vector<double> cx, cv;
        for (int i = 0; i <= 400; i++) {
            const double e = d * (1.0 - i / 400.0); // signed like the step
            cx.push_back(d - e);
            cv.push_back(sc.tip_velocity(a, e));
        }
        rp::Style cs;
        cs.color = rp::lighten(r.color, 0.35);
        cs.width = 2.0;
        cs.dash = rp::Dash::dashed;
        ax.plot(std::move(cx), std::move(cv), cs, std::string(r.name) + " switching curve");
    }
    // The time-optimal move of the real motor, simulated on the plant with its two switches.
    const plant::CartesianModel model;
    const plant::TimeOptimalMove m = plant::time_optimal_move(model, axis, thesis.vsat[a], d);
    if (m.ok) {
        plant::CartesianState st;
        std::vector<double> x, v;
        const double dt = m.time_s / 2000.0;
        for (int i = 0; i < 2000; i++) {
            const double t = i * dt;
            const double u = (t < m.t1_s || t >= m.t2_s) ? sg : -sg;
            Eigen::Vector3d volts = Eigen::Vector3d::Zero();
            volts[axis] = u * thesis.vsat[a];
            x.push_back(st.theta[axis]);
            v.push_back(st.omega[axis]);
            plant::step(model, st, volts, dt, t, 4);
        }
        x.push_back(st.theta[axis]);
        v.push_back(st.omega[axis]);
        rp::Style bs;
        bs.color = rp::okabe_ito::black;
        bs.width = 2.0;
        bs.dash = rp::Dash::dotted;
        char lab[96];
        std::snprintf(lab, sizeof lab, "time-optimal move, %.3f ms (the bound)", m.time_s * 1e3);
        ax.plot(std::move(x), std::move(v), bs, lab);
    }
    fig.set_note("the plant's motor position and velocity every tick; curves: the velocity each "
                 "profile commands at distance E from the target (its model KM)");
    const auto png = rp::encode_png(fig.render(), 3);
    std::string csv_path = png_path;
    if (csv_path.size() > 4 && csv_path.compare(csv_path.size() - 4, 4, ".png") == 0) {
        csv_path.resize(csv_path.size() - 4);
    }
    rp::write_file_atomic(png_path, png.data(), png.size());
    rp::write_file_atomic(csv_path + ".csv", fig.csv());
}

const std::vector<Table42Row> &table_4_2() {
    static const std::vector<Table42Row> t = {
        {"ROBSIM1", 1.00, {40.5e-3, 30.0e-3, 34.0e-3}},
        {"ROBSIM1", 0.50, {28.0e-3, 20.5e-3, 24.0e-3}},
        {"ROBSIM1", 0.20, {19.0e-3, 14.0e-3, 15.0e-3}},
        {"ROBSIM1", 0.10, {10.2e-3, 8.5e-3, 10.0e-3}},
        {"ROBSIM1", 0.05, {9.0e-3, 6.0e-3, 6.5e-3}},
        {"ROBSIM1", 0.02, {5.0e-3, 3.0e-3, 4.0e-3}},
        {"ROBSIM2", 0.10, {13.0e-3, 9.5e-3, 11.0e-3}},
        {"ROBSIM2", 0.05, {9.0e-3, 7.0e-3, 8.5e-3}},
        {"ROBSIM2", 0.02, {6.0e-3, 4.0e-3, 5.0e-3}},
        {"ROBSIM2", 0.01, {4.0e-3, 3.0e-3, 3.0e-3}},
        {"ROBSIM3", 0.02, {6.0e-3, 4.2e-3, 5.0e-3}},
        {"ROBSIM3", 0.01, {4.2e-3, 3.0e-3, 3.5e-3}},
        {"ROBSIM3", 0.005, {3.0e-3, 2.2e-3, 2.5e-3}},
        {"ROBSIM2N", -0.10, {13.0e-3, 10.0e-3, 10.5e-3}},
        {"ROBSIM2N", -0.05, {9.0e-3, 6.5e-3, 7.5e-3}},
        {"ROBSIM2N", -0.02, {6.0e-3, 4.5e-3, 5.0e-3}},
    };
    return t;
}

RunOptions program_options(const std::string &program) {
    RunOptions o;
    if (program == "ROBSIM1") { // DELT = 0.00005, DELS = 0.00025
        o.tick_s = 50e-6;
        o.sample_divider = 5;
    } else if (program == "ROBSIM2" || program == "ROBSIM2N") { // DELT = 0.00001, DELS = 0.00005
        o.tick_s = 10e-6;
        o.sample_divider = 5;
    } else if (program == "ROBSIM3") { // DELT = 0.0000025, DELS = 0.00001
        o.tick_s = 2.5e-6;
        o.sample_divider = 4;
    } else {
        throw std::invalid_argument("unknown DSL program '" + program + "'");
    }
    return o;
}

std::vector<SweepEntry> sweep_table_4_2(unsigned threads, bool progress) {
    std::vector<SweepEntry> jobs;
    for (const auto &row : table_4_2()) {
        for (int axis = 0; axis < 3; axis++) {
            jobs.push_back({row.program, axis, row.size_in, -1.0, row.thesis_s[axis]});
        }
    }
    if (threads == 0) {
        threads = std::max(1u, std::thread::hardware_concurrency());
    }
    std::atomic<size_t> next{0}, done{0};
    std::mutex err_mu;
    std::string first_error;
    auto worker = [&] {
        for (size_t i; (i = next++) < jobs.size();) {
            auto &j = jobs[i];
            try {
                j.time_s = run_step(j.axis, j.size_in, program_options(j.program)).time_s;
            } catch (const std::exception &e) {
                std::lock_guard<std::mutex> lk(err_mu);
                first_error = e.what();
            }
            const size_t d = ++done;
            if (progress) {
                std::lock_guard<std::mutex> lk(err_mu);
                std::fprintf(stderr, "\rsweep steps: %zu/%zu", d, jobs.size());
                if (d == jobs.size()) {
                    std::fprintf(stderr, "\n");
                }
            }
        }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; t++) {
        pool.emplace_back(worker);
    }
    for (auto &t : pool) {
        t.join();
    }
    if (!first_error.empty()) {
        throw std::runtime_error(first_error);
    }
    return jobs;
}

} // namespace pfr::run
