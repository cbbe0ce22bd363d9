/* The SIL port: the HAL as an in-process mailbox, so the firmware app runs inside the plant process
 * with byte-identical messages. One mailbox per thread, so sweeps can run SIL in parallel. */
/* SPDX-License-Identifier: MIT */
#include "hal_sil.h"

#include <string.h>

static _Thread_local struct {
    hal_sil_msg_t out[HAL_SIL_OUTBOX];
    uint32_t count;
    uint32_t overflow;
    uint32_t now_us;
} g;

void hal_init(void) {
    memset(&g, 0, sizeof(g));
}

uint32_t hal_time_us(void) {
    return g.now_us;
}

void hal_sil_set_time_us(uint32_t now_us) {
    g.now_us = now_us;
}

int32_t hal_recv(hal_channel_t *ch, uint8_t *buf, uint32_t cap, uint32_t timeout_us) {
    (void)buf;
    (void)cap;
    (void)timeout_us;
    *ch = HAL_CH_COUNT; /* SIL delivers by calling app_dispatch directly */
    return 0;
}

int32_t hal_send(hal_channel_t ch, const uint8_t *buf, uint32_t len) {
    if (g.count == HAL_SIL_OUTBOX || len > HAL_SIL_MSG) {
        g.overflow++;
        return -1;
    }
    hal_sil_msg_t *m = &g.out[g.count++];
    m->ch = ch;
    m->len = len;
    memcpy(m->data, buf, len);
    return 0;
}

void hal_console(const char *line) {
    (void)line;
}

uint32_t hal_sil_take(hal_sil_msg_t *out, uint32_t max) {
    const uint32_t n = g.count < max ? g.count : max;
    memcpy(out, g.out, sizeof(hal_sil_msg_t) * n);
    g.count = 0;
    return n;
}

uint32_t hal_sil_overflow(void) {
    return g.overflow;
}

/* No framing and no cycle counter here (SIL): zeros, the tick is not timed; no interrupts. */
void hal_link_stats(hal_link_stats_t *out) {
    memset(out, 0, sizeof(*out));
}

uint32_t hal_cycles(void) {
    return 0u;
}

uint32_t hal_cycles_hz(void) {
    return 0u;
}

uint32_t hal_irq_save(void) {
    return 0u;
}

void hal_irq_restore(uint32_t state) {
    (void)state;
}
