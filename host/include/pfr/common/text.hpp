// Untrusted text in messages: what a file or a peer supplied, made safe and short for a terminal.
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace pfr {

// TEXT with every control byte (below 0x20 but newline and tab, and 0x7f) written as \xNN, so a
// file's ESC sequences or bells never reach the terminal as such (issue 16 finding 9).
inline std::string printable(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if ((u < 0x20 && c != '\n' && c != '\t') || u == 0x7f) {
            char b[8];
            std::snprintf(b, sizeof(b), "\\x%02x", u);
            out += b;
        } else {
            out += c;
        }
    }
    return out;
}

// TEXT quoted for a message: "TEXT" when it is at most WIDTH bytes, else the WIDTH bytes around
// character POS (1-based; 0: the start) with ... where it was cut, then its length, e.g.
// "...x+x+(1..." (1200003 characters): an error in a 1.2 MB expression no longer echoes it all.
inline std::string quoted_excerpt(std::string_view text, std::size_t pos = 0,
                                  std::size_t width = 60) {
    if (text.size() <= width) {
        return "\"" + std::string(text) + "\"";
    }
    const std::size_t at = pos > 0 ? pos - 1 : 0;
    std::size_t from = at > width / 2 ? at - width / 2 : 0;
    if (from + width > text.size()) {
        from = text.size() - width;
    }
    std::string out = from > 0 ? "\"..." : "\"";
    out += text.substr(from, width);
    out += from + width < text.size() ? "...\"" : "\"";
    return out + " (" + std::to_string(text.size()) + " characters)";
}

} // namespace pfr
