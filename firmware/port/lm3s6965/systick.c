/* SysTick as a free-running microsecond clock: a 1 ms interrupt plus the sub-millisecond count. */
/* SPDX-License-Identifier: MIT */
#include "systick.h"

#include "lm3s6965.h"

/* Cycles per SysTick period (1 ms). */
#define SYSTICK_CYCLES_PER_MS (LM3S_SYSCLK_HZ / 1000u)

_Static_assert(LM3S_SYSCLK_HZ % 1000u == 0u, "LM3S_SYSCLK_HZ must be a multiple of 1000");
_Static_assert(SYSTICK_CYCLES_PER_MS - 1u <= 0xFFFFFFu, "SysTick reload is 24 bits");
/* (cycles * 1000) in systick_us() must not overflow 32 bits. */
_Static_assert(SYSTICK_CYCLES_PER_MS <= UINT32_MAX / 1000u, "SysTick period too long");

static volatile uint32_t s_ms;

void SysTick_Handler(void);
void SysTick_Handler(void) {
    s_ms = s_ms + 1u;
}

void systick_init(void) {
    mmio_write(SYST_CSR, 0u);
    mmio_write(SYST_RVR, SYSTICK_CYCLES_PER_MS - 1u);
    mmio_write(SYST_CVR, 0u); /* any write clears the counter */
    s_ms = 0u;
    mmio_write(SYST_CSR, SYST_CSR_CLKSOURCE | SYST_CSR_TICKINT | SYST_CSR_ENABLE);
    /* The counter reads 0 (cleared above) until its first load from RVR, and that load raises no
     * interrupt: a time read in that window says "end of ms 0", the next one, after the load,
     * "start of ms 0", a step back (board.qemu_boot failed once on it: "systick: FAIL"). Wait for
     * the load, one SysTick clock on silicon; bounded, so a dead SysTick still fails the check. */
    for (uint32_t i = 0u; i < 100000u && mmio_read(SYST_CVR) == 0u; i++) {
    }
}

/* The millisecond count and the counter value of one instant. With interrupts masked, a reload
 * that has happened but not yet been counted shows as a pending SysTick; count it here and
 * re-read the counter, which is then past the reload. */
static void sample(uint32_t *ms, uint32_t *cycles_into_ms) {
    const uint32_t primask = irq_save();
    uint32_t m = s_ms;
    uint32_t cvr = mmio_read(SYST_CVR);
    if ((mmio_read(SCB_ICSR) & SCB_ICSR_PENDSTSET) != 0u) {
        m += 1u;
        cvr = mmio_read(SYST_CVR);
    }
    irq_restore(primask);
    *ms = m;
    *cycles_into_ms = (SYSTICK_CYCLES_PER_MS - 1u) - cvr;
}

uint32_t systick_us(void) {
    uint32_t ms, cyc;
    sample(&ms, &cyc);
    /* ms * 1000 wraps modulo 2^32 exactly like the us count, so the result is continuous. */
    return ms * 1000u + (cyc * 1000u) / SYSTICK_CYCLES_PER_MS;
}

uint32_t systick_cycles(void) {
    uint32_t ms, cyc;
    sample(&ms, &cyc);
    /* Continuous modulo 2^32 only while ms * SYSTICK_CYCLES_PER_MS is: differences of two reads
     * are right while they are < 2^32 cycles apart (85.9 s at 50 MHz). */
    return ms * SYSTICK_CYCLES_PER_MS + cyc;
}
