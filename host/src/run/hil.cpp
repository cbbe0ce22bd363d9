// HIL plant side over LCM: config handshake, initial fill, start, then lock-step ticks.
// SPDX-License-Identifier: MIT
#include "pfr/run/hil.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <lcm/lcm-cpp.hpp>
#include <random>
#include <thread>

#include "pfr/run/process.hpp"
#include "pfr_channels.h"

namespace pfr::run {

namespace {
using Clock = std::chrono::steady_clock;

double secs_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Inbox {
    struct Msg {
        std::string channel;
        std::vector<uint8_t> bytes;
    };
    std::deque<Msg> q;
    void on(const lcm::ReceiveBuffer *rb, const std::string &ch) {
        const auto *p = static_cast<const uint8_t *>(rb->data);
        q.push_back({ch, std::vector<uint8_t>(p, p + rb->data_size)});
    }
};

class Link {
  public:
    Link(Session &s, const HilOptions &o, HilStats &st)
        : s_(s), o_(o), st_(st), lcm_(o.lcm_url), rng_(o.seed) {
        if (!lcm_.good()) {
            throw std::runtime_error("cannot open LCM" +
                                     (o.lcm_url.empty() ? std::string() : " at " + o.lcm_url));
        }
        lcm_.subscribe(PFR_CH_COMMAND, &Inbox::on, &in_)->setQueueCapacity(1000);
        lcm_.subscribe(PFR_CH_STATUS, &Inbox::on, &in_)->setQueueCapacity(1000);
    }

    template <typename Msg> void publish(const char *channel, const Msg &m) {
        s_.log(channel, m);
        if (o_.drop_prob > 0 && coin(o_.drop_prob)) {
            st_.dropped++;
            return;
        }
        lcm_.publish(channel, &m);
        if (o_.dup_prob > 0 && coin(o_.dup_prob)) {
            st_.duplicated++;
            lcm_.publish(channel, &m);
        }
    }

    // Waits up to timeout_s for messages and handles what arrived. Returns true when a command
    // for the current tick was applied.
    bool pump(double timeout_s) {
        if (in_.q.empty()) {
            const int ms = std::max(1, static_cast<int>(std::ceil(timeout_s * 1000.0)));
            lcm_.handleTimeout(ms);
        }
        bool applied = false;
        while (!in_.q.empty() && !applied) {
            Inbox::Msg m = std::move(in_.q.front());
            in_.q.pop_front();
            const int len = static_cast<int>(m.bytes.size());
            if (m.channel == PFR_CH_COMMAND) {
                pfr::drive_command_t c{};
                if (c.decode(m.bytes.data(), 0, len) < 0) {
                    st_.rejected++;
                    continue;
                }
                s_.log(PFR_CH_COMMAND, c);
                applied = s_.on_command(c);
            } else {
                pfr::mcu_status_t st{};
                if (st.decode(m.bytes.data(), 0, len) < 0) {
                    st_.rejected++;
                    continue;
                }
                s_.log(PFR_CH_STATUS, st);
                s_.on_status(st);
                last_status_ = st;
                have_status_ = true;
            }
        }
        return applied;
    }

    // Bytes already encoded (and logged by the session): on the bus only. Drops/duplicates of
    // the test options apply to what the MCU needs, not to these records.
    void publish_raw(const std::string &channel, const std::vector<uint8_t> &bytes) {
        lcm_.publish(channel, bytes.data(), static_cast<unsigned int>(bytes.size()));
    }

    bool have_status() const { return have_status_; }
    const pfr::mcu_status_t &status() const { return last_status_; }

  private:
    bool coin(double p) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p; }

    Session &s_;
    const HilOptions &o_;
    HilStats &st_;
    lcm::LCM lcm_;
    Inbox in_;
    std::mt19937_64 rng_;
    pfr::mcu_status_t last_status_{};
    bool have_status_ = false;
};

// Repeats `send` every 50 ms until `ok` holds or the startup timeout passes.
template <typename Send, typename Ok>
bool handshake(Link &link, const HilOptions &o, Send send, Ok ok) {
    const auto t0 = Clock::now();
    auto last = t0 - std::chrono::seconds(1);
    while (secs_since(t0) < o.startup_timeout_s && !stop_requested()) {
        if (secs_since(last) >= 0.05) {
            send();
            last = Clock::now();
        }
        link.pump(0.01);
        if (ok()) {
            return true;
        }
    }
    return false;
}
} // namespace

