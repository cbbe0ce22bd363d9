# libFuzzer targets for every parser of untrusted bytes (README.md here). Only with -DPFR_FUZZ=ON,
# in a clang build directory of its own (`make fuzz`, and `make test`'s fuzz smoke, configure
# build/clang-fuzz so): there the libraries the fuzzers exercise are compiled with libFuzzer's coverage
# instrumentation and ASan + UBSan (UBSan fatal), and each fuzzer registers two CTest tests,
# fuzz.NAME.replay (every input of corpus/NAME once) and fuzz.NAME.smoke (a short bounded fuzz).
# SPDX-License-Identifier: MIT
if(NOT PFR_FUZZ)
  return()
endif()
if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "PFR_FUZZ needs clang and its libFuzzer (Debian: clang, libclang-rt-14-dev): "
    "configure a new build directory with `cmake -S . -B build/clang-fuzz -G Ninja -C "
    "tests/fuzz/config.cmake` (`make fuzz` does)")
endif()

set(PFR_FUZZ_SAN address,undefined)
set(PFR_FUZZ_CFLAGS -fsanitize=${PFR_FUZZ_SAN} -fno-sanitize-recover=all -fno-omit-frame-pointer)

# The code under test: coverage feedback for libFuzzer (-fsanitize=fuzzer-no-link) and the
# sanitizers. Whatever links these libraries links the sanitizer runtimes too.
foreach(t pfr_path pfr_io pfr_robot pfr_kinematics pfr_plant pfr_lcmtypes_c pfr_fw_core pfr_fw_link
          pfr_fw_mcu)
  target_compile_options(${t} PRIVATE -fsanitize=fuzzer-no-link ${PFR_FUZZ_CFLAGS})
  target_link_options(${t} INTERFACE -fsanitize=${PFR_FUZZ_SAN})
endforeach()

add_custom_target(pfr-fuzzers)
set(PFR_FUZZ_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/fuzz.sh)
# Seconds of the smoke fuzz per target in CTest (`make test`); $FUZZ_SMOKE_SECONDS overrides it.
set(PFR_FUZZ_SMOKE_SECONDS 10 CACHE STRING "seconds of fuzzing per target in fuzz.NAME.smoke")

# pfr_fuzzer(NAME SOURCES ... LIBS ...): the executable pfr-fuzz-NAME in BUILD/fuzz/, fuzzing
# corpus/NAME with dict/NAME.dict, and its two tests.
function(pfr_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  set(exe pfr-fuzz-${name})
  add_executable(${exe} ${F_SOURCES})
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  target_link_libraries(${exe} PRIVATE ${F_LIBS})
  target_compile_options(${exe} PRIVATE -fsanitize=fuzzer ${PFR_FUZZ_CFLAGS})
  target_link_options(${exe} PRIVATE -fsanitize=fuzzer,${PFR_FUZZ_SAN})
  # The fuzzers' own sources: the project's warnings, always as errors (the build dir may turn
  # PFR_WERROR off for the project's sources: clang warns where the GCC build does not).
  target_compile_options(${exe} PRIVATE -Werror)
  get_target_property(langs ${exe} SOURCES)
  list(FILTER langs INCLUDE REGEX "\\.c$")
  if(langs)
    pfr_c_target(${exe})
  else()
    pfr_cxx_target(${exe})
  endif()
  add_dependencies(pfr-fuzzers ${exe})
  add_test(NAME fuzz.${name}.replay COMMAND ${PFR_FUZZ_SCRIPT} replay ${CMAKE_BINARY_DIR} ${name})
  add_test(NAME fuzz.${name}.smoke
           COMMAND ${PFR_FUZZ_SCRIPT} smoke ${CMAKE_BINARY_DIR} ${name} ${PFR_FUZZ_SMOKE_SECONDS})
  set_tests_properties(fuzz.${name}.replay fuzz.${name}.smoke PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

# (1) Path files: TOML, constants and segment expressions through the parser, the generator, the
# writers and both robots' kinematics; and muparser expressions on their own.
pfr_fuzzer(path SOURCES fuzz_path.cpp LIBS pfr_path pfr_robot pfr_kinematics)
pfr_fuzzer(expr SOURCES fuzz_expr.cpp LIBS pfr_path)
target_include_directories(pfr-fuzz-expr PRIVATE ${PROJECT_SOURCE_DIR}/host/src/path)
target_link_libraries(pfr-fuzz-expr PRIVATE muparser::muparser)
# (2) Robot files and --set overrides.
pfr_fuzzer(robot SOURCES fuzz_robot.cpp LIBS pfr_robot)
# (3) Run logs as `pfr report` reads them. read_log (eventlog.cpp) needs three more files of
# pfr_run (session.cpp for kinematics_from_json, and what that needs), not the rest of it: the
# sweeps, HIL and report outputs would add OpenCV and minutes to every fuzz build, and clang 14
# cannot compile args.cpp (a C++17 lambda capturing a structured binding, which GCC accepts).
# A new dependency of these files shows as a link error of pfr-fuzz-eventlog: add its file here.
set(run_log_srcs eventlog.cpp session.cpp options.cpp streamer.cpp)
get_target_property(run_srcs pfr_run SOURCES)
list(TRANSFORM run_log_srcs PREPEND ${PROJECT_SOURCE_DIR}/host/src/run/)
add_library(pfr_fuzz_run_log STATIC ${run_log_srcs})
foreach(f ${run_log_srcs})
  get_filename_component(n ${f} NAME)
  if(NOT n IN_LIST run_srcs)
    message(FATAL_ERROR "tests/fuzz: host/src/run/${n} is no longer a source of pfr_run")
  endif()
endforeach()
get_target_property(run_libs pfr_run LINK_LIBRARIES)
list(REMOVE_ITEM run_libs pfr_report)
target_link_libraries(pfr_fuzz_run_log PUBLIC ${run_libs})
target_include_directories(pfr_fuzz_run_log PUBLIC ${PROJECT_SOURCE_DIR}/host/include)
target_compile_options(pfr_fuzz_run_log PRIVATE ${PFR_CXX_WARNINGS} -fsanitize=fuzzer-no-link
                       ${PFR_FUZZ_CFLAGS})
pfr_fuzzer(eventlog SOURCES fuzz_eventlog.cpp LIBS pfr_fuzz_run_log)
# (4) The MCU app's message handling: every lcm-gen C decoder of its inputs, behind app_dispatch.
pfr_fuzzer(mcu SOURCES fuzz_mcu.c LIBS pfr_fw_mcu pfr_fw_link)
# (5) The UART frame decoder (and encoder, round trip).
pfr_fuzzer(link SOURCES fuzz_link.cpp LIBS pfr_fw_link)
