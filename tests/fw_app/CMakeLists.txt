# Branch tests of the firmware app (firmware/app: app.c and selftest.c; issue 16, `make coverage`):
# every branch taken by a test that asserts on its outcome. Test names start with FwAppBranch.
# SPDX-License-Identifier: MIT

# The handlers, app_dispatch and the self-check, through the SIL mailbox HAL (as tests/run's
# test_app.cpp): messages are the lcm-gen C encodings a port would deliver.
pfr_gtest(fw_app_branch_test SOURCES app_branch_test.cpp LIBS pfr_fw_sil pfr_fw_app)

# app_run (the main loop, which never returns), the watchdog in it and the tick timing, through
# a scripted HAL (hal_script.c: a queue of hal_recv results, a clock and a cycle counter the test
# sets, and a longjmp out of the loop when the script is over). An OBJECT library so the C file
# keeps the firmware's C warning set.
add_library(pfr_fwapp_hal_script OBJECT hal_script.c)
target_link_libraries(pfr_fwapp_hal_script PUBLIC pfr_fw_mcu)
pfr_c_target(pfr_fwapp_hal_script)
pfr_gtest(fw_app_run_test SOURCES app_run_test.cpp LIBS pfr_fwapp_hal_script pfr_fw_mcu)

# In the coverage build, pfr-mcu writes its gcov data when SIGTERM ends it (what pfr run and
# --exit-with-parent send), so the HIL tests' runs of the app count too (gcov writes it at exit
# only; the default SIGTERM action skips that).
if(PFR_COVERAGE_FLAGS)
  target_sources(pfr-mcu PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/gcov_dump_on_signal.c)
endif()
