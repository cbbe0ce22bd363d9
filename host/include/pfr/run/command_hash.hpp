// The run's command hash: FNV-1a 64 over every applied command's voltages (raw Q15.16,
// little-endian), in tick order. The plant computes it while running, read_log from the log.
// SPDX-License-Identifier: MIT
#pragma once

#include <cinttypes>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace pfr::run {

inline constexpr uint64_t kCommandHashInit = 1469598103934665603ull; // FNV-1a 64 offset basis

// Folds one command's three voltages into h.
inline uint64_t command_hash_add(uint64_t h, const int32_t volt[3]) {
    constexpr uint64_t prime = 1099511628211ull;
    for (int j = 0; j < 3; j++) {
        const auto u = static_cast<uint32_t>(volt[j]);
        h = (h ^ (u & 0xFFu)) * prime;
        h = (h ^ ((u >> 8) & 0xFFu)) * prime;
        h = (h ^ ((u >> 16) & 0xFFu)) * prime;
        h = (h ^ (u >> 24)) * prime;
    }
    return h;
}

// Folds n bytes into h (FNV-1a 64): run_end_t's log_hash.
inline uint64_t fnv1a_add(uint64_t h, const uint8_t *p, size_t n) {
    constexpr uint64_t prime = 1099511628211ull;
    for (size_t i = 0; i < n; i++) {
        h = (h ^ p[i]) * prime;
    }
    return h;
}

// "0x" + 16 hex digits: how summaries, messages and the log reader write a hash.
inline std::string hash_hex(uint64_t h) {
    char b[24];
    std::snprintf(b, sizeof(b), "0x%016" PRIx64, h);
    return b;
}

} // namespace pfr::run
