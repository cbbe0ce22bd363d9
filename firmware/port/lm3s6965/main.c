/* LM3S6965 port: the HAL on SysTick and the framed UART0 link; a boot that runs the self-check. */
/* SPDX-License-Identifier: MIT */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "clock.h"
#include "fmt.h"
#include "hal.h"
#include "link.h"
#include "lm3s6965.h"
#include "selftest.h"
#include "semihost.h"
#include "systick.h"
#include "uart0.h"

#ifndef PFR_FW_VERSION
#define PFR_FW_VERSION "unknown"
#endif

/* Which main(). Default 0: the boot self-check (pfr-fw.elf, tests/board). 1: the link echo image
 * (pfr-fw-echo.elf, tests/link), which exercises hal_recv/hal_send end to end under QEMU. */
#ifndef PFR_FW_ECHO
#define PFR_FW_ECHO 0
#endif
/* 1: the MCU app image (pfr-fw-app.elf, tests/pil): firmware/app's app_run over the framed link,
 * the board end of the PIL bridge (host/src/pil). */
#ifndef PFR_FW_APP
#define PFR_FW_APP 0
#endif
#if PFR_FW_APP
#include "app.h"
#endif

static bool s_pll_locked;

void hal_init(void) {
    s_pll_locked = clock_init();
    systick_init();
    uart0_init();
}

uint32_t hal_time_us(void) {
    return systick_us();
}

/* SysTick counts the processor clock. Under QEMU with -icount shift=N (pfr-pil), virtual time
 * advances 2^N ns per instruction, so a count here is instructions * 2^N / 20 ns. */
uint32_t hal_cycles(void) {
    return systick_cycles();
}

uint32_t hal_cycles_hz(void) {
    return LM3S_SYSCLK_HZ;
}

uint32_t hal_irq_save(void) {
    return irq_save();
}

void hal_irq_restore(uint32_t state) {
    irq_restore(state);
}

/* The framed link on UART0 (firmware/link: COBS + CRC-32C around [channel, lcm-gen encoding]).
 * Console text and frames share the line: until the link's first use, text only (the boot
 * self-check); from then on every console line ends with 0x00 too, and the first use sends one
 * 0x00, so text never runs into a frame. A reader sees each text line as one more bad frame
 * unless it recognises it (printable, ending in CR LF) as console output. That first 0x00 also
 * says the receiver is up: bytes that reach the UART before uart0_init() are lost (QEMU drops
 * them when the FIFO is enabled, silicon ignores a disabled receiver), so a host waits for it. */
static link_decoder_t s_rx;
static uint8_t s_tx_frame[LINK_FRAME_MAX(LINK_MAX_PAYLOAD)];
static bool s_link_started;

static void link_start(void) {
    if (!s_link_started) {
        s_link_started = true;
        link_decoder_init(&s_rx);
        const uint8_t delimiter = 0u;
        uart0_write(&delimiter, 1u);
    }
}

/* Bad frames (link.h: CRC, COBS, too long, too short, channel) are dropped, counted in s_rx, and
 * reported as transport errors (-1), which the app counts in mcu_status_t.rx_rejected; so is a
 * valid frame longer than cap (the HAL contract). */
int32_t hal_recv(hal_channel_t *ch, uint8_t *buf, uint32_t cap, uint32_t timeout_us) {
    link_start();
    *ch = HAL_CH_COUNT;
    const uint32_t deadline = hal_time_us() + timeout_us;
    for (;;) {
        uint8_t byte;
        while (uart0_getc(&byte)) {
            link_frame_t f;
            const link_status_t s = link_feed(&s_rx, byte, &f);
            if (s == LINK_FRAME && f.len <= cap) {
                memcpy(buf, f.payload, f.len);
                *ch = f.ch;
                return (int32_t)f.len;
            }
            if (s != LINK_NONE) {
                return -1;
            }
        }
        if (!hal_time_before(hal_time_us(), deadline)) {
            return 0;
        }
        uart0_rx_wait();
    }
}

/* Blocks while the TX ring is full: frames are never dropped on the way out. */
int32_t hal_send(hal_channel_t ch, const uint8_t *buf, uint32_t len) {
    link_start();
    const size_t n = link_encode((uint8_t)ch, buf, len, s_tx_frame, sizeof(s_tx_frame));
    if (n == 0u) {
        return -1;
    }
    uart0_write(s_tx_frame, n);
    return 0;
}

void hal_link_stats(hal_link_stats_t *out) {
    _Static_assert(HAL_LINK_BAD_REASONS == (uint32_t)LINK_STATUS_COUNT - (uint32_t)LINK_BAD_CRC,
                   "hal_link_stats_t.bad[] is link.h's LINK_BAD_* in order");
    for (uint32_t i = 0u; i < HAL_LINK_BAD_REASONS; i++) {
        out->bad[i] = s_rx.count[(uint32_t)LINK_BAD_CRC + i];
    }
    uart0_stats_t u;
    uart0_stats(&u);
    out->rx_lost = u.rx_ring_full + u.rx_line;
}

void hal_console(const char *line) {
    size_t len = 0u;
    while (line[len] != '\0') {
        len++;
    }
    static const uint8_t k_end[3] = {'\r', '\n', 0u}; /* the 0x00 only once the link is up */
    uart0_write(line, len);
    uart0_write(k_end, s_link_started ? 3u : 2u);
}

