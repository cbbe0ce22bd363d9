// libFuzzer target: the UART frame decoder (firmware/link, link_feed) on arbitrary received bytes,
// and the encoder against it.
//  1. The input as a byte stream into one decoder. Every frame it delivers must carry a channel
//     < HAL_CH_COUNT and at most LINK_MAX_PAYLOAD bytes inside the decoder's buffer, and, COBS
//     being canonical here (link.c), link_encode of that frame must give back exactly the bytes
//     received since the previous 0x00. The decoder's counters must count what it returned.
//  2. The input as one frame to send: channel = first byte modulo HAL_CH_COUNT, payload = the
//     rest (up to LINK_MAX_PAYLOAD). link_encode must write at most LINK_FRAME_MAX(len) bytes, no
//     0x00 but the last, and a fresh decoder must deliver exactly that frame, at the last byte,
//     and nothing else. Encoding into a buffer one byte too small must fail without writing past
//     it (the buffer is an exact-size allocation: ASan sees any overrun).
// SPDX-License-Identifier: MIT
#include "link.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace {

[[noreturn]] void finding(const char *what) {
    std::fprintf(stderr, "fuzz_link: %s\n", what);
    std::abort();
}

void decode_stream(const uint8_t *data, size_t size) {
    auto d = std::make_unique<link_decoder_t>();
    link_decoder_init(d.get());
    uint32_t counted[LINK_STATUS_COUNT] = {};
    size_t frame_start = 0; // first byte after the previous delimiter
    for (size_t i = 0; i < size; i++) {
        link_frame_t f{};
        const link_status_t s = link_feed(d.get(), data[i], &f);
        if (s >= LINK_STATUS_COUNT) {
            finding("status out of range");
        }
        if (s != LINK_NONE) {
            counted[s]++;
        }
        if (s == LINK_FRAME) {
            if (data[i] != 0u) {
                finding("a frame delivered before its delimiter");
            }
            if (static_cast<unsigned>(f.ch) >= static_cast<unsigned>(HAL_CH_COUNT) ||
                f.len > LINK_MAX_PAYLOAD || f.payload < d->buf ||
                f.payload + f.len > d->buf + sizeof d->buf) {
                finding("a frame outside its limits");
            }
            const size_t wire = i + 1 - frame_start;
            std::vector<uint8_t> again(LINK_FRAME_MAX(LINK_MAX_PAYLOAD));
            const size_t n = link_encode(static_cast<uint8_t>(f.ch), f.payload, f.len, again.data(),
                                         again.size());
            if (n != wire || std::memcmp(again.data(), data + frame_start, n) != 0) {
                finding("a frame whose encoding is not the bytes it came from");
            }
        }
        if (data[i] == 0u) {
            frame_start = i + 1;
        }
    }
    for (int s = LINK_FRAME; s < LINK_STATUS_COUNT; s++) {
        if (d->count[s] != counted[s]) {
            finding("counters disagree with the statuses returned");
        }
    }
}

void round_trip(const uint8_t *data, size_t size) {
    if (size == 0) {
        return;
    }
    const auto ch = static_cast<uint8_t>(data[0] % static_cast<uint8_t>(HAL_CH_COUNT));
    const size_t len = size - 1 < LINK_MAX_PAYLOAD ? size - 1 : LINK_MAX_PAYLOAD;
    const uint8_t *payload = data + 1;
    const size_t cap = LINK_FRAME_MAX(len);
    auto out = std::make_unique<uint8_t[]>(cap);
    const size_t n = link_encode(ch, payload, len, out.get(), cap);
    if (n == 0 || n > cap) {
        finding("link_encode failed on a frame that fits");
    }
    for (size_t i = 0; i + 1 < n; i++) {
        if (out[i] == 0u) {
            finding("a 0x00 inside an encoded frame");
        }
    }
    if (out[n - 1] != 0u) {
        finding("an encoded frame without its delimiter");
    }
    auto d = std::make_unique<link_decoder_t>();
    link_decoder_init(d.get());
    for (size_t i = 0; i < n; i++) {
        link_frame_t f{};
        const link_status_t s = link_feed(d.get(), out[i], &f);
        if (i + 1 < n && s != LINK_NONE) {
            finding("a status before the end of a good frame");
        }
        if (i + 1 == n &&
            (s != LINK_FRAME || f.ch != static_cast<hal_channel_t>(ch) || f.len != len ||
             (len > 0 && std::memcmp(f.payload, payload, len) != 0))) {
            finding("a good frame not decoded as sent");
        }
    }
    // One byte short: must fail, writing nothing past the buffer.
    auto small = std::make_unique<uint8_t[]>(n - 1);
    if (link_encode(ch, payload, len, small.get(), n - 1) != 0) {
        finding("link_encode claims success in too small a buffer");
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    decode_stream(data, size);
    round_trip(data, size);
    return 0;
}
