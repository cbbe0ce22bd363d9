/* libFuzzer target: the MCU app's message handling (firmware/app/app.c) as its main loop drives
 * it: every message through app_dispatch, which decodes it with the lcm-gen C decoder of its
 * channel (sensor_state_t, mcu_config_t, waypoint_chunk_t, mcu_control_t) and hands it to the
 * handler; then app_service, the watchdog poll and the status heartbeat of app_run. One app per
 * input, so the handlers see whole sessions (configure, stream, start, tick) as well as garbage.
 *
 * Input: a sequence of records  op:u8  len:u16 (little-endian)  payload[len]  (a short last
 * record takes what is left):
 *   op bits 0-2  the channel, modulo 7: the hal_channel_t values 0..5, 6 = HAL_CH_COUNT;
 *   op bit 3     1: payload is the message as received, fingerprint included; 0: the harness puts
 *                the 8-byte lcm fingerprint of the channel's type in front (so mutations reach
 *                the fields instead of dying at the fingerprint check);
 *   op bits 4-7  the clock advances by this many x 20 ms before the message (the watchdog trips
 *                after 200 ms without a sensor state).
 * A payload longer than the app's 512-byte receive buffer is dropped as hal_recv drops it (-1).
 *
 * Checked: no crash, sanitizer report or leak; every reply the app sends decodes again with its
 * type's decoder to exactly its length and fits a UART frame (LINK_MAX_PAYLOAD); the status
 * fields stay in their ranges. */
/* SPDX-License-Identifier: MIT */
#include "app.h"
#include "hal.h"
#include "link.h"

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define RX_CAP 512u

static uint32_t g_now_us;
static uint32_t g_cycles;

static void finding(const char *what) {
    fprintf(stderr, "fuzz_mcu: %s\n", what);
    abort();
}

/* --- The HAL: a port with no transport, whose sends are checked. ---------------------------- */

void hal_init(void) {}

uint32_t hal_time_us(void) {
    return g_now_us;
}

int32_t hal_recv(hal_channel_t *ch, uint8_t *buf, uint32_t cap, uint32_t timeout_us) {
    (void)buf;
    (void)cap;
    (void)timeout_us;
    *ch = HAL_CH_COUNT;
    return -1; /* app_run is not called: the harness is the loop */
}

static void check_status(const pfr_mcu_status_t *st) {
    if (st->state < SEQ_IDLE || st->state > SEQ_FAULT || st->fault < SEQ_FAULT_NONE ||
        st->fault > SEQ_FAULT_EXTERNAL || st->chunk_ack < -1 || st->fifo_free < 0 ||
        st->waypoints_accepted < 0 || st->ticks < 0 || st->rx_rejected < 0 || st->rx_stale < 0 ||
        st->watchdog_trips < 0) {
        finding("status field out of range");
    }
}

int32_t hal_send(hal_channel_t ch, const uint8_t *buf, uint32_t len) {
    if (len > LINK_MAX_PAYLOAD) {
        finding("a reply larger than a UART frame carries");
    }
    const int n = (int)len;
    if (ch == HAL_CH_STATUS) {
        pfr_mcu_status_t st;
        if (pfr_mcu_status_t_decode(buf, 0, n, &st) != n) {
            finding("a status that does not decode");
        }
        check_status(&st);
    } else if (ch == HAL_CH_COMMAND) {
        pfr_drive_command_t cmd;
        if (pfr_drive_command_t_decode(buf, 0, n, &cmd) != n) {
            finding("a command that does not decode");
        }
        if (cmd.num_joints < 1 || cmd.num_joints > CTL_MAX_JOINTS || cmd.state < SEQ_IDLE ||
            cmd.state > SEQ_FAULT) {
            finding("command field out of range");
        }
    } else {
        finding("a send on an input channel");
    }
    return 0;
}

void hal_link_stats(hal_link_stats_t *out) {
    memset(out, 0, sizeof(*out));
}

uint32_t hal_cycles(void) {
    g_cycles += 7u;
    return g_cycles;
}

