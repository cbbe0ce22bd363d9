// summary.json and trace.csv.
// SPDX-License-Identifier: MIT
#include "pfr/run/outputs.hpp"

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace pfr::run {

std::string hash_hex(uint64_t h) {
    char b[24];
    std::snprintf(b, sizeof(b), "0x%016" PRIx64, h);
    return b;
}

namespace {

// The MCU's counters from its last status, and what one ctl_tick cost on it. A board counts its
// processor clock; under QEMU with -icount shift=N a count is 2^N ns of virtual time per
// instruction seen through that clock, so instructions = counts * (1e9 / counter_hz) / 2^N.
void add_mcu(nlohmann::json &j, const LogContents &log, const RunMeta &meta) {
    if (!log.have_status) {
        return;
    }
    const auto &st = log.last_status;
    nlohmann::json m = {{"ticks", st.ticks},
                        {"watchdog_trips", st.watchdog_trips},
                        {"rx_rejected", st.rx_rejected},
                        {"rx_stale", st.rx_stale},
                        {"link_bad_frames",
                         {{"crc", st.link_bad[0]},
                          {"cobs", st.link_bad[1]},
                          {"too_long", st.link_bad[2]},
                          {"too_short", st.link_bad[3]},
                          {"channel", st.link_bad[4]}}},
                        {"link_rx_lost", st.link_rx_lost}};
    if (st.counter_hz > 0 && st.tick_cycles_n > 0) {
        const double mean =
            static_cast<double>(st.tick_cycles_sum) / static_cast<double>(st.tick_cycles_n);
        m["tick_counts"] = {{"counter_hz", st.counter_hz},
                            {"max", st.tick_cycles_max},
                            {"mean", mean},
                            {"n", st.tick_cycles_n}};
        const int shift = meta.bridge.is_object() ? meta.bridge.value("icount_shift", -1) : -1;
        double scale = 1.0;
        std::string counted_as = "processor cycles (the board's SysTick)";
        if (shift >= 0) {
            scale = 1e9 / static_cast<double>(st.counter_hz) / std::ldexp(1.0, shift);
            counted_as = "guest instructions (QEMU -icount shift=" + std::to_string(shift) +
                         "); a Cortex-M3 takes more cycles than instructions (README: PIL)";
        }
        // The LM3S6965 at its 50 MHz maximum: the share of one control tick the tick takes.
        const double budget = 50e6 * log.trace.tick_s;
        const double max = static_cast<double>(st.tick_cycles_max) * scale;
        j["mcu_cycles_per_tick"] = {
            {"mean", mean * scale},
            {"max", max},
            {"counted_as", counted_as},
            {"tick_s", log.trace.tick_s},
            {"fraction_of_tick_at_50mhz_max", budget > 0 ? max / budget : 0.0},
            {"fraction_of_tick_at_50mhz_mean", budget > 0 ? mean * scale / budget : 0.0}};
    }
    j["mcu"] = m;
}

} // namespace

nlohmann::json read_bridge_stats(const std::string &path) {
    std::ifstream f(path);
    if (!f) {
        return nullptr;
    }
    auto j = nlohmann::json::parse(f, nullptr, false);
    return j.is_object() ? j : nlohmann::json(nullptr);
}

nlohmann::json make_summary(const LogContents &log, const RunMeta &meta) {
    const auto &tr = log.trace;
    std::array<double, 3> peak{0, 0, 0};
    std::array<double, 3> peak_q{0, 0, 0};
    std::array<double, 3> peak_model{0, 0, 0};
    std::array<double, 3> max_step{0, 0, 0};
    for (size_t i = 1; i < tr.waypoints_q.size(); i++) {
        for (size_t j = 0; j < 3; j++) {
            max_step[j] =
                std::max(max_step[j], std::fabs(tr.waypoints_q[i][j] - tr.waypoints_q[i - 1][j]));
        }
    }
    for (const auto &a : tr.advances) {
        for (size_t j = 0; j < 3; j++) {
            peak[j] = std::max(peak[j], std::fabs(a.waypoint_in[j] - a.tip_in[j]));
            peak_q[j] = std::max(peak_q[j], std::fabs(a.waypoint_q[j] - a.joint_q[j]));
            peak_model[j] = std::max(peak_model[j], std::fabs(a.waypoint_q[j] - a.model_q[j]));
        }
    }
    bool in_order = log.done_order.size() == tr.waypoints_in.size();
    for (size_t i = 0; in_order && i < log.done_order.size(); i++) {
        in_order = log.done_order[i] == i;
    }
    double completion = -1.0;
    if (!tr.advances.empty() && in_order) {
        completion = tr.advances.back().t;
    }
    const double sim_s = static_cast<double>(log.ticks) * tr.tick_s;
    nlohmann::json j;
    j["mode"] = meta.mode;
    j["path"] = log.info.path;
    j["robot"] = log.info.robot;
    const auto cfg = nlohmann::json::parse(log.info.options_json, nullptr, false);
    j["dynamics"] = cfg.is_object() ? cfg.value("dynamics", std::string("?")) : "?";
    j["points"] = tr.waypoints_in.size();
    j["ticks"] = log.ticks;
    j["outcome"] = meta.outcome;
    if (!meta.message.empty()) {
        j["message"] = meta.message;
    }
    j["completion_time_s"] = completion;
    j["simulated_time_s"] = sim_s;
    j["peak_path_error_in"] = peak;     // tip space: direct conversion vs simulated, at advances
    j["peak_joint_error_rad"] = peak_q; // waypoint - motor angle at advances
    // The thesis' Path Error (Ch. VII.D, CERR): waypoint - the computer model at advances.
    j["peak_joint_error_model_rad"] = peak_model;
    // The largest step between consecutive joint waypoints (not counting the move from the start).
    j["max_joint_step_rad"] = max_step;
    j["every_waypoint_once_in_order"] = in_order;
    j["waypoints_done"] = log.done_order.size();
    j["wall_time_s"] = meta.wall_time_s;
    j["real_time_factor"] = meta.wall_time_s > 0 ? sim_s / meta.wall_time_s : 0.0;
    j["command_hash"] = hash_hex(log.command_hash);
    if (meta.plant_hash != 0 && meta.plant_hash != log.command_hash) {
        j["plant_command_hash"] = hash_hex(meta.plant_hash); // should never differ
    }
    j["final_state"] = log.final_state;
    add_mcu(j, log, meta);
    if (!meta.bridge.is_null()) {
        j["bridge"] = meta.bridge;
    }
    j["log_events"] = log.events;
    j["config"] = cfg;
    return j;
}

void prepare_output_dir(const std::string &dir, const std::string &option) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (!std::filesystem::is_directory(dir)) {
        throw std::invalid_argument(option + ": cannot create directory " + dir +
                                    (ec ? ": " + ec.message() : std::string()));
    }
    // Permissions alone do not tell (root, read-only mounts, /proc): try a file.
    const std::string probe = dir + "/.pfr-write-test." + std::to_string(getpid());
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0) {
        throw std::invalid_argument(option + ": cannot write in " + dir + ": " +
                                    std::strerror(errno));
    }
    ::close(fd);
    std::remove(probe.c_str());
}

