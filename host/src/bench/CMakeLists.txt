# Benchmarks run by `make bench` (tools/bench.sh merges their JSON into build/bench.json).
# SPDX-License-Identifier: MIT
add_executable(pfr-bench-sil bench_sil.cpp)
target_link_libraries(pfr-bench-sil PRIVATE pfr_run)
pfr_cxx_target(pfr-bench-sil)

add_executable(pfr-bench-lcm bench_lcm.cpp)
target_link_libraries(pfr-bench-lcm PRIVATE pfr_run)
pfr_cxx_target(pfr-bench-lcm)

add_executable(pfr-bench-merge bench_merge.cpp)
target_link_libraries(pfr-bench-merge PRIVATE pfr_common nlohmann_json::nlohmann_json)
pfr_cxx_target(pfr-bench-merge)
