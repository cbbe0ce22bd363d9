/* LM3S6965 port: the HAL on SysTick and UART0, and a boot that runs the built-in self-check. */
/* SPDX-License-Identifier: MIT */
#include <stdbool.h>
#include <stdint.h>

#include "fmt.h"
#include "hal.h"
#include "selftest.h"
#include "semihost.h"
#include "systick.h"
#include "uart0.h"

#ifndef PFR_FW_VERSION
#define PFR_FW_VERSION "unknown"
#endif

void hal_init(void) {
    systick_init();
    uart0_init();
}

uint32_t hal_time_us(void) {
    return systick_us();
}

/* The framed UART link (COBS + CRC around the lcm-gen encodings, DESIGN.md) comes with the PIL
 * issue; until then both directions report "not yet wired" as a transport error. */
int32_t hal_recv(hal_channel_t *ch, uint8_t *buf, uint32_t cap, uint32_t timeout_us) {
    (void)buf;
    (void)cap;
    (void)timeout_us;
    *ch = HAL_CH_COUNT;
    return -1;
}

int32_t hal_send(hal_channel_t ch, const uint8_t *buf, uint32_t len) {
    (void)ch;
    (void)buf;
    (void)len;
    return -1;
}

void hal_console(const char *line) {
    for (const char *p = line; *p != '\0'; p++) {
        uart0_putc(*p);
    }
    uart0_putc('\r');
    uart0_putc('\n');
}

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

    fmt_init(&l);
    fmt_str(&l, "pfr-fw lm3s6965 ");
    fmt_str(&l, PFR_FW_VERSION);
    hal_console(l.text);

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