uint32_t hal_cycles_hz(void) {
    return 50000000u;
}

uint32_t hal_irq_save(void) {
    return 0u;
}

void hal_irq_restore(uint32_t state) {
    (void)state;
}

void hal_console(const char *line) {
    (void)line;
}

/* --- The harness. ---------------------------------------------------------------------------- */

/* The lcm fingerprint of the message type of channel ch (the first 8 bytes of any encoding), or
 * NULL for a channel the app does not take. */
static const uint8_t *fingerprint(hal_channel_t ch) {
    static uint8_t fp[HAL_CH_COUNT][8];
    static int done;
    if (!done) {
        uint8_t buf[RX_CAP];
        pfr_sensor_state_t s;
        pfr_mcu_config_t c;
        pfr_waypoint_chunk_t w;
        pfr_mcu_control_t k;
        memset(&s, 0, sizeof(s));
        memset(&c, 0, sizeof(c));
        memset(&w, 0, sizeof(w));
        memset(&k, 0, sizeof(k));
        if (pfr_sensor_state_t_encode(buf, 0, (int)sizeof(buf), &s) < 8) {
            finding("encode");
        }
        memcpy(fp[HAL_CH_STATE], buf, 8);
        if (pfr_mcu_config_t_encode(buf, 0, (int)sizeof(buf), &c) < 8) {
            finding("encode");
        }
        memcpy(fp[HAL_CH_CONFIG], buf, 8);
        if (pfr_waypoint_chunk_t_encode(buf, 0, (int)sizeof(buf), &w) < 8) {
            finding("encode");
        }
        memcpy(fp[HAL_CH_WAYPOINTS], buf, 8);
        if (pfr_mcu_control_t_encode(buf, 0, (int)sizeof(buf), &k) < 8) {
            finding("encode");
        }
        memcpy(fp[HAL_CH_CONTROL], buf, 8);
        done = 1;
    }
    switch (ch) {
    case HAL_CH_STATE:
    case HAL_CH_CONFIG:
    case HAL_CH_WAYPOINTS:
    case HAL_CH_CONTROL:
        return fp[ch];
    case HAL_CH_COMMAND:
    case HAL_CH_STATUS:
    case HAL_CH_COUNT:
        break;
    }
    return NULL;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static app_t app; /* large (the FIFO, the buffers): not on the stack */
    app_t *a = &app;
    g_now_us = 0u;
    g_cycles = 0u;
    app_init(a, APP_WATCHDOG_US_DEFAULT);
    uint32_t last_status_us = g_now_us;
    size_t pos = 0;
    while (size - pos >= 3u) {
        const uint8_t op = data[pos];
        size_t len = (size_t)data[pos + 1] | ((size_t)data[pos + 2] << 8);
        pos += 3u;
        if (len > size - pos) {
            len = size - pos;
        }
        const uint8_t *payload = data + pos;
        pos += len;
        g_now_us += (uint32_t)(op >> 4) * 20000u;
        const hal_channel_t ch = (hal_channel_t)((op & 7u) % 7u);
        const uint8_t *fp = (op & 8u) ? NULL : fingerprint(ch);
        const size_t n = (fp != NULL ? 8u : 0u) + len;
        if (n > RX_CAP) {
            a->rx_rejected++; /* hal_recv: longer than the buffer, dropped, -1 */
            continue;
        }
        /* An exact-size copy: a decoder reading past the message reads past the allocation. */
        uint8_t *msg = (uint8_t *)malloc(n > 0 ? n : 1u);
        if (msg == NULL) {
            finding("malloc");
        }
        if (fp != NULL) {
            memcpy(msg, fp, 8);
        }
        if (len > 0) {
            memcpy(msg + (n - len), payload, len);
        }
        app_dispatch(a, ch, msg, (uint32_t)n, g_now_us);
        free(msg);

        app_service(a, g_now_us, &last_status_us); /* what app_run does after each message */
    }
    return 0;
}
