/* Each mode commits one deliberate finding, in C compiled like the firmware: the sanitized build
 * must end the process with a non-zero status and the sanitizer's report, so that a finding in
 * any test fails it (UBSan does not recover: -fno-sanitize-recover=all). Built with PFR_SANITIZE.
 * SPDX-License-Identifier: MIT */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Volatile, so that the compiler can neither fold the finding away nor warn of it. */
static volatile int32_t big = INT32_MAX;
static volatile size_t block = 8; /* unknown to the compiler: ASan, not UBSan's object-size */

/* Allocates and drops the only pointer to the block: a leak once it returns. */
static __attribute__((noinline)) void leak(void) {
    char *volatile p = malloc(64);
    if (p != NULL) {
        p[0] = 1;
    }
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s ubsan|asan|leak\n", argv[0]);
        return 2;
    }
    if (strcmp(argv[1], "ubsan") == 0) {
        const int32_t r = big + 1; /* signed overflow */
        printf("survived ubsan (%d)\n", (int)r);
        return 0;
    }
    if (strcmp(argv[1], "asan") == 0) {
        char *p = malloc(block);
        if (p == NULL) {
            return 2;
        }
        ((volatile char *)p)[block] = 1; /* heap-buffer-overflow (volatile: not a dead store) */
        free(p);
        printf("survived asan\n");
        return 0;
    }
    if (strcmp(argv[1], "leak") == 0) {
        leak();
        printf("survived leak (until exit)\n");
        return 0;
    }
    fprintf(stderr, "%s: unknown mode %s\n", argv[0], argv[1]);
    return 2;
}
