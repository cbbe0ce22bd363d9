# Host common: fixed-point conversions and small shared helpers (header-only for now).
# SPDX-License-Identifier: MIT
add_library(pfr_common INTERFACE)
target_include_directories(pfr_common INTERFACE ${PROJECT_SOURCE_DIR}/host/include)
target_link_libraries(pfr_common INTERFACE pfr_fw_core)
# The version string of --version (top-level CMakeLists.txt).
target_compile_definitions(pfr_common INTERFACE PFR_VERSION_STRING="${PFR_VERSION_STRING}")
