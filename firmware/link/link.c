/* The framed serial link: COBS + CRC-32C frames around [channel, lcm-gen encoding]; no I/O. */
/* SPDX-License-Identifier: MIT */
#include "link.h"

#include <string.h>

/*
 * One frame on the wire (DESIGN.md, "one wire format"):
 *
 *     decoded:  | ch (1) | payload: lcm-gen C encoding (0..LINK_MAX_PAYLOAD) | CRC-32C (4, LE) |
 *     on wire:  | COBS(decoded): no 0x00 inside, len + len/254 + 1 bytes      | 0x00 |
 *
 * COBS (Cheshire & Baker 1999) replaces every 0x00 by a code byte giving the distance to the next
 * one, so 0x00 only ever ends a frame: a receiver that joins mid-stream, or loses or gains a byte,
 * is back in step at the next 0x00. Overhead: one byte per started 254, i.e. 2 bytes for the
 * largest frame, 1 for the per-tick ones. The CRC covers ch and payload.
 *
 * Why CRC-32C and not CRC-16/CCITT or the Ethernet CRC-32. The longest frame, a waypoint chunk, is
 * 421 decoded bytes = 3368 bits; the per-tick ones are 58 (state) and 105 (command). Hamming
 * distance at 3368 bits (Koopman, "32-Bit Cyclic Redundancy Codes for Internet Applications",
 * DSN 2002; Koopman's CRC tables for the 16-bit one):
 *   CRC-16/CCITT 0x1021: HD 4 (to 32751 bits); a random error escapes with p = 2^-16
 *   CRC-32 0x04C11DB7:   HD 4 (HD 5 ends at 2974 bits);                 p = 2^-32
 *   CRC-32C 0x1EDC6F41:  HD 6 (to 5243 bits): any 5 bit errors caught;  p = 2^-32
 * The escape probability matters more than HD here: one byte corrupted on the wire is 8 bits or
 * fewer in the decoded frame only if it hits a data byte. Hitting a COBS code byte moves the
 * implied zeros and the block boundaries after it, and an inserted 0x00 cuts the frame: the
 * decoded error is then arbitrary, and only p bounds it. The fault test (issue 11: P = 1e-3 per
 * byte both ways) on the circle's ~30000 ticks corrupts ~5000 frames a run; counting each as an
 * arbitrary error, at 2^-16 up to one run in 13 would act on a bad frame, at 2^-32 one in 10^6. The
 * 8-byte lcm fingerprint at the start of each payload is no substitute: it guards only those 8
 * bytes.
 *
 * Cost: a 16-entry nibble table, 64 B of flash. The loop is 11 Thumb-2 instructions a byte
 * (twice AND, LDR, EOR with a shifted operand; arm-none-eabi-objdump -d of link_crc32c,
 * MinSizeRel), ~16 cycles on a Cortex-M3 (LDR 2, taken branch 2-3). Bitwise it would be ~40 a
 * byte; a 256-entry table ~7, for 1 KiB of the 16 KiB flash budget instead of 64 B. At 115200
 * baud a byte is ~4340 cycles of the 50 MHz core, so the CRC is ~0.4 % of the line time; one
 * lock-step tick (58 decoded bytes in, 105 out) is ~1800 CRC instructions, in the main loop, not
 * in ctl_tick. The whole of this file is 650 B of flash (arm-none-eabi-size, MinSizeRel).
 */

/* CRC-32C of one nibble, reflected: entry i is i shifted out through the polynomial 4 times. */
static const uint32_t k_crc32c_nibble[16] = {
    0x00000000u, 0x105EC76Fu, 0x20BD8EDEu, 0x30E349B1u, 0x417B1DBCu, 0x5125DAD3u,
    0x61C69362u, 0x7198540Du, 0x82F63B78u, 0x92A8FC17u, 0xA24BB5A6u, 0xB21572C9u,
    0xC38D26C4u, 0xD3D3E1ABu, 0xE330A81Au, 0xF36E6F75u,
};

uint32_t link_crc32c(uint32_t crc, const uint8_t *p, size_t n) {
    crc = ~crc;
    for (size_t i = 0; i < n; i++) {
        crc ^= p[i];
        crc = (crc >> 4) ^ k_crc32c_nibble[crc & 0xFu];
        crc = (crc >> 4) ^ k_crc32c_nibble[crc & 0xFu];
    }
    return ~crc;
}

/* COBS encoder writing into out[0..cap): `code_at` is the slot of the current block's code byte,
 * filled in when the block ends. Never writes at or past cap; `full` says it would have. */
typedef struct {
    uint8_t *out;
    size_t cap;
    size_t pos;
    size_t code_at;
    uint8_t code; /* 1 + data bytes in the current block */
    bool full;
} cobs_writer_t;

