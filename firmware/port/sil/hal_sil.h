/* SIL-port extras beyond hal.h: take what the app sent, set the simulated clock. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_HAL_SIL_H
#define PFR_HAL_SIL_H

#include <stdint.h>

#include "hal.h"

#define HAL_SIL_OUTBOX 8u /* messages the app may send per delivered message */
#define HAL_SIL_MSG 512u  /* bytes per message */

typedef struct {
    hal_channel_t ch;
    uint32_t len;
    uint8_t data[HAL_SIL_MSG];
} hal_sil_msg_t;

/* Moves up to max sent messages (in order) into out and empties the outbox; returns how many. */
uint32_t hal_sil_take(hal_sil_msg_t *out, uint32_t max);
void hal_sil_set_time_us(uint32_t now_us);
uint32_t hal_sil_overflow(void);

#endif
