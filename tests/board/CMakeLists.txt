# Board tests: boot the Cortex-M3 image under QEMU, check it links no float helper, fits its size
# budget, and prints the same self-check command hash as the host build of the same code.
# SPDX-License-Identifier: MIT
#
# The image comes from the separate cross build (`make firmware` -> build/arm/pfr-fw.elf), which
# `make test` runs before ctest. A missing image fails these tests with that hint; never a skip.
add_executable(pfr_board_native_selftest native_selftest.c)
target_link_libraries(pfr_board_native_selftest PRIVATE pfr_fw_app)
set_target_properties(pfr_board_native_selftest PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
pfr_c_target(pfr_board_native_selftest)

set(PFR_BOARD_ELF ${CMAKE_BINARY_DIR}/arm/pfr-fw.elf CACHE FILEPATH
  "Cortex-M3 image the board tests run (built by `make firmware`)")
# Tools are looked up here but a missing one is reported by the test, not at configure time, so a
# host without the cross toolchain still configures and builds everything else.
find_program(PFR_QEMU_SYSTEM_ARM qemu-system-arm)
find_program(PFR_ARM_NM arm-none-eabi-nm)
find_program(PFR_ARM_SIZE arm-none-eabi-size)

set(_board_sh ${CMAKE_CURRENT_SOURCE_DIR}/board_test.sh)
set(_board_env
  PFR_BOARD_ELF=${PFR_BOARD_ELF}
  PFR_QEMU=${PFR_QEMU_SYSTEM_ARM}
  PFR_NM=${PFR_ARM_NM}
  PFR_SIZE=${PFR_ARM_SIZE})

add_test(NAME board.qemu_boot COMMAND sh ${_board_sh} boot)
add_test(NAME board.no_float_symbols COMMAND sh ${_board_sh} nofloat)
add_test(NAME board.size_budget COMMAND sh ${_board_sh} size)
add_test(NAME board.ctl_hash_matches_native
  COMMAND sh ${_board_sh} match $<TARGET_FILE:pfr_board_native_selftest>)
set_tests_properties(board.qemu_boot board.no_float_symbols board.size_budget
  board.ctl_hash_matches_native PROPERTIES ENVIRONMENT "${_board_env}" TIMEOUT 60)
