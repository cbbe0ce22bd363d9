/* The port boundary: everything the firmware app needs from a board or a host process. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_HAL_H
#define PFR_HAL_H

#include <stdbool.h>
#include <stdint.h>

/* Logical message channels. On the host port each maps to an LCM channel; on a board, to a frame
 * type on the UART. Payloads are lcm-gen C encodings of lcmtypes/ in both cases. */
typedef enum {
    HAL_CH_STATE = 0,     /* plant -> MCU: sensor state for one tick */
    HAL_CH_COMMAND = 1,   /* MCU -> plant: drive command and telemetry */
    HAL_CH_CONFIG = 2,    /* host -> MCU: configuration */
    HAL_CH_WAYPOINTS = 3, /* host -> MCU: a chunk of waypoints */
    HAL_CH_STATUS = 4,    /* MCU -> host: acks, FIFO space, state, fault */
    HAL_CH_CONTROL = 5,   /* host -> MCU: start, resume, stop */
    HAL_CH_COUNT = 6
} hal_channel_t;

/* Called once before anything else. */
void hal_init(void);

/* Free-running microsecond clock; wraps. Compare only with hal_time_before(). */
uint32_t hal_time_us(void);
static inline bool hal_time_before(uint32_t a, uint32_t b) {
    return (int32_t)(a - b) < 0;
}

/* Waits up to timeout_us for one message. Returns its length (>= 0) and sets *ch, 0 with
 * *ch = HAL_CH_COUNT on timeout, or -1 on a transport error. A message longer than cap is
 * dropped and reported as -1. */
int32_t hal_recv(hal_channel_t *ch, uint8_t *buf, uint32_t cap, uint32_t timeout_us);

/* Sends one message; returns 0 or -1. */
int32_t hal_send(hal_channel_t ch, const uint8_t *buf, uint32_t len);

/* Counters of a port's serial link, for mcu_status_t; all zero on a port without framing. */
/* The reasons of firmware/link/link.h, in its order: crc, cobs, too long, too short, channel. */
#define HAL_LINK_BAD_REASONS 5u
typedef struct {
    uint32_t bad[HAL_LINK_BAD_REASONS]; /* frames dropped by reason */
    uint32_t rx_lost;                   /* bytes lost before framing (RX ring full, line errors) */
} hal_link_stats_t;
void hal_link_stats(hal_link_stats_t *out);

/* A free-running cycle counter (wraps at 2^32) counting hal_cycles_hz() per second, to time the
 * control tick on the target; hal_cycles_hz() == 0: the port has none (the tick is not timed). */
uint32_t hal_cycles(void);
uint32_t hal_cycles_hz(void);
/* Masks interrupts around a timed section, so its count is its own (no interrupt service in it)
 * and, under QEMU -icount, the same on every run; returns the state for hal_irq_restore. A
 * board's interrupts only wait: the UART FIFO holds 16 bytes (1.4 ms at 115200 baud) and a
 * pending SysTick is counted by the clock. No-ops on the host ports. */
uint32_t hal_irq_save(void);
void hal_irq_restore(uint32_t state);

/* A line of text for a person (banner, fault reasons): UART0 on a board, stderr on the host. */
void hal_console(const char *line);

#endif
