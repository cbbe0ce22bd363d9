# Benchmarks run by `make bench` (tools/bench.sh merges their JSON into build/bench.json).
# SPDX-License-Identifier: MIT
add_executable(pfr-bench-sil bench_sil.cpp)
target_link_libraries(pfr-bench-sil PRIVATE pfr_run)
pfr_cxx_target(pfr-bench-sil)
