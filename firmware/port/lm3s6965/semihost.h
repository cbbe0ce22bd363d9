/* ARM semihosting: just enough to end a QEMU run with a pass/fail exit status. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_LM3S_SEMIHOST_H
#define PFR_LM3S_SEMIHOST_H

#include <stdbool.h>

/* SYS_EXIT: qemu-system-arm -semihosting exits with status 0 if ok, 1 otherwise. Needs a
 * debugger or QEMU's -semihosting: on bare silicon the BKPT is a HardFault (see startup.c). */
_Noreturn void semihost_exit(bool ok);

#endif
