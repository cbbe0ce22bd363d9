# Cortex-M3 port for the TI LM3S6965: startup, linker script, SysTick, UART0 -> pfr-fw.elf.
# SPDX-License-Identifier: MIT
#
# Why this board: QEMU's lm3s6965evb is its stock Cortex-M3 machine with a UART, so the same image
# runs under `qemu-system-arm -M lm3s6965evb` in CI (tests/board) and on an LM3S6965 EVB.
# Outputs, at the top of the binary dir (the Makefile's `make firmware` reads them there):
# pfr-fw.elf, pfr-fw.bin (raw flash image from 0x0) and pfr-fw.map.

# The native build adds every firmware/port/* child (firmware/CMakeLists.txt); this port only
# makes sense with cmake/arm-none-eabi.cmake, so it adds nothing there.
if(NOT CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_PROCESSOR STREQUAL "arm")
  return()
endif()

# Firmware version in the boot banner. Default: the project's VERSION if project() sets one.
if(PROJECT_VERSION)
  set(_pfr_fw_version_default ${PROJECT_VERSION})
else()
  set(_pfr_fw_version_default 0.1.0)
endif()
set(PFR_FW_VERSION ${_pfr_fw_version_default} CACHE STRING "Firmware version printed in the banner")

add_executable(pfr_fw_lm3s6965
  startup.c main.c systick.c uart0.c semihost.c fmt.c)
target_link_libraries(pfr_fw_lm3s6965 PRIVATE pfr_fw_app)
target_compile_definitions(pfr_fw_lm3s6965 PRIVATE PFR_FW_VERSION="${PFR_FW_VERSION}")
pfr_c_target(pfr_fw_lm3s6965)

set(_pfr_ld ${CMAKE_CURRENT_SOURCE_DIR}/lm3s6965.ld)
set(_pfr_map ${CMAKE_BINARY_DIR}/pfr-fw.map)
set(_pfr_bin ${CMAKE_BINARY_DIR}/pfr-fw.bin)
# -nostartfiles: startup.c is the C runtime start (no crt0, no constructors).
target_link_options(pfr_fw_lm3s6965 PRIVATE
  -nostartfiles -T${_pfr_ld} -Wl,-Map=${_pfr_map} -Wl,--print-memory-usage)
set_target_properties(pfr_fw_lm3s6965 PROPERTIES
  OUTPUT_NAME pfr-fw
  SUFFIX .elf
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
  LINK_DEPENDS ${_pfr_ld}
  ADDITIONAL_CLEAN_FILES "${_pfr_map};${_pfr_bin}")
add_custom_command(TARGET pfr_fw_lm3s6965 POST_BUILD
  COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:pfr_fw_lm3s6965> ${_pfr_bin}
  BYPRODUCTS ${_pfr_bin} ${_pfr_map}
  COMMENT "pfr-fw.bin"
  VERBATIM)
