/* Tiny integer-to-text formatting for console lines, so the image needs no printf. */
/* SPDX-License-Identifier: MIT */
#include "fmt.h"

static void fmt_putc(fmt_line_t *l, char c) {
    if (l->len + 1u < FMT_LINE_CAP) {
        l->text[l->len] = c;
        l->len++;
        l->text[l->len] = '\0';
    }
}

void fmt_init(fmt_line_t *l) {
    l->len = 0u;
    l->text[0] = '\0';
}

void fmt_str(fmt_line_t *l, const char *s) {
    while (*s != '\0') {
        fmt_putc(l, *s);
        s++;
    }
}

void fmt_u32(fmt_line_t *l, uint32_t v) {
    char digits[10]; /* UINT32_MAX has 10 decimal digits */
    unsigned n = 0u;
    do {
        digits[n] = (char)('0' + (char)(v % 10u));
        n++;
        v /= 10u;
    } while (v != 0u);
    while (n > 0u) {
        n--;
        fmt_putc(l, digits[n]);
    }
}

void fmt_hex(fmt_line_t *l, uint32_t v, unsigned digits) {
    static const char hex[] = "0123456789abcdef";
    if (digits < 1u) {
        digits = 1u;
    }
    if (digits > 8u) {
        digits = 8u;
    }
    for (unsigned i = digits; i > 0u; i--) {
        fmt_putc(l, hex[(v >> (4u * (i - 1u))) & 0xFu]);
    }
}
