// LCM event-log writing (atomic) and reading back into a Trace.
// SPDX-License-Identifier: MIT
#include "pfr/run/eventlog.hpp"

#include "pfr/run/command_hash.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <lcm/eventlog.h>
#include <lcm/lcm.h>
#include <sstream>
#include <sys/stat.h>

#include "pfr/common/fixq.hpp"
#include "pfr/run/session.hpp"
#include "pfr/drive_command_t.hpp"
#include "pfr/plant_truth_t.hpp"
#include "pfr/run_end_t.hpp"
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

namespace {

// The LCM event-log framing (liblcm eventlog.c): per event, big-endian, sync word, event number,
// timestamp, channel length, data length, then the channel and the data.
constexpr uint32_t kSyncWord = 0xEDA1DA01u;
constexpr uint64_t kEventHeaderBytes = 4 + 8 + 8 + 4 + 4;
// A channel name as LCM publishes it (lcm.h LCM_MAX_CHANNEL_NAME_LENGTH = 63): a longer one cannot
// come from an LCM bus or from EventLogWriter (pfr's channels are PFR_*, a dozen characters).
constexpr int32_t kMaxChannelBytes = LCM_MAX_CHANNEL_NAME_LENGTH;
// The most waypoints a run can have: the path generator's own cap (path.hpp kMaxPointsLimit).
constexpr int32_t kMaxWaypoints = 10000000;
// Bytes per waypoint in run_info_t: waypoints_in, waypoints_q and path_in, 3 doubles each.
constexpr uint64_t kRunInfoBytesPerWaypoint = 3 * 3 * 8;
// The largest event data: a run_info_t at kMaxWaypoints plus 64 MiB of strings. Every other pfr
// message is a few hundred bytes. An event must also fit in the file, which bounds what is
// allocated for it by the file's size.
constexpr uint64_t kMaxEventDataBytes =
    kRunInfoBytesPerWaypoint * static_cast<uint64_t>(kMaxWaypoints) + (64u << 20);
// Joint arrays in every pfr message are [3].
constexpr int kMaxJoints = 3;

uint64_t be_uint(const uint8_t *p, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; i++) {
        v = (v << 8) | p[i];
    }
    return v;
}

int32_t be_i32(const uint8_t *p) {
    return static_cast<int32_t>(static_cast<uint32_t>(be_uint(p, 4)));
}

std::string hex32(uint32_t v) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%08X", v);
    return buf;
}

