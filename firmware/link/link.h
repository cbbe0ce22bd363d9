/* The framed serial link: COBS + CRC-32C frames around [channel, lcm-gen encoding]; no I/O. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_LINK_H
#define PFR_LINK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "hal.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest payload (one lcm-gen C encoding, its 8-byte fingerprint included) a frame carries.
 * Unit bytes; default 481 = pfr_waypoint_chunk_t, the largest message to or from the MCU
 * (8 fingerprint + 8 + 3*4 + 3*1 + 16*3*4 + 1 + 16*3*4 + 1 + 16*4; tests/link checks every MCU
 * message fits); range 1..65000. Each byte of it costs one byte of decoder RAM. */
#ifndef LINK_MAX_PAYLOAD
#define LINK_MAX_PAYLOAD 481u
#endif

/* Bytes a frame adds around its payload before COBS: the channel id and the CRC-32C. */
#define LINK_OVERHEAD 5u
/* Decoded frame, the decoder's buffer: channel, payload, CRC. */
#define LINK_MAX_RAW (LINK_MAX_PAYLOAD + LINK_OVERHEAD)
/* Encoded frame of n decoded bytes at worst: one COBS code byte per started 254 bytes (at most
 * n / 254 + 1), and the 0x00 delimiter. */
#define LINK_ENCODED_MAX(n) ((n) + (n) / 254u + 2u)
/* Encoded frame of payload_len bytes at worst: link_encode() never needs more. */
#define LINK_FRAME_MAX(payload_len) LINK_ENCODED_MAX((payload_len) + LINK_OVERHEAD)

/* What one byte fed to the decoder completed. The LINK_BAD_* frames are counted and dropped. */
typedef enum {
    LINK_NONE = 0,      /* mid-frame, or an empty frame (a lone 0x00: idle, resync) */
    LINK_FRAME = 1,     /* a valid frame is in *out */
    LINK_BAD_CRC,       /* CRC mismatch */
    LINK_BAD_COBS,      /* the delimiter came inside a COBS block, or after a full one */
    LINK_BAD_TOO_LONG,  /* more than LINK_MAX_RAW decoded bytes; reported once, at the byte that
                           overflowed, and the rest up to the next 0x00 is skipped */
    LINK_BAD_TOO_SHORT, /* 1..4 decoded bytes: no room for channel and CRC */
    LINK_BAD_CHANNEL,   /* CRC good but channel id >= HAL_CH_COUNT */
    LINK_STATUS_COUNT
} link_status_t;

/* A received frame. payload points into the decoder and is valid until the next link_feed(). */
typedef struct {
    hal_channel_t ch;
    const uint8_t *payload;
    size_t len;
} link_frame_t;

/* Incremental decoder state; one per receive direction. Zero it with link_decoder_init(). */
typedef struct {
    uint8_t buf[LINK_MAX_RAW]; /* decoded bytes of the frame in progress */
    size_t len;                /* decoded bytes so far */
    uint8_t block_left;        /* data bytes left in the current COBS block (0: next is a code) */
    bool zero_pending;         /* the current block ends with an implied 0x00 (code < 0xFF) */
    bool active;               /* a byte other than 0x00 came since the last delimiter */
    bool skipping;             /* too long: ignore bytes up to the next 0x00 */
    /* Frames seen per outcome (count[LINK_FRAME]: good ones; count[LINK_NONE] unused); each
     * wraps at 2^32. */
    uint32_t count[LINK_STATUS_COUNT];
} link_decoder_t;

/* CRC-32C (Castagnoli, reflected polynomial 0x82F63B78) of p[0..n), continuing from crc: start
 * with crc = 0; link_crc32c(0, "123456789", 9) = 0xE3069283 (the catalogue's check value). */
uint32_t link_crc32c(uint32_t crc, const uint8_t *p, size_t n);

/* Writes the frame of (ch, payload[0..len)) to out: COBS([ch, payload, CRC-32C of ch and
 * payload, little-endian]) then 0x00. Returns the bytes written, delimiter included (at most
 * LINK_FRAME_MAX(len)), or 0 with nothing valid in out if ch >= HAL_CH_COUNT,
 * len > LINK_MAX_PAYLOAD or the frame does not fit in cap. */
size_t link_encode(uint8_t ch, const uint8_t *payload, size_t len, uint8_t *out, size_t cap);

/* Clears the state and the counters; the next byte starts a frame. */
void link_decoder_init(link_decoder_t *d);

/* Feeds one received byte. On LINK_FRAME fills *out; on any other status leaves it alone. Every
 * status but LINK_NONE is counted in d->count. Resynchronises at the next 0x00 after an error. */
link_status_t link_feed(link_decoder_t *d, uint8_t byte, link_frame_t *out);

#ifdef __cplusplus
}
#endif

#endif
