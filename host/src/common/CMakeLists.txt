# Host common: fixed-point conversions and small shared helpers (header-only for now).
# SPDX-License-Identifier: MIT
add_library(pfr_common INTERFACE)
target_include_directories(pfr_common INTERFACE ${PROJECT_SOURCE_DIR}/host/include)
target_link_libraries(pfr_common INTERFACE pfr_fw_core)