std::string num(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

// One event as the file frames it.
struct RawEvent {
    uint64_t index = 0; // position in the file, from 0 (EventLogWriter's event number)
    std::string channel;
    std::vector<uint8_t> data;
};

// Reads the file's events one by one and checks the framing before anything is allocated for
// them: every event starts with the sync word right where the previous one ended, its lengths are
// within the limits above and the event fits in the file. Nothing is skipped in between (liblcm
// would search for the next sync word and silently drop whatever it passes).
class FrameReader {
  public:
    enum class Next { kEvent, kEnd, kCut };

    FrameReader(const std::string &path, uint64_t size) : path_(path), size_(size) {
        f_ = std::fopen(path.c_str(), "rb");
        if (f_ == nullptr) {
            throw LogError(path + ": cannot open");
        }
    }
    ~FrameReader() {
        if (f_ != nullptr) {
            std::fclose(f_);
        }
    }
    FrameReader(const FrameReader &) = delete;
    FrameReader &operator=(const FrameReader &) = delete;

    // The next event into `ev`; kEnd at the end of the file; kCut when the file ends inside an
    // event (cut_ says where). A framing error throws LogError naming the event and field.
    Next next(RawEvent &ev) {
        if (pos_ == size_) {
            return Next::kEnd;
        }
        const uint64_t left = size_ - pos_;
        uint8_t h[kEventHeaderBytes];
        const uint64_t got = read(h, std::min<uint64_t>(left, kEventHeaderBytes));
        if (got >= 4 && static_cast<uint32_t>(be_uint(h, 4)) != kSyncWord) {
            fail("no sync word at byte " + std::to_string(pos_) + " (" +
                 hex32(static_cast<uint32_t>(be_uint(h, 4))) + ", expected " + hex32(kSyncWord) +
                 ")");
        }
        if (got < kEventHeaderBytes) {
            return cut("its header has " + std::to_string(got) + " of " +
                       std::to_string(kEventHeaderBytes) + " bytes");
        }
        const int32_t channel_len = be_i32(h + 20);
        const int32_t data_len = be_i32(h + 24);
        if (channel_len < 1 || channel_len > kMaxChannelBytes) {
            fail("channel length " + std::to_string(channel_len) + " not in [1, " +
                 std::to_string(kMaxChannelBytes) + "]");
        }
        if (data_len < 0 || static_cast<uint64_t>(data_len) > kMaxEventDataBytes) {
            fail("data length " + std::to_string(data_len) + " not in [0, " +
                 std::to_string(kMaxEventDataBytes) + "]");
        }
        const uint64_t body = static_cast<uint64_t>(channel_len) + static_cast<uint64_t>(data_len);
        if (body > left - kEventHeaderBytes) {
            return cut("its channel and data (" + std::to_string(body) +
                       " bytes) go past the end of the file");
        }
        ev.index = index_;
        ev.channel.resize(static_cast<size_t>(channel_len));
        ev.data.resize(static_cast<size_t>(data_len));
        if (read(reinterpret_cast<uint8_t *>(ev.channel.data()), ev.channel.size()) !=
                ev.channel.size() ||
            read(ev.data.data(), ev.data.size()) != ev.data.size()) {
            return cut("a read stopped short"); // the file shrank under us
        }
        pos_ += kEventHeaderBytes + body;
        index_++;
        return Next::kEvent;
    }

    uint64_t events() const { return index_; }
    // Where the file ended inside an event: "truncated at event N (byte B of S: ...)".
    const std::string &cut_message() const { return cut_; }

  private:
    uint64_t read(uint8_t *p, uint64_t n) {
        return n == 0 ? 0 : std::fread(p, 1, static_cast<size_t>(n), f_);
    }
    [[noreturn]] void fail(const std::string &what) const {
        throw LogError(path_ + ": event " + std::to_string(index_) + ": " + what);
    }
    Next cut(const std::string &why) {
        cut_ = "truncated at event " + std::to_string(index_) + " (byte " + std::to_string(pos_) +
               " of " + std::to_string(size_) + ": " + why + ")";
        return Next::kCut;
    }

    std::string path_;
    uint64_t size_ = 0;
    std::FILE *f_ = nullptr;
    uint64_t pos_ = 0;
    uint64_t index_ = 0;
    std::string cut_;
};

// Walks the LCM strings FIELDS of a record from byte POS: each an int32 length (the text and its
// NUL) in [1, what is left], checked before the generated decoder takes it as given. Returns the
// position after the last; a bad length throws "WHERE: WHAT FIELD length L not in [1, R]".
uint64_t check_strings(const std::vector<uint8_t> &d, uint64_t pos,
                       std::initializer_list<const char *> fields, const std::string &where,
                       const char *what) {
    const uint64_t n = d.size();
    for (const char *field : fields) {
        if (n < pos + 4) {
            throw LogError(where + ": " + what + " ends before " + field);
        }
        const int32_t len = be_i32(d.data() + pos);
        pos += 4;
        if (len < 1 || static_cast<uint64_t>(len) > n - pos) {
            throw LogError(where + ": " + what + " " + field + " length " + std::to_string(len) +
                           " not in [1, " + std::to_string(n - pos) + "]");
        }
        pos += static_cast<uint64_t>(len);
    }
    return pos;
}

// Checks a PFR_RUN_INFO record's lengths before the generated decoder sizes anything by them
// (it resizes the waypoint arrays by num_waypoints and takes string lengths as given): every
// string's length in [1, what is left], num_waypoints in [0, kMaxWaypoints] and exactly as many
// waypoints as the record holds. `where` prefixes the message ("LOG: event N").
void check_run_info_layout(const std::vector<uint8_t> &d, const std::string &where) {
    const auto bad = [&where](const std::string &what) {
        throw LogError(where + ": PFR_RUN_INFO " + what);
    };
    const uint64_t n = d.size();
    // After the fingerprint, utime, run_id and version.
    uint64_t pos = check_strings(d, 8 + 8 + 4 + 4, {"path", "mode", "robot", "options_json"}, where,
                                 "PFR_RUN_INFO");
    if (n < pos + 8 + 8 + 4) {
        bad("ends before num_waypoints");
    }
    pos += 8 + 8; // tick_s, ro
    const int32_t nw = be_i32(d.data() + pos);
    pos += 4;
    if (nw < 0 || nw > kMaxWaypoints) {
        bad("num_waypoints " + std::to_string(nw) + " not in [0, " + std::to_string(kMaxWaypoints) +
            "]");
    }
    const uint64_t want = static_cast<uint64_t>(nw) * kRunInfoBytesPerWaypoint;
    if (n - pos != want) {
        bad("num_waypoints " + std::to_string(nw) + " does not match the waypoints it holds (" +
            std::to_string(n - pos) + " bytes, " + std::to_string(want) + " expected)");
    }
}

// Checks a PFR_RUN_END record's string lengths before the generated decoder takes them as given:
// each in [1, what is left], and nothing after the last.
void check_run_end_layout(const std::vector<uint8_t> &d, const std::string &where) {
    // After the fingerprint, utime, run_id, ticks and both hashes.
    const uint64_t pos =
        check_strings(d, 8 + 8 + 4 + 8 + 8 + 8, {"outcome", "message"}, where, "PFR_RUN_END");
    if (pos != d.size()) {
        throw LogError(where + ": PFR_RUN_END has " + std::to_string(d.size() - pos) +
                       " bytes after its last field");
    }
}

// The values of a decoded PFR_RUN_INFO that the report computes with.
void check_run_info_values(const pfr::run_info_t &ri, const std::string &where) {
    const auto bad = [&where](const std::string &what) {
        throw LogError(where + ": PFR_RUN_INFO " + what);
    };
    if (!(std::isfinite(ri.tick_s) && ri.tick_s > 0 && ri.tick_s <= 1)) {
        bad("tick_s " + num(ri.tick_s) + " not in (0, 1] s");
    }
    if (!(std::isfinite(ri.ro) && ri.ro > 0)) {
        bad("ro " + num(ri.ro) + " is not a finite positive number");
    }
    const auto finite = [&bad](const std::vector<std::vector<double>> &v, const char *field) {
        for (size_t i = 0; i < v.size(); i++) {
            for (size_t j = 0; j < v[i].size(); j++) {
                if (!std::isfinite(v[i][j])) {
                    bad(std::string(field) + "[" + std::to_string(i) + "][" + std::to_string(j) +
                        "] is " + num(v[i][j]));
                }
            }
        }
    };
    finite(ri.waypoints_in, "waypoints_in");
    finite(ri.waypoints_q, "waypoints_q");
    finite(ri.path_in, "path_in");
}

} // namespace

