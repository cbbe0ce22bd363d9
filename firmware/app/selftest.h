/* Built-in self-check shared by every port: fixed-point checks and a fixed closed-loop scenario. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_SELFTEST_H
#define PFR_SELFTEST_H

#include <stdint.h>

/* Runs a table of fixed-point operations against values worked out by hand (in the .c, each with
 * its derivation). Returns the number of mismatches: 0 means pass. */
uint32_t selftest_fix(void);

/* Runs the controller with the default configuration against an integer double-integrator plant
 * for a fixed waypoint list and returns the FNV-1a 32-bit hash of every command voltage, in order.
 * Integer-only, so every port (host, Cortex-M3) must print the same value. */
uint32_t selftest_ctl_hash(uint32_t *ticks_run);

#endif
