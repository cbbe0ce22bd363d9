# Path generator library (pfr_path) and its benchmark (pfr-bench-path).
# SPDX-License-Identifier: MIT
add_library(pfr_path STATIC expr.cpp generate.cpp io.cpp retime.cpp shipped.cpp spec_toml.cpp)
target_include_directories(pfr_path PUBLIC ${PROJECT_SOURCE_DIR}/host/include)
target_link_libraries(pfr_path PUBLIC Eigen3::Eigen PRIVATE muparser::muparser
                      tomlplusplus::tomlplusplus pfr_io)
# Shipped paths are found by name here unless $PFR_PATHS_DIR says otherwise.
target_compile_definitions(pfr_path PRIVATE PFR_PATHS_DIR="${PROJECT_SOURCE_DIR}/paths")
pfr_cxx_target(pfr_path)

add_executable(pfr-bench-path ${PROJECT_SOURCE_DIR}/tools/bench/path_bench.cpp)
target_link_libraries(pfr-bench-path PRIVATE pfr_common pfr_path)
pfr_cxx_target(pfr-bench-path)
