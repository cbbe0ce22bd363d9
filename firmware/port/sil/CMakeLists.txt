# The SIL port: the firmware app with an in-process mailbox HAL, linked into host programs.
# SPDX-License-Identifier: MIT
add_library(pfr_fw_sil STATIC hal_sil.c)
target_include_directories(pfr_fw_sil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pfr_fw_sil PUBLIC pfr_fw_mcu)
pfr_c_target(pfr_fw_sil)
