# Hostile input: regression tests for what a probe of bad inputs found (issue 16), one per finding.
# SPDX-License-Identifier: MIT

# Corrupted run logs against `pfr report`: framing, counts and values, truncation, two runs.
# Label address-space-limit: each report runs under `prlimit --as` (1 GiB), where an ASan program
# cannot start (its shadow memory reserves ~15 TiB of address space), so `make sanitize` leaves
# these out; test_hostile_log_reader below reads the same corruptions in-process there.
pfr_gtest(test_hostile_log SOURCES test_hostile_log.cpp LABEL address-space-limit)
target_compile_definitions(test_hostile_log PRIVATE PFR_BIN="$<TARGET_FILE:pfr>")
add_dependencies(test_hostile_log pfr)

# The log reader in-process on corrupted logs: LogError every time, and (under LeakSanitizer in
# `make sanitize`) nothing left allocated by the failed reads.
pfr_gtest(test_hostile_log_reader SOURCES test_hostile_log_reader.cpp LIBS pfr_run)
target_compile_definitions(test_hostile_log_reader PRIVATE PFR_BIN="$<TARGET_FILE:pfr>")
add_dependencies(test_hostile_log_reader pfr)
