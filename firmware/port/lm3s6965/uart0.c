/* UART0 driver for the LM3S6965: 8N1, polled transmit (receive comes with the framed link). */
/* SPDX-License-Identifier: MIT */
#include "uart0.h"

#include <stdint.h>

#include "lm3s6965.h"

/* PL011 divisor clk / (16 * baud) in 1/64ths, rounded: IBRD = DIV64 / 64, FBRD = DIV64 % 64. */
#define UART0_DIV64 ((4u * LM3S_SYSCLK_HZ + LM3S_UART0_BAUD / 2u) / LM3S_UART0_BAUD)
_Static_assert(UART0_DIV64 / 64u >= 1u && UART0_DIV64 / 64u <= 0xFFFFu, "UART0 baud out of range");

static bool s_ready;

void uart0_init(void) {
    mmio_write(SYSCTL_RCGC1, mmio_read(SYSCTL_RCGC1) | SYSCTL_RCGC1_UART0);
    mmio_write(SYSCTL_RCGC2, mmio_read(SYSCTL_RCGC2) | SYSCTL_RCGC2_GPIOA);
    /* A peripheral needs a few clocks after gating on before it accepts accesses. */
    (void)mmio_read(SYSCTL_RCGC2);
    (void)mmio_read(SYSCTL_RCGC2);

    mmio_write(GPIOA_AFSEL, mmio_read(GPIOA_AFSEL) | GPIOA_UART0_PINS);
    mmio_write(GPIOA_DEN, mmio_read(GPIOA_DEN) | GPIOA_UART0_PINS);

    mmio_write(UART0_CTL, 0u);
    mmio_write(UART0_IBRD, UART0_DIV64 / 64u);
    mmio_write(UART0_FBRD, UART0_DIV64 % 64u);
    mmio_write(UART0_LCRH, UART_LCRH_WLEN8 | UART_LCRH_FEN); /* latches IBRD/FBRD */
    mmio_write(UART0_CTL, UART_CTL_UARTEN | UART_CTL_TXE | UART_CTL_RXE);
    s_ready = true;
}

bool uart0_ready(void) {
    return s_ready;
}

void uart0_putc(char c) {
    while ((mmio_read(UART0_FR) & UART_FR_TXFF) != 0u) {
    }
    mmio_write(UART0_DR, (uint32_t)(unsigned char)c);
}

void uart0_write(const char *s, size_t len) {
    for (size_t i = 0; i < len; i++) {
        uart0_putc(s[i]);
    }
}

void uart0_flush(void) {
    while ((mmio_read(UART0_FR) & UART_FR_BUSY) != 0u) {
    }
}
