/* The LM3S6965's system clock: the PLL at LM3S_SYSCLK_HZ. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_LM3S_CLOCK_H
#define PFR_LM3S_CLOCK_H

#include <stdbool.h>

/* Runs the core from the PLL at LM3S_SYSCLK_HZ (datasheet "PLL Frequency Configuration": bypass,
 * crystal and PLL on, divider, wait for lock, then through the PLL). Returns false when the PLL
 * did not lock within a bounded wait: the core then stays on the crystal, and every time and
 * baud rate is off by LM3S_SYSCLK_HZ / crystal. Call first, before SysTick and the UART. */
bool clock_init(void);

#endif
