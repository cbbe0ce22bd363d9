/* Host build of the board's self-check lines, to compare with the Cortex-M3 image under QEMU. */
/* SPDX-License-Identifier: MIT */
#include <inttypes.h>
#include <stdio.h>

#include "selftest.h"

int main(void) {
    const uint32_t fix_failures = selftest_fix();
    if (fix_failures == 0u) {
        printf("selftest fix: PASS\n");
    } else {
        printf("selftest fix: FAIL %" PRIu32 "\n", fix_failures);
    }
    /* The board formats this line by hand (firmware/port/lm3s6965/main.c); printf here is the
     * independent reference for that formatting as well as for the hash. */
    uint32_t ticks = 0u;
    const uint32_t hash = selftest_ctl_hash(&ticks);
    printf("selftest ctl: hash=0x%08" PRIx32 " ticks=%" PRIu32 "\n", hash, ticks);
    return fix_failures == 0u ? 0 : 1;
}
