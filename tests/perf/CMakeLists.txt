# Performance-work guards: the optimised servo tick, integer square root, plant step and SIL path
# against copies of the code they replaced (bit for bit where the output is integer).
# SPDX-License-Identifier: MIT

# The firmware core compiled into the test with UBSan, trapping on the first report (as in
# tests/firmware): every shift, multiply and conversion the sweeps reach is checked.
set(PFR_PERF_UBSAN -fsanitize=undefined -fno-sanitize-recover=undefined)
set(PFR_PERF_CORE ${PROJECT_SOURCE_DIR}/firmware/core)
add_library(pfr_perf_core_ubsan OBJECT
  ${PFR_PERF_CORE}/fix.c ${PFR_PERF_CORE}/config.c ${PFR_PERF_CORE}/servo.c ${PFR_PERF_CORE}/seq.c
  ${PFR_PERF_CORE}/ctl.c)
target_include_directories(pfr_perf_core_ubsan PUBLIC ${PFR_PERF_CORE})
pfr_c_target(pfr_perf_core_ubsan)
# See tests/firmware/CMakeLists.txt: gcc 12 -O2 flags ctl.c's abs_err[] as maybe-uninitialized.
target_compile_options(pfr_perf_core_ubsan PRIVATE -Wno-error=maybe-uninitialized)
target_compile_options(pfr_perf_core_ubsan PUBLIC ${PFR_PERF_UBSAN})
target_link_options(pfr_perf_core_ubsan PUBLIC ${PFR_PERF_UBSAN})

# Test names start with Perf: ctest -R Perf.
pfr_gtest(perf_servo_identity_test SOURCES servo_identity_test.cpp LIBS pfr_perf_core_ubsan)
pfr_gtest(perf_plant_lti_test SOURCES plant_lti_test.cpp LIBS pfr_plant)
pfr_gtest(perf_sil_direct_test SOURCES sil_direct_test.cpp LIBS pfr_run)
pfr_gtest(perf_fixq_identity_test SOURCES fixq_identity_test.cpp LIBS pfr_plant)
# float-cast-overflow: the truncating cast in from_double must only see in-range values.
target_compile_options(perf_fixq_identity_test PRIVATE ${PFR_PERF_UBSAN} -fsanitize=float-cast-overflow)
target_link_options(perf_fixq_identity_test PRIVATE ${PFR_PERF_UBSAN} -fsanitize=float-cast-overflow)
