# The sanitizer build (issue 16 finding 8, `make sanitize`): LCM's handler-method dispatch survives
# it (in every build: the 20-line reproduction of the GCC vptr miscompilation that crashed
# pfr-plant), and with PFR_SANITIZE the build is instrumented where it must be (firmware
# included, the Cortex-M3 images not) and a finding of each sanitizer fails the process.
# SPDX-License-Identifier: MIT
add_executable(pfr-test-lcm-handler-method lcm_handler_method.cpp)
target_link_libraries(pfr-test-lcm-handler-method PRIVATE pfr_lcmtypes_cpp)
set_target_properties(pfr-test-lcm-handler-method PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
pfr_cxx_target(pfr-test-lcm-handler-method)
add_test(NAME sanitize.lcm_handler_method
  COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run $<TARGET_FILE:pfr-test-lcm-handler-method>)
set_tests_properties(sanitize.lcm_handler_method PROPERTIES TIMEOUT 60 LABELS sanitize)

if(NOT PFR_SANITIZE)
  return()
endif()

add_executable(pfr-test-sanitize-fatal fatal.c)
set_target_properties(pfr-test-sanitize-fatal PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
pfr_c_target(pfr-test-sanitize-fatal)
# MODE, then what the report must say. The process must fail with it, and never get past it.
set(_fatal_check [=[out=$("$0" "$1" 2>&1); rc=$?; printf '%s\n' "$out";
  [ "$rc" -ne 0 ] || { echo "FAIL: exit status 0 after a $1 finding"; exit 1; };
  printf '%s\n' "$out" | grep -q "$2" || { echo "FAIL: no '$2' in the output"; exit 1; };
  if [ "$1" != leak ] && printf '%s\n' "$out" | grep -q survived; then
    echo "FAIL: the $1 finding did not stop the process"; exit 1; fi]=])
foreach(m "ubsan|runtime error: signed integer overflow" "asan|heap-buffer-overflow"
          "leak|detected memory leaks")
  string(REPLACE "|" ";" _m "${m}")
  list(GET _m 0 _mode)
  list(GET _m 1 _report)
  add_test(NAME sanitize.${_mode}_is_fatal
    COMMAND sh -c "${_fatal_check}" $<TARGET_FILE:pfr-test-sanitize-fatal> ${_mode} ${_report})
  set_tests_properties(sanitize.${_mode}_is_fatal PROPERTIES TIMEOUT 60 LABELS sanitize)
endforeach()

# What the HIL, PIL and firmware tests run: the programs and the firmware's libraries.
find_program(PFR_ARM_NM arm-none-eabi-nm)
add_test(NAME sanitize.instrumented
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/instrumented.sh ${CMAKE_NM} "${PFR_ARM_NM}" --
          $<TARGET_FILE:pfr> $<TARGET_FILE:pfr-plant> $<TARGET_FILE:pfr-mcu> $<TARGET_FILE:pfr-pil>
          $<TARGET_FILE:pfr_fw_core> $<TARGET_FILE:pfr_fw_link> $<TARGET_FILE:pfr_fw_app>
          $<TARGET_FILE:pfr_fw_mcu> $<TARGET_FILE:pfr_fw_sil> $<TARGET_FILE:pfr_lcmtypes_c> --
          ${PFR_BOARD_ELF} ${PFR_PIL_APP_ELF} ${PFR_LINK_ECHO_ELF})
set_tests_properties(sanitize.instrumented PROPERTIES TIMEOUT 60 LABELS sanitize)
