# Firmware app: the MCU application above the core and below the ports, and the built-in self-check.
# SPDX-License-Identifier: MIT
add_library(pfr_fw_app STATIC selftest.c)
target_include_directories(pfr_fw_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/firmware/hal)
target_link_libraries(pfr_fw_app PUBLIC pfr_fw_core)
pfr_c_target(pfr_fw_app)

# The message-handling application needs the lcm-gen C encoding (generated in the native build).
if(TARGET pfr_lcmtypes_c)
  add_library(pfr_fw_mcu STATIC app.c)
  target_include_directories(pfr_fw_mcu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/firmware/hal)
  target_link_libraries(pfr_fw_mcu PUBLIC pfr_fw_core pfr_lcmtypes_c)
  pfr_c_target(pfr_fw_mcu)
endif()