void write_file_atomic(const std::string &path, const std::string &text) {
    const std::string part = path + ".part";
    {
        std::ofstream f(part, std::ios::binary | std::ios::trunc);
        f << text;
        f.flush();
        if (!f) {
            std::remove(part.c_str());
            throw std::runtime_error(path + ": cannot write");
        }
    }
    if (std::rename(part.c_str(), path.c_str()) != 0) {
        std::remove(part.c_str());
        throw std::runtime_error(path + ": cannot rename into place");
    }
}

void write_trace_csv(const std::string &path, const Trace &trace) {
    const std::string part = path + ".part";
    FILE *f = std::fopen(part.c_str(), "wb");
    if (f == nullptr) {
        throw std::runtime_error(path + ": cannot write");
    }
    std::fprintf(f, "tick,t_s,ref_x_in,ref_y_in,ref_z_in,model_x_in,model_y_in,model_z_in,"
                    "tip_x_in,tip_y_in,tip_z_in,vel_x_in_s,vel_y_in_s,vel_z_in_s,"
                    "volt_x,volt_y,volt_z,current_x_a,current_y_a,current_z_a,waypoint,"
                    "ref_q1_rad,ref_q2_rad,ref_q3_rad,model_q1_rad,model_q2_rad,model_q3_rad,"
                    "q1_rad,q2_rad,q3_rad\n");
    for (const auto &s : trace.samples) {
        std::fprintf(f,
                     "%" PRIu64 ",%.6f,%.7f,%.7f,%.7f,%.7f,%.7f,%.7f,%.7f,%.7f,%.7f,%.5f,%.5f,"
                     "%.5f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%ld,%.7f,%.7f,%.7f,%.7f,%.7f,%.7f,%.7f,"
                     "%.7f,%.7f\n",
                     s.tick, s.t, s.ref_in[0], s.ref_in[1], s.ref_in[2], s.model_in[0],
                     s.model_in[1], s.model_in[2], s.tip_in[0], s.tip_in[1], s.tip_in[2],
                     s.tip_vel_in_s[0], s.tip_vel_in_s[1], s.tip_vel_in_s[2], s.volt[0], s.volt[1],
                     s.volt[2], s.current_a[0], s.current_a[1], s.current_a[2],
                     s.wp_index == UINT32_MAX ? -1L : static_cast<long>(s.wp_index), s.ref_q[0],
                     s.ref_q[1], s.ref_q[2], s.model_q[0], s.model_q[1], s.model_q[2], s.joint_q[0],
                     s.joint_q[1], s.joint_q[2]);
    }
    const bool ok = std::fflush(f) == 0 && !std::ferror(f);
    std::fclose(f);
    if (!ok || std::rename(part.c_str(), path.c_str()) != 0) {
        std::remove(part.c_str());
        throw std::runtime_error(path + ": write failed");
    }
}

} // namespace pfr::run
