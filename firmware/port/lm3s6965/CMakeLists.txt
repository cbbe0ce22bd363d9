# Cortex-M3 port for the TI LM3S6965: startup, linker script, SysTick, UART0 -> pfr-fw.elf.
# SPDX-License-Identifier: MIT
#
# Why this board: QEMU's lm3s6965evb is its stock Cortex-M3 machine with a UART, so the same image
# runs under `qemu-system-arm -M lm3s6965evb` in CI (tests/board) and on an LM3S6965 EVB.
# Outputs, at the top of the binary dir (the Makefile's `make firmware` reads them there):
# pfr-fw.elf, pfr-fw.bin (raw flash image from 0x0) and pfr-fw.map; the same three for
# pfr-fw-echo, the link test image, and pfr-fw-app, the MCU app on the link (tests/pil, pfr-pil).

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

set(_pfr_ld ${CMAKE_CURRENT_SOURCE_DIR}/lm3s6965.ld)
# One image from the port sources: pfr_fw_image(target output-name [compile definitions...]).
# -nostartfiles: startup.c is the C runtime start (no crt0, no constructors).
function(pfr_fw_image tgt out)
  set(map ${CMAKE_BINARY_DIR}/${out}.map)
  set(bin ${CMAKE_BINARY_DIR}/${out}.bin)
  add_executable(${tgt} startup.c main.c clock.c systick.c uart0.c semihost.c fmt.c)
  target_link_libraries(${tgt} PRIVATE pfr_fw_app pfr_fw_link)
  target_compile_definitions(${tgt} PRIVATE PFR_FW_VERSION="${PFR_FW_VERSION}" ${ARGN})
  pfr_c_target(${tgt})
  target_link_options(${tgt} PRIVATE
    -nostartfiles -T${_pfr_ld} -Wl,-Map=${map} -Wl,--print-memory-usage)
  set_target_properties(${tgt} PROPERTIES
    OUTPUT_NAME ${out}
    SUFFIX .elf
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
    LINK_DEPENDS ${_pfr_ld}
    ADDITIONAL_CLEAN_FILES "${map};${bin}")
  add_custom_command(TARGET ${tgt} POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${tgt}> ${bin}
    BYPRODUCTS ${bin} ${map}
    COMMENT "${out}.bin"
    VERBATIM)
endfunction()

# The image: boot self-check (tests/board); the link is in it but idle.
pfr_fw_image(pfr_fw_lm3s6965 pfr-fw)
# The link echo image (main.c PFR_FW_ECHO): frames in, the same frames out (tests/link).
pfr_fw_image(pfr_fw_lm3s6965_echo pfr-fw-echo PFR_FW_ECHO=1)
# The MCU app image (main.c PFR_FW_APP): firmware/app's app_run over the framed UART0 link, the
# board end of pfr-pil (host/src/pil, tests/pil). Needs the lcm-gen C of the MCU's messages,
# which firmware/CMakeLists.txt generates for this build from lcmtypes/.
pfr_fw_image(pfr_fw_lm3s6965_app pfr-fw-app PFR_FW_APP=1)
target_link_libraries(pfr_fw_lm3s6965_app PRIVATE pfr_fw_mcu)
