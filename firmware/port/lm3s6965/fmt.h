/* Tiny integer-to-text formatting for console lines, so the image needs no printf. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_LM3S_FMT_H
#define PFR_LM3S_FMT_H

#include <stddef.h>
#include <stdint.h>

/* A bounded line under construction. Appends past the capacity are dropped (the line is cut,
 * never overrun); text is always NUL-terminated. */
#define FMT_LINE_CAP 96u /* bytes including the NUL; longest line today is ~45 */
typedef struct {
    char text[FMT_LINE_CAP];
    size_t len;
} fmt_line_t;

void fmt_init(fmt_line_t *l);
void fmt_str(fmt_line_t *l, const char *s);
/* Unsigned decimal, no padding ("%u"). */
void fmt_u32(fmt_line_t *l, uint32_t v);
/* The low `digits` (1..8) hex digits of v, lower case, zero-padded, no prefix ("%08x" for 8). */
void fmt_hex(fmt_line_t *l, uint32_t v, unsigned digits);

#endif
