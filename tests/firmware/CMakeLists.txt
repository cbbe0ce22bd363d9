# Firmware core tests: servo tick vs a double reference, sequencer, closed loop vs a DC-motor model.
# SPDX-License-Identifier: MIT

# The core is compiled into these tests (an OBJECT library: its objects go into each executable;
# pfr_fw_core is not linked) with UBSan, trapping on the first report, so every shift, multiply and
# conversion the tests reach in fix/servo/seq/ctl is checked.
set(PFR_FWT_UBSAN -fsanitize=undefined -fno-sanitize-recover=undefined)
set(PFR_FWT_CORE ${PROJECT_SOURCE_DIR}/firmware/core)
add_library(pfr_fwt_core_ubsan OBJECT
  ${PFR_FWT_CORE}/fix.c ${PFR_FWT_CORE}/config.c ${PFR_FWT_CORE}/servo.c ${PFR_FWT_CORE}/seq.c
  ${PFR_FWT_CORE}/ctl.c)
target_include_directories(pfr_fwt_core_ubsan PUBLIC ${PFR_FWT_CORE} ${PROJECT_SOURCE_DIR}/host/include)
pfr_c_target(pfr_fwt_core_ubsan)
# gcc 12 at -O2 flags ctl.c's abs_err[] (filled for j < num_joints, read for the same j by
# seq_step) as maybe-uninitialized; with -Werror that stops the build of the core itself. Keep it a
# warning here so these tests still build; the fix belongs in ctl.c.
target_compile_options(pfr_fwt_core_ubsan PRIVATE -Wno-error=maybe-uninitialized)
target_compile_options(pfr_fwt_core_ubsan PUBLIC ${PFR_FWT_UBSAN})
# The portable 128-bit arithmetic of the Cortex-M3 (fix.h), not __int128: these tests check the
# target's code on the host.
target_compile_definitions(pfr_fwt_core_ubsan PUBLIC PFR_FIX_PORTABLE_U128)
target_link_options(pfr_fwt_core_ubsan PUBLIC ${PFR_FWT_UBSAN})

# Test names start with Fw (suites FwServo*, FwSeq*, FwCtl*, FwClosedLoop*, FwSatDecision*,
# FwPtos*): ctest -R '^Fw'.
pfr_gtest(fw_servo_test SOURCES servo_test.cpp LIBS pfr_fwt_core_ubsan)
pfr_gtest(fw_seq_test SOURCES seq_test.cpp LIBS pfr_fwt_core_ubsan)
pfr_gtest(fw_closed_loop_test SOURCES closed_loop_test.cpp LIBS pfr_fwt_core_ubsan)
# Issue 15: the saturation decided without sqrt == servo_drive's; ctl_tick == the one it replaced.
pfr_gtest(fw_sat_decision_test SOURCES sat_decision_test.cpp LIBS pfr_fwt_core_ubsan)
# The PTOS profile: X' and V vs the double law within derived bounds, ranges, KM scheduling, a
# double-integrator closed loop, the RAMP rate feed.
pfr_gtest(fw_ptos_test SOURCES ptos_test.cpp LIBS pfr_fwt_core_ubsan)
# Issue 16 (make coverage): every branch of firmware/core, fix.h's inline functions too, asserted.
pfr_gtest(fw_branch_core_test SOURCES branch_core_test.cpp LIBS pfr_fwt_core_ubsan)
