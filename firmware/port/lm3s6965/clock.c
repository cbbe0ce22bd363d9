/* The PLL set-up of the LM3S6965 datasheet, "Initialization and Configuration" of the clock. */
/* SPDX-License-Identifier: MIT */
#include "clock.h"

#include "lm3s6965.h"

bool clock_init(void) {
    uint32_t rcc = mmio_read(SYSCTL_RCC);
    /* 1. Run from the raw oscillator while the PLL is changed, without the divider. */
    rcc = (rcc | SYSCTL_RCC_BYPASS) & ~SYSCTL_RCC_USESYSDIV;
    mmio_write(SYSCTL_RCC, rcc);
    /* 2. Main oscillator with its crystal; PLL powered and its output on. Clear a stale lock
     * flag first, so the wait below sees this lock. */
    mmio_write(SYSCTL_MISC, SYSCTL_RIS_PLLLRIS);
    rcc &= ~(SYSCTL_RCC_MOSCDIS | SYSCTL_RCC_OSCSRC_MASK | SYSCTL_RCC_XTAL_MASK | SYSCTL_RCC_PWRDN |
             SYSCTL_RCC_OEN);
    rcc |= LM3S_RCC_XTAL << SYSCTL_RCC_XTAL_SHIFT;
    mmio_write(SYSCTL_RCC, rcc);
    /* 3. The divider. */
    rcc = (rcc & ~SYSCTL_RCC_SYSDIV_MASK) | (LM3S_RCC_SYSDIV << SYSCTL_RCC_SYSDIV_SHIFT) |
          SYSCTL_RCC_USESYSDIV;
    mmio_write(SYSCTL_RCC, rcc);
    /* 4. Lock takes at most 0.5 ms on silicon (datasheet TREADY); the bound is many times that
     * even at 50 MHz, so a dead PLL fails instead of hanging. */
    bool locked = false;
    for (uint32_t i = 0u; i < 1000000u && !locked; i++) {
        locked = (mmio_read(SYSCTL_RIS) & SYSCTL_RIS_PLLLRIS) != 0u;
    }
    /* 5. Through the PLL; without a lock, on the crystal undivided. */
    mmio_write(SYSCTL_RCC, locked ? (rcc & ~SYSCTL_RCC_BYPASS) : (rcc & ~SYSCTL_RCC_USESYSDIV));
    return locked;
}