// An event's size in the file: LCM's 28 bytes of framing, the channel name, the message (both
// messages have a fixed encoded size, fingerprint included).
template <typename Msg> uint64_t event_size(const char *channel) {
    return 28 + std::strlen(channel) + static_cast<uint64_t>(Msg{}.getEncodedSize());
}

LogContents read_log(const std::string &path) {
    struct stat st {};
    if (stat(path.c_str(), &st) != 0) {
        throw LogError(path + ": no such file");
    }
    if (!S_ISREG(st.st_mode)) {
        throw LogError(path + ": not a regular file");
    }
    if (st.st_size == 0) {
        throw LogError(path + ": empty file, not an LCM log");
    }
    // The size when we start: a .part log still being written is read up to here.
    FrameReader frames(path, static_cast<uint64_t>(st.st_size));
    LogContents out;
    bool have_info = false;
    uint64_t info_event = 0;
    int64_t next_tick = 0;
    uint64_t hash = kCommandHashInit;
    std::unique_ptr<kinematics::Kinematics> kin;
    std::unique_ptr<PlantReplay> replay; // a commands log's plant
    std::string log_version = "unknown"; // the pfr that wrote it (options_json's provenance)
    pfr::drive_command_t pending{};      // the command for next_tick, waiting for its truth
    bool have_pending = false;
    uint64_t pending_event = 0;         // its event number
    std::vector<uint8_t> pending_bytes; // and its data, for the log hash
    uint64_t log_hash = kCommandHashInit;
    uint64_t end_event = 0;
    std::vector<uint8_t> end_bytes;
    const auto where = [&path](uint64_t event) {
        return path + ": event " + std::to_string(event);
    };
    const auto skip = [&out, &where](uint64_t event, const std::string &why) {
        if (out.skipped_events == 0) {
            out.first_skipped = where(event) + ": " + why;
        }
        out.skipped_events++;
    };
    // A command and its tick's truth (logged, or replayed): one trace sample, its advances.
    const auto take = [&](const pfr::drive_command_t &c, uint64_t c_event,
                          const std::vector<uint8_t> &c_bytes, const pfr::plant_truth_t &t,
                          const std::vector<uint8_t> &t_bytes) {
        // Each waypoint completes once: more completions than the run has waypoints is a
        // corrupt log (and would grow the advances without bound).
        if (static_cast<uint64_t>(c.done_count) >
            static_cast<uint64_t>(out.info.num_waypoints) - out.done_order.size()) {
            throw LogError(where(c_event) + ": PFR_COMMAND done_count " +
                           std::to_string(c.done_count) + " after " +
                           std::to_string(out.done_order.size()) +
                           " completed: more than the run's num_waypoints " +
                           std::to_string(out.info.num_waypoints));
        }
        out.gap_ticks += static_cast<uint64_t>(c.tick - next_tick);
        next_tick = c.tick;
        hash = command_hash_add(hash, c.volt);
        log_hash = fnv1a_add(log_hash, c_bytes.data(), c_bytes.size());
        log_hash = fnv1a_add(log_hash, t_bytes.data(), t_bytes.size());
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
            a.waypoint_in = out.trace.waypoints_in[idx];
            a.waypoint_q = out.trace.waypoints_q[idx];
            a.tip_in = s.tip_in;
            a.joint_q = s.joint_q;
            a.model_q = s.model_q;
            out.trace.advances.push_back(a);
        }
        out.final_state = mcu_state_name(c.state);
        next_tick++;
    };
    RawEvent ev;
    FrameReader::Next got = FrameReader::Next::kEnd;
    while ((got = frames.next(ev)) == FrameReader::Next::kEvent) {
        out.events++;
        const std::string &ch = ev.channel;
        const auto *data = ev.data.data();
        const int len = static_cast<int>(ev.data.size());
        if (ch == PFR_CH_RUN_INFO) {
            if (have_info) {
                // A second run appended (two logs concatenated, or a recording of the bus across
                // two runs): its ticks would be merged into the first's trace.
                throw LogError(where(ev.index) + ": a second PFR_RUN_INFO (the first is event " +
                               std::to_string(info_event) +
                               "): the log holds more than one run; report each run's own log");
            }
            check_run_info_layout(ev.data, where(ev.index));
            if (out.info.decode(data, 0, len) < 0) {
                throw LogError(where(ev.index) + ": PFR_RUN_INFO does not decode");
            }
            check_run_info_values(out.info, where(ev.index));
            have_info = true;
            info_event = ev.index;
            nlohmann::json opts;
            try {
                opts = nlohmann::json::parse(out.info.options_json);
                kin = kinematics_from_json(opts.at("kinematics"));
            } catch (const std::exception &e) {
                throw LogError(where(ev.index) +
                               ": PFR_RUN_INFO: no usable kinematics in options_json (" + e.what() +
                               ")");
            }
            // A commands log (version 4 on): the plant's truth is replayed from the commands.
            const auto level = opts.value("log_level", nlohmann::json("full"));
            if (level != "full" && level != "commands") {
                throw LogError(where(ev.index) + ": PFR_RUN_INFO: options_json log_level " +
                               level.dump() + " is not full or commands");
            }
            out.level = level.get<std::string>();
            const auto prov = opts.value("provenance", nlohmann::json());
            if (prov.is_object() && prov.value("pfr_version", nlohmann::json()).is_string()) {
                log_version = prov["pfr_version"].get<std::string>();
            }
            // Every tick takes a PFR_COMMAND event (and in a full log its PFR_TRUTH): the samples
            // fit in what the file's size holds, reserved up to 2^20 (address space, touched as
            // they are filled) rather than grown by copying.
            const uint64_t per_tick =
                event_size<pfr::drive_command_t>(PFR_CH_COMMAND) +
                (out.level == "full" ? event_size<pfr::plant_truth_t>(PFR_CH_TRUTH) : 0);
            out.trace.samples.reserve(static_cast<size_t>(
                std::min<uint64_t>(static_cast<uint64_t>(st.st_size) / per_tick + 1, 1u << 20)));
            if (out.level == "commands") {
                try {
                    replay = std::make_unique<PlantReplay>(opts.value("replay", nlohmann::json()),
                                                           out.info.tick_s);
                } catch (const std::exception &e) {
                    throw LogError(where(ev.index) +
                                   ": PFR_RUN_INFO: a commands log whose plant cannot be "
                                   "replayed: " +
                                   e.what());
                }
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
        } else if (ch == PFR_CH_RUN_END) {
            if (out.have_end && ev.data == end_bytes) {
                continue; // the same record again (HIL publishes it thrice for a recording)
            }
            if (!have_info || out.have_end) {
                skip(ev.index, out.have_end ? "a second, different PFR_RUN_END"
                                            : "PFR_RUN_END before PFR_RUN_INFO");
                continue;
            }
            check_run_end_layout(ev.data, where(ev.index));
            if (out.end.decode(data, 0, len) < 0) {
                throw LogError(where(ev.index) + ": PFR_RUN_END does not decode");
            }
            if (out.end.run_id != out.info.run_id) {
                throw LogError(where(ev.index) + ": PFR_RUN_END run_id " +
                               std::to_string(out.end.run_id) + " is not the run's (" +
                               std::to_string(out.info.run_id) + ")");
            }
            out.have_end = true;
            end_event = ev.index;
            end_bytes = ev.data;
        } else if (ch == PFR_CH_STATUS) {
            pfr::mcu_status_t ms{};
            if (ms.decode(data, 0, len) < 0) {
                skip(ev.index, "PFR_STATUS does not decode");
                continue;
            }
            // The latest of this run: the MCU counts up, a re-ordered older one is not news.
            if (have_info && ms.run_id == out.info.run_id &&
                (!out.have_status || ms.ticks >= out.last_status.ticks)) {
                out.last_status = ms;
                out.have_status = true;
            }
        } else if (ch == PFR_CH_COMMAND) {
            pfr::drive_command_t cmd{};
            if (cmd.decode(data, 0, len) < 0) {
                skip(ev.index, "PFR_COMMAND does not decode");
                continue;
            }
            // A tick before next_tick: re-sent or stale (the plant applied the first one only).
            // A later one: a recording of the bus that lost messages skips ahead (gap_ticks).
            if (cmd.tick < next_tick || !have_info || cmd.run_id != out.info.run_id ||
                out.have_end || (have_pending && cmd.tick == pending.tick)) {
                continue;
            }
            if (have_pending && cmd.tick < pending.tick) {
                // The waiting command is ahead of the next one: its tick is damaged. Dropped and
                // named; before, it took the place of every later command (all ticks lost).
                skip(pending_event, "PFR_COMMAND tick " + std::to_string(pending.tick) +
                                        " out of sequence (the next command is tick " +
                                        std::to_string(cmd.tick) + ")");
            }
            // What sizes or indexes anything, against the run's own header.
            const int32_t nw = out.info.num_waypoints;
            const auto bad = [&where, &ev](const std::string &what) {
                throw LogError(where(ev.index) + ": PFR_COMMAND " + what);
            };
            if (cmd.tick == INT64_MAX) {
                bad("tick " + std::to_string(cmd.tick) + " out of range");
            }
            if (cmd.num_joints < 0 || cmd.num_joints > kMaxJoints) {
                bad("num_joints " + std::to_string(cmd.num_joints) + " not in [0, " +
                    std::to_string(kMaxJoints) + "]");
            }
            if (cmd.wp_index < -1 || cmd.wp_index > nw) {
                bad("wp_index " + std::to_string(cmd.wp_index) + " not in [-1, " +
                    std::to_string(nw) + "] (num_waypoints " + std::to_string(nw) + ")");
            }
            if (cmd.done_count < 0 || cmd.done_count > nw) {
                bad("done_count " + std::to_string(cmd.done_count) + " not in [0, " +
                    std::to_string(nw) + "] (num_waypoints " + std::to_string(nw) + ")");
            }
            if (cmd.done_count > 0 &&
                (cmd.done_first < 0 || cmd.done_first > nw - cmd.done_count)) {
                bad("done_first " + std::to_string(cmd.done_first) + " with done_count " +
                    std::to_string(cmd.done_count) + " not within the " + std::to_string(nw) +
                    " waypoints");
            }
            if (replay) {
                // A commands log: the truth of this tick is the replayed plant's, then the
                // command moves it on. Nothing can stand in for a missing tick's voltages.
                if (cmd.tick != next_tick) {
                    bad("tick " + std::to_string(cmd.tick) + " where tick " +
                        std::to_string(next_tick) +
                        " was due: a commands log replays the plant from every tick's command");
                }
                const pfr::plant_truth_t t =
                    replay->truth(static_cast<uint64_t>(cmd.tick), cmd.volt);
                std::vector<uint8_t> tb(static_cast<size_t>(t.getEncodedSize()));
                t.encode(tb.data(), 0, static_cast<int>(tb.size()));
                take(cmd, ev.index, ev.data, t, tb);
                replay->step(static_cast<uint64_t>(cmd.tick), cmd.volt);
                continue;
            }
            // Applied when its tick's truth comes: in the plant's log the next event; in an
            // lcm-logger recording of the bus, after whatever else was published meanwhile.
            pending = cmd;
            have_pending = true;
            pending_event = ev.index;
            pending_bytes = ev.data;
        } else if (ch == PFR_CH_TRUTH && !replay) {
            pfr::plant_truth_t t{};
            if (t.decode(data, 0, len) < 0) {
                skip(ev.index, "PFR_TRUTH does not decode");
                continue;
            }
            if (!have_pending || t.tick != pending.tick || out.have_end) {
                continue;
            }
            if (t.num_joints < 0 || t.num_joints > kMaxJoints) {
                throw LogError(where(ev.index) + ": PFR_TRUTH num_joints " +
                               std::to_string(t.num_joints) + " not in [0, " +
                               std::to_string(kMaxJoints) + "]");
            }
            if (!std::isfinite(t.t)) {
                throw LogError(where(ev.index) + ": PFR_TRUTH t " + num(t.t) + " is not finite");
            }
            have_pending = false;
            take(pending, pending_event, pending_bytes, t, ev.data);
        }
    }
    const bool part =
        path.size() > 5 && path.compare(path.size() - 5, 5, ".part") == 0; // still being written
    out.complete = !part;
    // A .part log may end inside its last event (the writer was killed mid-write): what it holds
    // up to there. A closed log that does is a partial copy or a cut file.
    if (got == FrameReader::Next::kCut && !part) {
        throw LogError(path + ": " + frames.cut_message());
    }
    if (out.events == 0) {
        throw LogError(path + ": no events (not an LCM log, or truncated at the start)");
    }
    if (!have_info) {
        throw LogError(path + ": no PFR_RUN_INFO event: not a pfr run log");
    }
    out.ticks = static_cast<uint64_t>(next_tick);
    out.command_hash = hash;
    out.log_hash = log_hash;
    if (out.info.version >= 3 && !out.have_end && !part) {
        // The plant writes PFR_RUN_END last, however the run ends, and then closes the log (and
        // publishes it thrice on the bus, for a recording).
        throw LogError(path + ": truncated after event " + std::to_string(out.events - 1) +
                       ": no PFR_RUN_END, the last event of a whole run log (a cut copy, or a "
                       "recording of the bus stopped early? renamed to NAME.part, `pfr report` "
                       "reports what it holds as an interrupted run)");
    }
    // A log that ends before the run's last tick but is otherwise whole lost its tail: a
    // recording by lcm-logger stopped while the run's last datagrams were on the way (PFR_RUN_END
    // is published thrice, after them). Those ticks are missing, like a gap in the middle.
    if (out.have_end && out.end.ticks > static_cast<int64_t>(out.ticks)) {
        out.tail_ticks = static_cast<uint64_t>(out.end.ticks) - out.ticks;
        out.gap_ticks += out.tail_ticks;
    }
    // Every tick there and nothing else: what was logged is what the run applied.
    if (out.have_end && out.gap_ticks == 0 && out.skipped_events == 0 &&
        (out.end.ticks != static_cast<int64_t>(out.ticks) ||
         out.end.command_hash != static_cast<int64_t>(out.command_hash) ||
         out.end.log_hash != static_cast<int64_t>(out.log_hash))) {
        if (replay && out.end.ticks == static_cast<int64_t>(out.ticks) &&
            out.end.command_hash == static_cast<int64_t>(out.command_hash)) {
            // Every command is the run's, and the plant replayed from them is not: the plant
            // model or the run record differ from the run's.
            throw LogError(where(end_event) + ": PFR_RUN_END: the plant replayed from the " +
                           "commands does not give the run's truth (log hash " +
                           hash_hex(static_cast<uint64_t>(out.end.log_hash)) + ", replayed " +
                           hash_hex(out.log_hash) +
                           "): the run record was altered, or the log was written by a pfr whose "
                           "plant differs from this one's (the log's: " +
                           log_version + "; this: " + PFR_VERSION_STRING + ")");
        }
        throw LogError(where(end_event) + ": PFR_RUN_END: the run applied " +
                       std::to_string(out.end.ticks) + " ticks (log hash " +
                       hash_hex(static_cast<uint64_t>(out.end.log_hash)) + "), the log holds " +
                       std::to_string(out.ticks) + " (" + hash_hex(out.log_hash) +
                       "): the log was altered after the run; its figures would not be the run's");
    }
    return out;
}

} // namespace pfr::run
