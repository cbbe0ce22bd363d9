/* ARM semihosting: SYS_EXIT, the only call the port makes (output goes through UART0). */
/* SPDX-License-Identifier: MIT */
#include "semihost.h"

#include <stdint.h>

/* Operation numbers and reason codes, "Semihosting for AArch32 and AArch64" (ARM IHI 0033). */
enum {
    SEMIHOST_SYS_EXIT = 0x18,
    ADP_STOPPED_RUNTIME_ERROR_UNKNOWN = 0x20023, /* QEMU exits with status 1 */
    ADP_STOPPED_APPLICATION_EXIT = 0x20026,      /* QEMU exits with status 0 */
};

_Noreturn void semihost_exit(bool ok) {
    /* On AArch32, SYS_EXIT takes the reason code itself in r1, not a parameter block. */
    register uint32_t r0 __asm__("r0") = (uint32_t)SEMIHOST_SYS_EXIT;
    register uint32_t r1 __asm__("r1") =
        ok ? (uint32_t)ADP_STOPPED_APPLICATION_EXIT : (uint32_t)ADP_STOPPED_RUNTIME_ERROR_UNKNOWN;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    for (;;) { /* a debugger that resumes us: stay here */
    }
}