static void banner(const char *suffix) {
    fmt_line_t l;
    fmt_init(&l);
    fmt_str(&l, "pfr-fw lm3s6965 ");
    fmt_str(&l, PFR_FW_VERSION);
    fmt_str(&l, suffix);
    hal_console(l.text);
    if (!s_pll_locked) {
        hal_console("clock: the PLL did not lock; running on the crystal, times are off");
    }
}

#if PFR_FW_APP

/* The same app pfr-mcu runs (firmware/port/host/main.c), with the same 200 ms watchdog, over
 * hal_recv/hal_send on UART0. The first hal_recv sends the link's first 0x00, which tells the
 * bridge the receiver is up. Bad frames come back from hal_recv as -1, which app_run counts in
 * mcu_status_t.rx_rejected (with the undecodable messages): that is how the board's bad-frame
 * count reaches the host. Never returns. */
int main(void) {
    hal_init();
    banner(" app");
    static app_t app;
    app_init(&app, APP_WATCHDOG_US_DEFAULT);
    app_run(&app);
    return 1;
}

#elif PFR_FW_ECHO

static void put_u32le(uint8_t *p, uint32_t v) {
    for (uint32_t i = 0u; i < 4u; i++) {
        p[i] = (uint8_t)(v >> (8u * i));
    }
}

/* Sends every valid frame back unchanged. An empty frame on HAL_CH_CONTROL ends the run: it is
 * answered on HAL_CH_STATUS with the receive counters, u32 little-endian each:
 * link_decoder_t.count[0 .. LINK_STATUS_COUNT), then uart0_stats_t.rx_ring_full and .rx_line;
 * then exit status 0. */
int main(void) {
    hal_init();
    banner(" echo");
    static uint8_t buf[LINK_MAX_PAYLOAD];
    for (;;) {
        hal_channel_t ch = HAL_CH_COUNT;
        const int32_t n = hal_recv(&ch, buf, (uint32_t)sizeof(buf), 1000000u);
        if (n < 0 || ch == HAL_CH_COUNT) {
            continue;
        }
        if (ch == HAL_CH_CONTROL && n == 0) {
            break;
        }
        (void)hal_send(ch, buf, (uint32_t)n);
    }
    uint8_t counters[4u * ((uint32_t)LINK_STATUS_COUNT + 2u)];
    for (uint32_t i = 0u; i < (uint32_t)LINK_STATUS_COUNT; i++) {
        put_u32le(&counters[4u * i], s_rx.count[i]);
    }
    uart0_stats_t u;
    uart0_stats(&u);
    put_u32le(&counters[4u * (uint32_t)LINK_STATUS_COUNT], u.rx_ring_full);
    put_u32le(&counters[4u * (uint32_t)LINK_STATUS_COUNT + 4u], u.rx_line);
    (void)hal_send(HAL_CH_STATUS, counters, (uint32_t)sizeof(counters));
    uart0_flush();
    return 0;
}

#else

/* The clock must advance and never step backwards. Bounded by a spin count, not by time, so a
 * dead SysTick fails instead of hanging; 2^26 spins are > 1 s on QEMU and on silicon. */
static bool check_clock(void) {
    const uint32_t start = hal_time_us();
    uint32_t prev = start;
    for (uint32_t spins = 0u; spins < (1u << 26); spins++) {
        const uint32_t now = hal_time_us();
        if (hal_time_before(now, prev)) {
            return false;
        }
        if (!hal_time_before(now, start + 2000u)) {
            return true; /* 2 ms seen: the 1 ms interrupt ran at least once */
        }
        prev = now;
    }
    return false;
}

int main(void) {
    hal_init();
    fmt_line_t l;

    banner("");

    const bool clock_ok = check_clock();
    hal_console(clock_ok ? "systick: PASS" : "systick: FAIL");

    const uint32_t fix_failures = selftest_fix();
    fmt_init(&l);
    if (fix_failures == 0u) {
        fmt_str(&l, "selftest fix: PASS");
    } else {
        fmt_str(&l, "selftest fix: FAIL ");
        fmt_u32(&l, fix_failures);
    }
    hal_console(l.text);

    /* Same format as the host's printf("selftest ctl: hash=0x%08x ticks=%u"): tests/board compares
     * the two lines, so a change here must be made there too. */
    uint32_t ticks = 0u;
    const uint32_t t0 = hal_time_us();
    const uint32_t hash = selftest_ctl_hash(&ticks);
    const uint32_t elapsed_us = hal_time_us() - t0;
    fmt_init(&l);
    fmt_str(&l, "selftest ctl: hash=0x");
    fmt_hex(&l, hash, 8u);
    fmt_str(&l, " ticks=");
    fmt_u32(&l, ticks);
    hal_console(l.text);

    /* Wall time only (QEMU without -icount follows the host clock): informative, never compared. */
    fmt_init(&l);
    fmt_str(&l, "selftest ctl time: ");
    fmt_u32(&l, elapsed_us);
    fmt_str(&l, " us");
    hal_console(l.text);

    uart0_flush();
    return (clock_ok && fix_failures == 0u) ? 0 : 1;
}

#endif
