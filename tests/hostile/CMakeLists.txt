# Hostile input: regression tests for what a probe of bad inputs found (issue 16), one per finding.
# SPDX-License-Identifier: MIT

# Corrupted run logs against `pfr report`: framing, counts and values, truncation, two runs.
pfr_gtest(test_hostile_log SOURCES test_hostile_log.cpp)
target_compile_definitions(test_hostile_log PRIVATE PFR_BIN="$<TARGET_FILE:pfr>")
add_dependencies(test_hostile_log pfr)
