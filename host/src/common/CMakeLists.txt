# Host common: fixed-point conversions and small shared helpers (header-only, pfr_common), and the
# one writer of output files (pfr_io: whole or not at all, devices and FIFOs written through).
# SPDX-License-Identifier: MIT
add_library(pfr_common INTERFACE)
target_include_directories(pfr_common INTERFACE ${PROJECT_SOURCE_DIR}/host/include)
target_link_libraries(pfr_common INTERFACE pfr_fw_core)
# The version string of --version (top-level CMakeLists.txt).
target_compile_definitions(pfr_common INTERFACE PFR_VERSION_STRING="${PFR_VERSION_STRING}")

add_library(pfr_io STATIC atomic_write.cpp)
target_include_directories(pfr_io PUBLIC ${PROJECT_SOURCE_DIR}/host/include)
pfr_cxx_target(pfr_io)
