/* The simulated MCU's HAL: LCM on a Linux process, with optional test-only message
 * loss/duplication. */
/* SPDX-License-Identifier: MIT */
#include "hal_host.h"

#include <lcm/lcm.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "pfr_channels.h"

static const char *const channel_names[HAL_CH_COUNT] = {
    [HAL_CH_STATE] = PFR_CH_STATE,   [HAL_CH_COMMAND] = PFR_CH_COMMAND,
    [HAL_CH_CONFIG] = PFR_CH_CONFIG, [HAL_CH_WAYPOINTS] = PFR_CH_WAYPOINTS,
    [HAL_CH_STATUS] = PFR_CH_STATUS, [HAL_CH_CONTROL] = PFR_CH_CONTROL,
};

/* Received messages wait here until hal_recv hands them out (lcm_handle may deliver several). */
#define RXQ_LEN 64u
#define RXQ_MSG 1024u
typedef struct {
    hal_channel_t ch;
    int32_t len; /* -1: too long for RXQ_MSG */
    uint8_t data[RXQ_MSG];
} rx_msg_t;

static struct {
    hal_host_options_t opt;
    lcm_t *lcm;
    rx_msg_t q[RXQ_LEN];
    uint32_t head, count;
    uint64_t rng;
    uint32_t dropped, duplicated, overflow;
} g;

void hal_host_set_options(const hal_host_options_t *opt) {
    g.opt = *opt;
}

/* xorshift64*: a fixed, seeded sequence for the fault injection. */
static double rand01(void) {
    g.rng ^= g.rng >> 12;
    g.rng ^= g.rng << 25;
    g.rng ^= g.rng >> 27;
    return (double)((g.rng * 2685821657736338717ull) >> 11) / 9007199254740992.0;
}

static void enqueue(hal_channel_t ch, const void *data, uint32_t size) {
    if (g.count == RXQ_LEN) {
        g.overflow++;
        return;
    }
    rx_msg_t *m = &g.q[(g.head + g.count) % RXQ_LEN];
    m->ch = ch;
    if (size > RXQ_MSG) {
        m->len = -1;
    } else {
        m->len = (int32_t)size;
        memcpy(m->data, data, size);
    }
    g.count++;
}

static void on_message(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
    (void)channel;
    const hal_channel_t ch = (hal_channel_t)(intptr_t)user;
    if (g.opt.drop_prob > 0.0 && rand01() < g.opt.drop_prob) {
        g.dropped++;
        return;
    }
    enqueue(ch, rbuf->data, rbuf->data_size);
    if (g.opt.dup_prob > 0.0 && rand01() < g.opt.dup_prob) {
        g.duplicated++;
        enqueue(ch, rbuf->data, rbuf->data_size);
    }
}

void hal_init(void) {
    g.rng = g.opt.seed ? g.opt.seed : 0x9E3779B97F4A7C15ull;
    g.lcm = lcm_create(g.opt.lcm_url);
    if (!g.lcm) {
        fprintf(stderr, "pfr-mcu: cannot open LCM (url '%s')\n",
                g.opt.lcm_url ? g.opt.lcm_url : "default");
        exit(1);
    }
    const hal_channel_t inputs[] = {HAL_CH_STATE, HAL_CH_CONFIG, HAL_CH_WAYPOINTS, HAL_CH_CONTROL};
    for (size_t i = 0; i < sizeof(inputs) / sizeof(inputs[0]); i++) {
        lcm_subscription_t *s =
            lcm_subscribe(g.lcm, channel_names[inputs[i]], on_message, (void *)(intptr_t)inputs[i]);
        lcm_subscription_set_queue_capacity(s, 256);
    }
}

uint32_t hal_time_us(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint32_t)((uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u);
}

int32_t hal_recv(hal_channel_t *ch, uint8_t *buf, uint32_t cap, uint32_t timeout_us) {
    if (g.count == 0u) {
        const int ms = (int)((timeout_us + 999u) / 1000u);
        const int r = lcm_handle_timeout(g.lcm, ms);
        if (r < 0) {
            *ch = HAL_CH_COUNT;
            return -1;
        }
    }
    if (g.count == 0u) {
        *ch = HAL_CH_COUNT;
        return 0;
    }
    rx_msg_t *m = &g.q[g.head];
    g.head = (g.head + 1u) % RXQ_LEN;
    g.count--;
    *ch = m->ch;
    if (m->len < 0 || (uint32_t)m->len > cap) {
        return -1;
    }
    memcpy(buf, m->data, (size_t)m->len);
    return m->len;
}

int32_t hal_send(hal_channel_t ch, const uint8_t *buf, uint32_t len) {
    if (ch >= HAL_CH_COUNT) {
        return -1;
    }
    if (g.opt.drop_prob > 0.0 && rand01() < g.opt.drop_prob) {
        g.dropped++;
        return 0;
    }
    int r = lcm_publish(g.lcm, channel_names[ch], buf, len);
    if (r == 0 && g.opt.dup_prob > 0.0 && rand01() < g.opt.dup_prob) {
        g.duplicated++;
        r = lcm_publish(g.lcm, channel_names[ch], buf, len);
    }
    return r == 0 ? 0 : -1;
}

void hal_console(const char *line) {
    fprintf(stderr, "%s\n", line);
    fflush(stderr);
}

void hal_host_counters(uint32_t *dropped, uint32_t *duplicated, uint32_t *overflow) {
    *dropped = g.dropped;
    *duplicated = g.duplicated;
    *overflow = g.overflow;
}

/* No framing and no cycle counter here (pfr-mcu talks LCM): zeros, the tick is not timed; no interrupts. */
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