RunResult run_hil_plant(Session &s, const HilOptions &o, HilStats *stats_out) {
    HilStats stats;
    Link link(s, o, stats);
    // PFR_RUN_INFO first, PFR_TRUTH after every applied command and PFR_RUN_END last, on the bus
    // as in the log: an lcm-logger started before the run records a log pfr report reads.
    struct Untap {
        Session &s;
        ~Untap() { s.set_tap({}); } // the tap refers to `link`, which ends with this function
    } untap{s};
    if (o.publish_truth) {
        if (!o.run_info.empty()) {
            link.publish_raw(PFR_CH_RUN_INFO, o.run_info);
        }
        s.set_tap([&link](const std::string &ch, const std::vector<uint8_t> &b, int64_t) {
            if (ch == PFR_CH_TRUTH || ch == PFR_CH_RUN_END) {
                link.publish_raw(ch, b);
            }
        });
    }
    const auto t_wall0 = Clock::now();
    const int32_t rid = s.spec().run_id;

    // 1. Configuration, re-sent until the MCU reports it in force.
    const auto cfg = s.config_message();
    // A failed handshake: SIGINT/SIGTERM while waiting (it ends the wait), else the MCU.
    const auto fail_start = [&s](const std::string &why) {
        if (stop_requested()) {
            s.fail(Outcome::kInterrupted, stop_message());
        } else {
            s.fail(Outcome::kMcuLost, why);
        }
    };
    const bool configured = handshake(
        link, o, [&] { link.publish(PFR_CH_CONFIG, cfg); },
        [&] {
            return link.have_status() && link.status().run_id == rid && link.status().configured;
        });
    if (!configured) {
        fail_start(link.have_status() && link.status().run_id == rid
                       ? "MCU rejected the configuration (ctl_status " +
                             std::to_string(link.status().config_status) + ")"
                       : "no MCU took the configuration within " +
                             std::to_string(o.startup_timeout_s) +
                             " s (is pfr-mcu running on this "
                             "LCM network?)");
    }
    if (!s.finished() && link.status().ticks > 0) {
        s.fail(Outcome::kMcuLost, "the MCU already ran run id " + std::to_string(rid) +
                                      " (it ticked " + std::to_string(link.status().ticks) +
                                      " times): use a fresh --run-id (the default)");
    }
    // 2. Initial fill of the FIFO, every chunk acknowledged (re-sent as needed).
    if (!s.finished()) {
        const bool filled = handshake(
            link, o,
            [&] {
                for (const auto &c : s.poll_chunks(secs_since(t_wall0))) {
                    link.publish(PFR_CH_WAYPOINTS, c);
                }
            },
            [&] { return s.streamer().acked() >= 0 && s.streamer().in_flight() == 0; });
        if (!filled) {
            fail_start("MCU did not acknowledge the first waypoint chunks");
        }
    }
    // 3. Start.
    if (!s.finished()) {
        const auto start = s.control_message(pfr::mcu_control_t::OP_START);
        if (!handshake(
                link, o, [&] { link.publish(PFR_CH_CONTROL, start); },
                [&] { return link.status().state != 0; })) {
            fail_start("MCU did not start");
        }
    }
    // 4. Lock-step: publish state k, wait for command k, re-request on timeout.
    const auto t_run0 = Clock::now();
    auto last_progress = t_run0;
    while (!s.finished()) {
        if (stop_requested()) {
            s.fail(Outcome::kInterrupted, stop_message());
            break;
        }
        if (o.realtime) {
            const auto due = t_run0 + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(s.sim_time_s()));
            if (Clock::now() > due + std::chrono::duration<double>(s.spec().options.tick_s)) {
                stats.missed_deadlines++;
            } else {
                std::this_thread::sleep_until(due);
            }
        }
        const uint64_t k = s.tick();
        link.publish(PFR_CH_STATE, s.state_message());
        int asks = 0;
        auto asked = Clock::now();
        while (!s.finished() && s.tick() == k && !stop_requested()) {
            const double left = o.command_timeout_s - secs_since(asked);
            if (link.pump(std::max(left, 0.0005))) {
                break;
            }
            if (secs_since(asked) >= o.command_timeout_s) {
                if (++asks > o.max_rerequests) {
                    char m[200];
                    std::snprintf(m, sizeof(m),
                                  "pfr-mcu stopped answering: no drive command for tick %llu "
                                  "after %d re-requests over %.2f s",
                                  static_cast<unsigned long long>(k), o.max_rerequests,
                                  o.command_timeout_s * (o.max_rerequests + 1));
                    s.fail(Outcome::kMcuLost, m);
                    break;
                }
                stats.rerequests++;
                link.publish(PFR_CH_STATE, s.state_message());
                asked = Clock::now();
            }
        }
        for (const auto &c : s.poll_chunks(secs_since(t_wall0))) {
            link.publish(PFR_CH_WAYPOINTS, c);
        }
        if (o.progress && secs_since(last_progress) >= 1.0) {
            last_progress = Clock::now();
            std::fprintf(stderr, "pfr-plant: tick %llu, t = %.3f s, %zu/%zu waypoints\n",
                         static_cast<unsigned long long>(s.tick()), s.sim_time_s(),
                         s.trace().advances.size(), s.spec().waypoints_in.size());
        }
    }
    const double run_s = secs_since(t_run0);
    // 5. The MCU's status after the last tick, for the log (its counters and tick timing go to
    // summary.json): it sends one every 100 ms while idle; not waited for when it is lost.
    if (s.outcome() != Outcome::kMcuLost && s.outcome() != Outcome::kInterrupted) {
        const auto t_end = Clock::now();
        while (secs_since(t_end) < 0.5 &&
               !(link.have_status() && link.status().run_id == rid &&
                 link.status().ticks >= static_cast<int64_t>(s.tick()))) {
            link.pump(0.02);
        }
    }
    // The end record, in the log and (the tap) on the bus; twice more on the bus, 10 ms apart: a
    // recording that loses it reads as truncated.
    const std::vector<uint8_t> end = s.log_end();
    if (o.publish_truth) {
        for (int i = 0; i < 2; i++) {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
            link.publish_raw(PFR_CH_RUN_END, end);
        }
    }
    const RunResult r = result_of(s, run_s);
    if (stats_out) {
        *stats_out = stats;
    }
    return r;
}

} // namespace pfr::run
