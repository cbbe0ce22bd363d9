# Firmware app: the MCU main loop and the built-in self-check, above the core, below the ports.
# SPDX-License-Identifier: MIT
add_library(pfr_fw_app STATIC selftest.c)
target_include_directories(pfr_fw_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/firmware/hal)
target_link_libraries(pfr_fw_app PUBLIC pfr_fw_core)
pfr_c_target(pfr_fw_app)
