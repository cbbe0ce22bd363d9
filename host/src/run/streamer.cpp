// Waypoint streaming with flow control and retransmission.
// SPDX-License-Identifier: MIT
#include "pfr/run/streamer.hpp"

#include <algorithm>
#include <stdexcept>

namespace pfr::run {

Streamer::Streamer(std::vector<JointPoint> points, int32_t run_id, int num_joints, int fifo_len,
                   double retransmit_s, std::vector<JointPoint> km, std::vector<int32_t> ticks)
    : points_(std::move(points)), km_(std::move(km)), ticks_(std::move(ticks)), run_id_(run_id),
      num_joints_(num_joints), fifo_len_(fifo_len), retransmit_s_(retransmit_s),
      fifo_free_(fifo_len) {
    if (!km_.empty() && km_.size() != points_.size()) {
        throw std::invalid_argument("Streamer: one KM per waypoint, or none");
    }
    if (!ticks_.empty() && ticks_.size() != points_.size()) {
        throw std::invalid_argument("Streamer: one time per waypoint, or none");
    }
}

void Streamer::on_report(int64_t order, int32_t chunk_ack, int32_t fifo_free) {
    if (order < order_ || (order == order_ && chunk_ack < acked_)) {
        return; // an older snapshot than one we already have
    }
    order_ = order;
    fifo_free_ = fifo_free;
    if (chunk_ack > acked_) {
        acked_ = std::min(chunk_ack, next_seq_ - 1);
        inflight_.erase(std::remove_if(inflight_.begin(), inflight_.end(),
                                       [&](const InFlight &f) { return f.msg.seq <= acked_; }),
                        inflight_.end());
    }
}

std::vector<pfr::waypoint_chunk_t> Streamer::poll(double now_s) {
    std::vector<pfr::waypoint_chunk_t> out;
    // Re-send overdue chunks first (the MCU applies strictly in order, so a lost chunk blocks
    // every later one: all unacknowledged chunks after it go again too).
    if (!inflight_.empty() && now_s - inflight_.front().sent_s >= retransmit_s_) {
        for (auto &f : inflight_) {
            f.sent_s = now_s;
            out.push_back(f.msg);
            retransmits_++;
        }
    }
    // New chunks while they fit: space the MCU reported minus points still in flight.
    int in_flight_points = 0;
    for (const auto &f : inflight_) {
        in_flight_points += f.msg.num_points;
    }
    int budget = fifo_free_ - in_flight_points;
    while (!sent_end_) {
        const size_t left = points_.size() - next_point_;
        const int n = static_cast<int>(std::min<size_t>(left, kChunkPoints));
        if (n > budget) {
            break;
        }
        pfr::waypoint_chunk_t c{};
        c.utime = static_cast<int64_t>(now_s * 1e6);
        c.run_id = run_id_;
        c.seq = next_seq_++;
        c.first_index = static_cast<int32_t>(next_point_);
        c.num_points = static_cast<int8_t>(n);
        c.num_joints = static_cast<int8_t>(num_joints_);
        c.has_km = km_.empty() ? 0 : 1;
        c.has_ticks = ticks_.empty() ? 0 : 1;
        for (int i = 0; i < n; i++) {
            const size_t p = next_point_ + static_cast<size_t>(i);
            c.ticks[i] = ticks_.empty() ? 0 : ticks_[p];
            for (int j = 0; j < num_joints_; j++) {
                c.points[i][j] = points_[p][static_cast<size_t>(j)];
                c.km[i][j] = km_.empty() ? 0 : km_[p][static_cast<size_t>(j)];
            }
        }
        next_point_ += static_cast<size_t>(n);
        c.end_of_path = next_point_ == points_.size() ? 1 : 0;
        sent_end_ = c.end_of_path != 0;
        budget -= n;
        inflight_.push_back({c, now_s});
        out.push_back(c);
    }
    return out;
}

} // namespace pfr::run
