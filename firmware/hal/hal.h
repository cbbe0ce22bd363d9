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
static inline bool hal_time_before(uint32_t a, uint32_t b) { return (int32_t)(a - b) < 0; }

/* Waits up to timeout_us for one message. Returns its length (>= 0) and sets *ch, 0 with
 * *ch = HAL_CH_COUNT on timeout, or -1 on a transport error. A message longer than cap is
 * dropped and reported as -1. */
int32_t hal_recv(hal_channel_t *ch, uint8_t *buf, uint32_t cap, uint32_t timeout_us);

/* Sends one message; returns 0 or -1. */
int32_t hal_send(hal_channel_t ch, const uint8_t *buf, uint32_t len);

/* A line of text for a person (banner, fault reasons): UART0 on a board, stderr on the host. */
void hal_console(const char *line);

#endif
