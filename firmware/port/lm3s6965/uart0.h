/* UART0 driver for the LM3S6965: 8N1, polled transmit. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_LM3S_UART0_H
#define PFR_LM3S_UART0_H

#include <stdbool.h>
#include <stddef.h>

/* Clocks UART0 and GPIO port A, routes PA0/PA1 to it, LM3S_UART0_BAUD 8N1 with FIFOs. */
void uart0_init(void);

/* True once uart0_init() has run (the fault handler uses it to decide whether to print). */
bool uart0_ready(void);

/* Blocks while the TX FIFO is full; never drops a byte. */
void uart0_putc(char c);
void uart0_write(const char *s, size_t len);

/* Waits until the last byte has left the shift register. */
void uart0_flush(void);

#endif
