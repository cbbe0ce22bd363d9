/* Host-port extras beyond hal.h: options set before hal_init (LCM URL, test-only fault injection).
 */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_HAL_HOST_H
#define PFR_HAL_HOST_H

#include <stdint.h>

#include "hal.h"

typedef struct {
    const char *lcm_url; /* NULL: LCM's default (udpm://239.255.76.67:7667) */
    double drop_prob;    /* test only: drop each received and each sent message with this chance */
    double dup_prob;     /* test only: deliver / send each message twice with this chance */
    uint64_t seed;       /* seed of the fault-injection sequence */
} hal_host_options_t;

void hal_host_set_options(const hal_host_options_t *opt);
void hal_host_counters(uint32_t *dropped, uint32_t *duplicated, uint32_t *overflow);

#endif
