# Sweep tests: the grid and shard arithmetic, merge's refusals (in-process), and `pfr sweep` end
# to end: results independent of --jobs and of sharding, rows equal to `pfr run`, the thesis'
# completion law, failed runs as rows, bad input exit 2 with nothing written.
# SPDX-License-Identifier: MIT
pfr_gtest(test_sweep SOURCES sweep_test.cpp LIBS pfr_run)
target_compile_definitions(test_sweep PRIVATE PFR_BIN="$<TARGET_FILE:pfr>")
add_dependencies(test_sweep pfr)

# GNU parallel driving three shards, merged: the same bytes as one run (README's recipe).
add_test(NAME SweepShards.GnuParallelThreeShardsMergeToTheSameBytes
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/shards_parallel.sh $<TARGET_FILE:pfr>)
set_tests_properties(SweepShards.GnuParallelThreeShardsMergeToTheSameBytes PROPERTIES TIMEOUT 120)
