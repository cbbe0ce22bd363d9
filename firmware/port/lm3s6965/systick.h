/* SysTick as a free-running microsecond clock for hal_time_us(). */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_LM3S_SYSTICK_H
#define PFR_LM3S_SYSTICK_H

#include <stdint.h>

/* Starts a 1 kHz SysTick interrupt from the processor clock (LM3S_SYSCLK_HZ). */
void systick_init(void);

/* Microseconds since systick_init(); wraps every 2^32 us (71.6 min). */
uint32_t systick_us(void);

/* Processor clock cycles since systick_init(), modulo 2^32 (see systick.c for the range). */
uint32_t systick_cycles(void);

#endif
