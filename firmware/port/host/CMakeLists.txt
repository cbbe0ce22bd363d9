# The host port: pfr-mcu, the firmware app behind an LCM HAL (a simulated MCU process).
# SPDX-License-Identifier: MIT
add_executable(pfr-mcu main.c hal_host.c)
target_link_libraries(pfr-mcu PRIVATE pfr_fw_mcu PkgConfig::LCM)
pfr_c_target(pfr-mcu)
# getopt_long and clock_gettime are POSIX/GNU, not C11.
target_compile_definitions(pfr-mcu PRIVATE _GNU_SOURCE)
# --version (top-level CMakeLists.txt).
target_compile_definitions(pfr-mcu PRIVATE PFR_VERSION_STRING="${PFR_VERSION_STRING}")
