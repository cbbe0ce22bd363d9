# `make bench` smoke test: every benchmark runs and reports its key (no timing is asserted).
# SPDX-License-Identifier: MIT
add_test(NAME bench.smoke
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
                 ${CMAKE_BINARY_DIR}/tests/bench-smoke.json)
set_tests_properties(bench.smoke PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
