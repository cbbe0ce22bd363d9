// Waypoint streaming with flow control: keeps the MCU's FIFO topped up in sequence-numbered
// chunks, never sends more than the FIFO can hold, re-sends what was not acknowledged.
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "pfr/waypoint_chunk_t.hpp"

namespace pfr::run {

using JointPoint = std::array<int32_t, 3>; // motor rad, Q15.16, per joint

class Streamer {
  public:
    static constexpr int kChunkPoints = 16; // waypoint_chunk_t.points capacity

    // `retransmit_s`: a sent chunk not acknowledged after this long is sent again. `km`: a
    // scheduled model KM per waypoint and joint (Q15.16; 0 = keep), or empty for none. `ticks`:
    // each waypoint's own time in servo ticks (waypoint_chunk_t.ticks), or empty for none.
    Streamer(std::vector<JointPoint> points, int32_t run_id, int num_joints, int fifo_len,
             double retransmit_s, std::vector<JointPoint> km = {}, std::vector<int32_t> ticks = {});

    // An MCU snapshot (from a drive command or a status): last chunk applied in order and the
    // FIFO space after it. Older snapshots than the newest seen are ignored: `order` is the MCU's
    // tick count at the snapshot, which never decreases.
    void on_report(int64_t order, int32_t chunk_ack, int32_t fifo_free);

    // Chunks to send now (new ones that fit, and re-sends of overdue ones), in sequence order.
    std::vector<pfr::waypoint_chunk_t> poll(double now_s);

    bool all_sent() const { return next_point_ == points_.size() && sent_end_; }
    bool all_acked() const { return all_sent() && acked_ + 1 == next_seq_; }
    int32_t acked() const { return acked_; }
    // Chunks sent and not yet acknowledged.
    size_t in_flight() const { return inflight_.size(); }
    uint64_t retransmits() const { return retransmits_; }
    size_t points() const { return points_.size(); }
    // Each waypoint's own time in ticks, or empty (see the constructor).
    const std::vector<int32_t> &ticks() const { return ticks_; }

  private:
    struct InFlight {
        pfr::waypoint_chunk_t msg;
        double sent_s;
    };
    std::vector<JointPoint> points_;
    std::vector<JointPoint> km_;
    std::vector<int32_t> ticks_;
    int32_t run_id_;
    int num_joints_;
    int fifo_len_;
    double retransmit_s_;
    size_t next_point_ = 0;
    int32_t next_seq_ = 0;
    bool sent_end_ = false;
    int32_t acked_ = -1;
    int32_t fifo_free_;
    int64_t order_ = -1;
    std::vector<InFlight> inflight_; // unacknowledged, by increasing seq
    uint64_t retransmits_ = 0;
};

} // namespace pfr::run
