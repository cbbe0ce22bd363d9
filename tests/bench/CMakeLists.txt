# `make bench` smoke test: every benchmark runs and reports its key (no timing is asserted).
# SPDX-License-Identifier: MIT
add_test(NAME bench.smoke
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
                 ${CMAKE_BINARY_DIR}/tests/bench-smoke.json)
set_tests_properties(bench.smoke PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)

# Instructions per tick on x86 under callgrind (tools/callgrind-counts.py), bounded.
add_test(NAME bench.instruction_counts
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/instruction_counts.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(bench.instruction_counts PROPERTIES TIMEOUT 300 LABELS instruction-count)
