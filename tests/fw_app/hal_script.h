/* A scripted HAL for the app's branch tests (tests/fw_app): hal_recv plays a queue of results,
 * the clock is what each result says, the cycle counter plays a list of readings, the link
 * counters are what the test sets; hal_send and hal_console are recorded. app_run never
 * returns: hal_script_run runs it until hal_recv finds the queue empty, then leaves it by
 * longjmp (app_run holds no resource a longjmp would leak). */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_TESTS_HAL_SCRIPT_H
#define PFR_TESTS_HAL_SCRIPT_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" { /* app.h and hal.h are C headers without their own guard */
#endif

#include "app.h"
#include "hal.h"

#define HAL_SCRIPT_STEPS 32u
#define HAL_SCRIPT_SENT 32u
#define HAL_SCRIPT_MSG 512u

typedef struct {
    hal_channel_t ch;
    uint32_t len;
    uint8_t data[HAL_SCRIPT_MSG];
} hal_script_msg_t;

/* Empties the script, the records, the readings and the link counters; the clock reads 0. */
void hal_script_reset(void);
/* Queues one hal_recv result: n (a length, 0 for a timeout, -1 for an error), its channel and
 * bytes (len <= HAL_SCRIPT_MSG), and the clock after it. */
void hal_script_recv(int32_t n, hal_channel_t ch, const uint8_t *data, uint32_t len,
                     uint32_t now_us);
void hal_script_set_time_us(uint32_t now_us);
/* hal_cycles returns these in turn, then the last one again; hal_cycles_hz returns hz. */
void hal_script_cycles(const uint32_t *readings, uint32_t n, uint32_t hz);
void hal_script_link_stats(const hal_link_stats_t *ls);
/* Runs app_run(a) until the queue is empty; returns how many hal_recv results it took. */
uint32_t hal_script_run(app_t *a);
/* What the app sent since the last reset or take (in order), and the console lines. */
uint32_t hal_script_take(hal_script_msg_t *out, uint32_t max);
uint32_t hal_script_console_lines(void);
/* hal_irq_save calls minus hal_irq_restore calls (0 when every timed section was closed). */
int32_t hal_script_irq_depth(void);

#ifdef __cplusplus
}
#endif

#endif
