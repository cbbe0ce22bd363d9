// LCM event-log writing (atomic) and reading back into a Trace.
// SPDX-License-Identifier: MIT
#include "pfr/run/eventlog.hpp"

#include "pfr/run/command_hash.hpp"

#include <cstdio>
#include <lcm/eventlog.h>
#include <sys/stat.h>

#include "pfr/common/fixq.hpp"
#include "pfr/run/session.hpp"
#include "pfr/drive_command_t.hpp"
#include "pfr/plant_truth_t.hpp"
#include "pfr_channels.h"

namespace pfr::run {

EventLogWriter::EventLogWriter(std::string path) : path_(std::move(path)) {
    const std::string part = path_ + ".part";
    std::remove(part.c_str());
    log_ = lcm_eventlog_create(part.c_str(), "w");
    if (log_ == nullptr) {
        throw std::runtime_error(part + ": cannot create the run log");
    }
}

EventLogWriter::~EventLogWriter() {
    // Not closed: the run ended early (an exception, a failed write). Keep the .part file, which
    // says the log is incomplete, and do not rename it to the name of a finished log.
    if (log_ != nullptr) {
        lcm_eventlog_destroy(static_cast<lcm_eventlog_t *>(log_));
        log_ = nullptr;
    }
}

void EventLogWriter::write(const std::string &channel, const std::vector<uint8_t> &bytes,
                           int64_t utime) {
    if (log_ == nullptr) {
        throw std::runtime_error(path_ + ": write after close");
    }
    lcm_eventlog_event_t ev{};
    ev.eventnum = static_cast<int64_t>(events_);
    ev.timestamp = utime;
    ev.channellen = static_cast<int32_t>(channel.size());
    ev.datalen = static_cast<int32_t>(bytes.size());
    ev.channel = const_cast<char *>(channel.c_str());
    ev.data = const_cast<uint8_t *>(bytes.data());
    if (lcm_eventlog_write_event(static_cast<lcm_eventlog_t *>(log_), &ev) != 0) {
        throw std::runtime_error(path_ + ".part: write failed (disk full?)");
    }
    events_++;
}

void EventLogWriter::close() {
    if (log_ == nullptr) {
        return;
    }
    lcm_eventlog_destroy(static_cast<lcm_eventlog_t *>(log_));
    log_ = nullptr;
    const std::string part = path_ + ".part";
    if (std::rename(part.c_str(), path_.c_str()) != 0) {
        throw std::runtime_error(path_ + ": cannot rename " + part + " into place");
    }
}

const char *mcu_state_name(int s) {
    switch (s) {
    case pfr::drive_command_t::STATE_IDLE:
        return "idle";
    case pfr::drive_command_t::STATE_RUNNING:
        return "running";
    case pfr::drive_command_t::STATE_DONE:
        return "done";
    case pfr::drive_command_t::STATE_FAULT:
        return "fault";
    }
    return "?";
}

LogContents read_log(const std::string &path) {
    struct stat st {};
    if (stat(path.c_str(), &st) != 0) {
        throw LogError(path + ": no such file");
    }
    if (st.st_size == 0) {
        throw LogError(path + ": empty file, not an LCM log");
    }
    lcm_eventlog_t *log = lcm_eventlog_create(path.c_str(), "r");
    if (log == nullptr) {
        throw LogError(path + ": cannot open");
    }
    LogContents out;
    bool have_info = false;
    int64_t next_tick = 0;
    uint64_t hash = kCommandHashInit;
    std::unique_ptr<kinematics::Kinematics> kin;
    long good_end = 0;              // file offset just after the last complete event
    pfr::drive_command_t pending{}; // the command for next_tick, waiting for its truth
    bool have_pending = false;
    for (;;) {
        lcm_eventlog_event_t *ev = lcm_eventlog_read_next_event(log);
        if (ev == nullptr) {
            break;
        }
        good_end = std::ftell(log->f);
        out.events++;
        const std::string ch(ev->channel, static_cast<size_t>(ev->channellen));
        const auto *data = ev->data;
        const int len = ev->datalen;
        if (ch == PFR_CH_RUN_INFO) {
            if (out.info.decode(data, 0, len) < 0) {
                lcm_eventlog_free_event(ev);
                lcm_eventlog_destroy(log);
                throw LogError(path + ": event " + std::to_string(out.events) +
                               ": PFR_RUN_INFO does not decode");
            }
            have_info = true;
            try {
                const auto opts = nlohmann::json::parse(out.info.options_json);
                kin = kinematics_from_json(opts.at("kinematics"));
            } catch (const std::exception &e) {
                lcm_eventlog_free_event(ev);
                lcm_eventlog_destroy(log);
                throw LogError(path + ": PFR_RUN_INFO: no usable kinematics in options_json (" +
                               e.what() + ")");
            }
            out.trace.name = out.info.path;
            out.trace.tick_s = out.info.tick_s;
            out.trace.robot = out.info.robot;
            out.trace.joint_space_figures = !kin->joints_are_tip_axes();
            out.trace.waypoints_in.clear();
            out.trace.waypoints_q.clear();
            out.trace.path_in.clear();
            for (size_t i = 0; i < out.info.waypoints_in.size(); i++) {
                const auto &w = out.info.waypoints_in[i];
                const auto &q = out.info.waypoints_q[i];
                const auto &p = out.info.path_in[i];
                out.trace.waypoints_in.push_back({w[0], w[1], w[2]});
                out.trace.waypoints_q.push_back({q[0], q[1], q[2]});
                out.trace.path_in.push_back({p[0], p[1], p[2]});
            }
            // The start's direct conversion, as the run made it (scaling needs the whole path).
            try {
                const auto start = nlohmann::json::parse(out.info.options_json)
                                       .at("start_in")
                                       .get<std::array<double, 3>>();
                std::vector<kinematics::Vec3> tip;
                for (const Vec3 &p : out.trace.path_in) {
                    tip.emplace_back(p[0], p[1], p[2]);
                }
                const auto jp = kin->to_joints(kinematics::Vec3(start[0], start[1], start[2]), tip);
                out.trace.start_in = {jp.start_tip[0], jp.start_tip[1], jp.start_tip[2]};
            } catch (const std::exception &) {
                // No start in the log: the desired path is waypoints_in alone.
            }
        } else if (ch == PFR_CH_STATUS) {
            pfr::mcu_status_t ms{};
            // The latest of this run: the MCU counts up, a re-ordered older one is not news.
            if (ms.decode(data, 0, len) >= 0 && have_info && ms.run_id == out.info.run_id &&
                (!out.have_status || ms.ticks >= out.last_status.ticks)) {
                out.last_status = ms;
                out.have_status = true;
            }
        } else if (ch == PFR_CH_COMMAND) {
            pfr::drive_command_t cmd{};
            // A tick before next_tick: re-sent or stale (the plant applied the first one only).
            // A later one: a recording of the bus that lost messages skips ahead (gap_ticks).
            if (cmd.decode(data, 0, len) < 0 || cmd.tick < next_tick || !have_info ||
                cmd.run_id != out.info.run_id || (have_pending && cmd.tick <= pending.tick)) {
                lcm_eventlog_free_event(ev);
                continue;
            }
            // Applied when its tick's truth comes: in the plant's log the next event; in an
            // lcm-logger recording of the bus, after whatever else was published meanwhile.
            pending = cmd;
            have_pending = true;
        } else if (ch == PFR_CH_TRUTH) {
            pfr::plant_truth_t t{};
            if (!have_pending || t.decode(data, 0, len) < 0 || t.tick != pending.tick) {
                lcm_eventlog_free_event(ev);
                continue;
            }
            const pfr::drive_command_t &c = pending;
            have_pending = false;
            out.gap_ticks += static_cast<uint64_t>(c.tick - next_tick);
            next_tick = c.tick;
            hash = command_hash_add(hash, c.volt);
            TraceSample s;
            s.tick = static_cast<uint64_t>(c.tick);
            s.t = t.t;
            for (size_t j = 0; j < 3; j++) {
                s.ref_q[j] = fixq::to_double(c.ref[j]);
                s.model_q[j] = fixq::to_double(c.model_pos[j]);
                s.joint_q[j] = t.joint_pos[j];
                s.joint_vel[j] = t.joint_vel[j];
                s.tip_in[j] = t.tip_pos[j];
                s.tip_vel_in_s[j] = t.tip_vel[j];
                s.volt[j] = t.volt[j];
                s.current_a[j] = t.current[j];
            }
            const auto tip_of = [&kin](const Vec3 &q) {
                const Eigen::Vector3d v = kin->to_tip(Eigen::Vector3d(q[0], q[1], q[2]));
                return Vec3{v[0], v[1], v[2]};
            };
            s.ref_in = tip_of(s.ref_q);
            s.model_in = tip_of(s.model_q);
            s.wp_index = c.wp_index < 0 ? UINT32_MAX : static_cast<uint32_t>(c.wp_index);
            out.trace.samples.push_back(s);
            for (int32_t i = 0; i < c.done_count; i++) {
                const auto idx = static_cast<uint32_t>(c.done_first + i);
                out.done_order.push_back(idx);
                Advance a;
                a.index = idx;
                a.tick = s.tick;
                a.t = s.t;
                if (idx < out.trace.waypoints_in.size()) {
                    a.waypoint_in = out.trace.waypoints_in[idx];
                    a.waypoint_q = out.trace.waypoints_q[idx];
                }
                a.tip_in = s.tip_in;
                a.joint_q = s.joint_q;
                a.model_q = s.model_q;
                out.trace.advances.push_back(a);
            }
            out.final_state = mcu_state_name(c.state);
            next_tick++;
        }
        if (ev != nullptr) {
            lcm_eventlog_free_event(ev);
        }
    }
    // lcm_eventlog_read_next_event returns NULL at the end and on a cut-off event alike: a log
    // that stops short of its size was truncated (a run killed mid-write, a partial copy).
    const long pos = good_end;
    lcm_eventlog_destroy(log);
    const bool part =
        path.size() > 5 && path.compare(path.size() - 5, 5, ".part") == 0; // still being written
    out.complete = !part;
    if (!part && out.events > 0 && pos >= 0 && pos < static_cast<long>(st.st_size)) {
        throw LogError(path + ": truncated: the event after byte " + std::to_string(pos) + " of " +
                       std::to_string(st.st_size) + " is incomplete");
    }
    if (out.events == 0) {
        throw LogError(path + ": no events (not an LCM log, or truncated at the start)");
    }
    if (!have_info) {
        throw LogError(path + ": no PFR_RUN_INFO event: not a pfr run log");
    }
    out.ticks = static_cast<uint64_t>(next_tick);
    out.command_hash = hash;
    return out;
}

} // namespace pfr::run