static void cobs_emit(cobs_writer_t *w, uint8_t b) {
    if (w->pos < w->cap) {
        w->out[w->pos] = b;
    } else {
        w->full = true;
    }
    w->pos++;
}

static void cobs_end_block(cobs_writer_t *w) {
    if (w->code_at < w->cap) {
        w->out[w->code_at] = w->code;
    }
    w->code_at = w->pos;
    cobs_emit(w, 0u); /* placeholder for the next block's code */
    w->code = 1u;
}

static void cobs_put(cobs_writer_t *w, uint8_t b) {
    if (b == 0u) {
        cobs_end_block(w);
        return;
    }
    cobs_emit(w, b);
    w->code++;
    if (w->code == 0xFFu) { /* 254 data bytes: a full block, no implied zero */
        cobs_end_block(w);
    }
}

size_t link_encode(uint8_t ch, const uint8_t *payload, size_t len, uint8_t *out, size_t cap) {
    if (ch >= (uint8_t)HAL_CH_COUNT || len > LINK_MAX_PAYLOAD || cap == 0u) {
        return 0u;
    }
    const uint32_t crc = link_crc32c(link_crc32c(0u, &ch, 1u), payload, len);
    cobs_writer_t w = {.out = out, .cap = cap, .pos = 1u, .code_at = 0u, .code = 1u, .full = false};
    cobs_put(&w, ch);
    for (size_t i = 0; i < len; i++) {
        cobs_put(&w, payload[i]);
    }
    for (unsigned shift = 0u; shift < 32u; shift += 8u) {
        cobs_put(&w, (uint8_t)(crc >> shift));
    }
    if (w.code_at < w.cap) {
        w.out[w.code_at] = w.code;
    }
    cobs_emit(&w, 0u);
    return w.full ? 0u : w.pos;
}

void link_decoder_init(link_decoder_t *d) {
    memset(d, 0, sizeof(*d));
}

/* Back to "between frames"; the counters stay. */
static void decoder_restart(link_decoder_t *d) {
    d->len = 0u;
    d->block_left = 0u;
    d->zero_pending = false;
    d->active = false;
    d->skipping = false;
}

static link_status_t decoder_count(link_decoder_t *d, link_status_t s) {
    d->count[s]++;
    return s;
}

/* Appends one decoded byte; false (and skipping to the next delimiter) when the frame is full. */
static bool decoder_push(link_decoder_t *d, uint8_t b) {
    if (d->len >= LINK_MAX_RAW) {
        d->skipping = true;
        return false;
    }
    d->buf[d->len] = b;
    d->len++;
    return true;
}

/* The delimiter came: check the frame in d->buf[0..len) and deliver or reject it. */
static link_status_t decoder_finish(link_decoder_t *d, link_frame_t *out) {
    /* The last code byte promised more data than came; or it was 0xFF, which the encoder never
     * ends on (after a full block it adds code 0x01): each frame then has exactly one encoding,
     * and dropping that last 0x01 is an error like any other byte lost. */
    if (d->block_left != 0u || !d->zero_pending) {
        return LINK_BAD_COBS;
    }
    if (d->len < LINK_OVERHEAD) {
        return LINK_BAD_TOO_SHORT;
    }
    const size_t body = d->len - 4u;
    const uint8_t *c = &d->buf[body];
    const uint32_t got =
        (uint32_t)c[0] | ((uint32_t)c[1] << 8) | ((uint32_t)c[2] << 16) | ((uint32_t)c[3] << 24);
    if (link_crc32c(0u, d->buf, body) != got) {
        return LINK_BAD_CRC;
    }
    if (d->buf[0] >= (uint8_t)HAL_CH_COUNT) {
        return LINK_BAD_CHANNEL;
    }
    out->ch = (hal_channel_t)d->buf[0];
    out->payload = &d->buf[1];
    out->len = body - 1u;
    return LINK_FRAME;
}

link_status_t link_feed(link_decoder_t *d, uint8_t byte, link_frame_t *out) {
    if (byte == 0u) {
        link_status_t s = LINK_NONE;
        if (d->active && !d->skipping) { /* a too-long frame was counted when it overflowed */
            s = decoder_count(d, decoder_finish(d, out));
        }
        decoder_restart(d);
        return s;
    }
    if (d->skipping) {
        return LINK_NONE;
    }
    d->active = true;
    bool ok = true;
    if (d->block_left == 0u) { /* a code byte: starts a block of byte - 1 data bytes */
        if (d->zero_pending) {
            ok = decoder_push(d, 0u); /* the zero that ended the previous block */
        }
        d->block_left = (uint8_t)(byte - 1u);
        d->zero_pending = byte != 0xFFu;
    } else {
        ok = decoder_push(d, byte);
        d->block_left--;
    }
    return ok ? LINK_NONE : decoder_count(d, LINK_BAD_TOO_LONG);
}
