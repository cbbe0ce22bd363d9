/* The scripted HAL of tests/fw_app (hal_script.h). */
/* SPDX-License-Identifier: MIT */
#include "hal_script.h"

#include <setjmp.h>
#include <string.h>

typedef struct {
    int32_t n;
    hal_channel_t ch;
    uint32_t len;
    uint32_t now_us;
    uint8_t data[HAL_SCRIPT_MSG];
} step_t;

static struct {
    step_t steps[HAL_SCRIPT_STEPS];
    uint32_t n_steps, next_step;
    hal_script_msg_t sent[HAL_SCRIPT_SENT];
    uint32_t n_sent;
    uint32_t console;
    uint32_t now_us;
    uint32_t cycles[16];
    uint32_t n_cycles, next_cycle, hz;
    hal_link_stats_t link;
    int32_t irq_depth;
} g;
static jmp_buf g_end;

void hal_script_reset(void) {
    memset(&g, 0, sizeof(g));
}

void hal_script_recv(int32_t n, hal_channel_t ch, const uint8_t *data, uint32_t len,
                     uint32_t now_us) {
    if (g.n_steps == HAL_SCRIPT_STEPS || len > HAL_SCRIPT_MSG) {
        return;
    }
    step_t *s = &g.steps[g.n_steps++];
    s->n = n;
    s->ch = ch;
    s->len = len;
    s->now_us = now_us;
    if (len > 0u) {
        memcpy(s->data, data, len);
    }
}

void hal_script_set_time_us(uint32_t now_us) {
    g.now_us = now_us;
}

void hal_script_cycles(const uint32_t *readings, uint32_t n, uint32_t hz) {
    g.n_cycles = n < 16u ? n : 16u;
    memcpy(g.cycles, readings, sizeof(uint32_t) * g.n_cycles);
    g.next_cycle = 0;
    g.hz = hz;
}

void hal_script_link_stats(const hal_link_stats_t *ls) {
    g.link = *ls;
}

uint32_t hal_script_run(app_t *a) {
    const uint32_t first = g.next_step;
    if (setjmp(g_end) == 0) {
        app_run(a);
    }
    return g.next_step - first;
}

uint32_t hal_script_take(hal_script_msg_t *out, uint32_t max) {
    const uint32_t n = g.n_sent < max ? g.n_sent : max;
    memcpy(out, g.sent, sizeof(hal_script_msg_t) * n);
    g.n_sent = 0;
    return n;
}

uint32_t hal_script_console_lines(void) {
    return g.console;
}

int32_t hal_script_irq_depth(void) {
    return g.irq_depth;
}

/* hal.h */

void hal_init(void) {}

uint32_t hal_time_us(void) {
    return g.now_us;
}

int32_t hal_recv(hal_channel_t *ch, uint8_t *buf, uint32_t cap, uint32_t timeout_us) {
    (void)timeout_us;
    if (g.next_step == g.n_steps) {
        longjmp(g_end, 1);
    }
    const step_t *s = &g.steps[g.next_step++];
    g.now_us = s->now_us;
    *ch = s->ch;
    if (s->len > cap) {
        return -1;
    }
    memcpy(buf, s->data, s->len);
    return s->n;
}

int32_t hal_send(hal_channel_t ch, const uint8_t *buf, uint32_t len) {
    if (g.n_sent == HAL_SCRIPT_SENT || len > HAL_SCRIPT_MSG) {
        return -1;
    }
    hal_script_msg_t *m = &g.sent[g.n_sent++];
    m->ch = ch;
    m->len = len;
    memcpy(m->data, buf, len);
    return 0;
}

void hal_link_stats(hal_link_stats_t *out) {
    *out = g.link;
}

uint32_t hal_cycles(void) {
    if (g.n_cycles == 0u) {
        return 0u;
    }
    const uint32_t c = g.cycles[g.next_cycle];
    if (g.next_cycle + 1u < g.n_cycles) {
        g.next_cycle++;
    }
    return c;
}

uint32_t hal_cycles_hz(void) {
    return g.hz;
}

uint32_t hal_irq_save(void) {
    g.irq_depth++;
    return 0x5Au;
}

void hal_irq_restore(uint32_t state) {
    if (state == 0x5Au) {
        g.irq_depth--;
    }
}

void hal_console(const char *line) {
    (void)line;
    g.console++;
}
