/* LM3S6965 and Cortex-M3 core registers used by this port; private to firmware/port/lm3s6965. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_LM3S6965_H
#define PFR_LM3S6965_H

#include <stdint.h>

/* System clock in Hz: 50 MHz, the LM3S6965's maximum, which clock.c sets up from the PLL (400 MHz
 * VCO / 2 / SYSDIV 4) on the EVB's 8 MHz crystal. QEMU's lm3s6965evb derives its clock from the
 * same RCC SYSDIV field (200 MHz / (SYSDIV + 1)), so it runs at exactly 50 MHz too. Must be a
 * multiple of 1000; change LM3S_RCC_SYSDIV with it. */
#ifndef LM3S_SYSCLK_HZ
#define LM3S_SYSCLK_HZ 50000000u
#endif
/* RCC.SYSDIV for LM3S_SYSCLK_HZ: divide the 200 MHz PLL output by SYSDIV + 1. */
#ifndef LM3S_RCC_SYSDIV
#define LM3S_RCC_SYSDIV 3u
#endif
_Static_assert(200000000u / (LM3S_RCC_SYSDIV + 1u) == LM3S_SYSCLK_HZ,
               "LM3S_SYSCLK_HZ must be 200 MHz / (LM3S_RCC_SYSDIV + 1)");
/* RCC.XTAL code of the crystal on the main oscillator (datasheet, RCC register): 0xE = 8 MHz, the
 * LM3S6965 EVB's. */
#ifndef LM3S_RCC_XTAL
#define LM3S_RCC_XTAL 0xEu
#endif

/* UART0 line rate in baud. Default 115200; QEMU ignores it. */
#ifndef LM3S_UART0_BAUD
#define LM3S_UART0_BAUD 115200u
#endif

static inline void mmio_write(uint32_t addr, uint32_t v) {
    *(volatile uint32_t *)(uintptr_t)addr = v;
}
static inline uint32_t mmio_read(uint32_t addr) {
    return *(volatile const uint32_t *)(uintptr_t)addr;
}

/* Cortex-M3 System Control Space (ARMv7-M ARM B3.2, B3.3). */
#define SYST_CSR 0xE000E010u /* SysTick control and status */
#define SYST_CSR_ENABLE (1u << 0)
#define SYST_CSR_TICKINT (1u << 1)
#define SYST_CSR_CLKSOURCE (1u << 2) /* 1: processor clock */
#define SYST_RVR 0xE000E014u         /* reload value, 24 bits */
#define SYST_CVR 0xE000E018u         /* current value, counts down */
#define SCB_ICSR 0xE000ED04u
#define SCB_ICSR_PENDSTSET (1u << 26)
#define SCB_ICSR_VECTACTIVE_MASK 0x1FFu
#define NVIC_ISER0 0xE000E100u /* interrupt set-enable, IRQs 0..31: write 1 to enable */
#define NVIC_ICER0 0xE000E180u /* interrupt clear-enable, IRQs 0..31: write 1 to disable */

/* Interrupt numbers (LM3S6965 datasheet, "Interrupts" table). */
#define LM3S_IRQ_UART0 5u

/* System control (LM3S6965 datasheet, System Control chapter). */
#define SYSCTL_RCGC1 0x400FE104u /* run-mode clock gating 1 */
#define SYSCTL_RCGC1_UART0 (1u << 0)
#define SYSCTL_RCGC2 0x400FE108u /* run-mode clock gating 2 */
#define SYSCTL_RCGC2_GPIOA (1u << 0)

#define SYSCTL_RIS 0x400FE050u       /* raw interrupt status */
#define SYSCTL_RIS_PLLLRIS (1u << 6) /* the PLL has locked */
#define SYSCTL_MISC 0x400FE058u      /* masked interrupt status and clear: write 1 to clear */
#define SYSCTL_RCC 0x400FE060u       /* run-mode clock configuration */
#define SYSCTL_RCC_MOSCDIS (1u << 0)
#define SYSCTL_RCC_OSCSRC_MASK (3u << 4) /* 0: main oscillator */
#define SYSCTL_RCC_XTAL_SHIFT 6u
#define SYSCTL_RCC_XTAL_MASK (0xFu << 6)
#define SYSCTL_RCC_BYPASS (1u << 11)
#define SYSCTL_RCC_OEN (1u << 12)   /* 1: PLL output disabled */
#define SYSCTL_RCC_PWRDN (1u << 13) /* 1: PLL powered down */
#define SYSCTL_RCC_USESYSDIV (1u << 22)
#define SYSCTL_RCC_SYSDIV_SHIFT 23u
#define SYSCTL_RCC_SYSDIV_MASK (0xFu << 23)

/* GPIO port A: PA0 = U0Rx, PA1 = U0Tx as the alternate function. */
#define GPIOA_AFSEL 0x40004420u
#define GPIOA_DEN 0x4000451Cu
#define GPIOA_UART0_PINS 0x3u

/* UART0, ARM PrimeCell PL011-compatible. */
#define UART0_DR 0x4000C000u
#define UART_DR_ERRORS (0xFu << 8) /* OE, BE, PE, FE of the byte read with them */
#define UART0_FR 0x4000C018u
#define UART_FR_BUSY (1u << 3)
#define UART_FR_RXFE (1u << 4)
#define UART_FR_TXFF (1u << 5)
#define UART0_IBRD 0x4000C024u
#define UART0_FBRD 0x4000C028u
#define UART0_LCRH 0x4000C02Cu
#define UART_LCRH_FEN (1u << 4)
#define UART_LCRH_WLEN8 (3u << 5)
#define UART0_CTL 0x4000C030u
#define UART_CTL_UARTEN (1u << 0)
#define UART_CTL_TXE (1u << 8)
#define UART_CTL_RXE (1u << 9)
#define UART0_IFLS 0x4000C034u      /* FIFO interrupt levels */
#define UART_IFLS_RX_HALF (2u << 3) /* RX interrupt at >= 8 of 16 bytes */
#define UART_IFLS_TX_HALF (2u << 0) /* TX interrupt at <= 8 of 16 bytes */
#define UART0_IM 0x4000C038u        /* interrupt mask: 1 = enabled */
#define UART0_MIS 0x4000C040u       /* masked interrupt status */
#define UART0_ICR 0x4000C044u       /* interrupt clear: write 1 to clear */
#define UART_INT_RX (1u << 4)       /* RX FIFO reached its level */
#define UART_INT_TX (1u << 5)       /* TX FIFO fell to its level */
#define UART_INT_RT (1u << 6)       /* RX timeout: bytes below the level, line idle 32 bits */

/* PRIMASK: mask every configurable interrupt around a few instructions; returns the old state. */
static inline uint32_t irq_save(void) {
    uint32_t primask;
    __asm__ volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
    return primask;
}

static inline void irq_restore(uint32_t primask) {
    __asm__ volatile("msr primask, %0" ::"r"(primask) : "memory");
}

#endif
