# Run-level tests: SIL behaviour and golden timings (in-process), and HIL integration tests with
# real pfr-plant / pfr-mcu processes over LCM, each test in its own private network namespace.
# SPDX-License-Identifier: MIT
pfr_gtest(test_run_sil SOURCES test_sil.cpp LIBS pfr_run)

add_executable(pfr-test-inject inject.cpp)
target_link_libraries(pfr-test-inject PRIVATE pfr_lcmtypes_cpp)
set_target_properties(pfr-test-inject PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
pfr_cxx_target(pfr-test-inject)

pfr_gtest(test_run_hil SOURCES test_hil.cpp LIBS pfr_run)
target_compile_definitions(test_run_hil PRIVATE
  PFR_BIN="$<TARGET_FILE:pfr>" PFR_MCU_BIN="$<TARGET_FILE:pfr-mcu>"
  PFR_PLANT_BIN="$<TARGET_FILE:pfr-plant>" PFR_INJECT_BIN="$<TARGET_FILE:pfr-test-inject>")
add_dependencies(test_run_hil pfr pfr-mcu pfr-plant pfr-test-inject)

pfr_gtest(test_run_app SOURCES test_app.cpp LIBS pfr_run)
pfr_gtest(test_run_outputs SOURCES test_outputs.cpp LIBS pfr_run)
pfr_gtest(test_run_articulated SOURCES test_articulated.cpp LIBS pfr_run)

# pfr run/report from the outside: verdict, --tolerance, --check's exit status, output dirs (SIL).
pfr_gtest(test_run_cli SOURCES test_cli_verdict.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_run_cli PRIVATE PFR_BIN="$<TARGET_FILE:pfr>")
add_dependencies(test_run_cli pfr)

# The PTOS servo profile on the simulated robot (SIL, in-process): steps against the time-optimal
# bound, the velocity-method circle, a model KM wrong by 2x.
pfr_gtest(test_run_ptos SOURCES test_ptos.cpp LIBS pfr_run)
pfr_gtest(test_run_log_levels SOURCES test_log_levels.cpp LIBS pfr_run)
