# Leaves the report of one short HIL run under build/report-ci/ so every CI run has rendered PNGs
# to look at; checks the figures, index.html and summary are there and the run completed.
# SPDX-License-Identifier: MIT
add_test(NAME report_ci.hil_linear1
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/report_ci.sh $<TARGET_FILE:pfr>
                 ${CMAKE_BINARY_DIR}/report-ci)
set_tests_properties(report_ci.hil_linear1 PROPERTIES TIMEOUT 300)

add_test(NAME report_ci.bad_logs
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/bad_logs.sh $<TARGET_FILE:pfr>
                 ${CMAKE_BINARY_DIR}/tests/bad-logs)
set_tests_properties(report_ci.bad_logs PROPERTIES TIMEOUT 120)

# The demo's index.html in headless Chromium: a screenshot to look at, the verdict first.
add_test(NAME report_ci.screenshot_verdict_first
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/screenshot.sh $<TARGET_FILE:pfr>
                 ${CMAKE_BINARY_DIR}/report-ci-screenshot)
set_tests_properties(report_ci.screenshot_verdict_first PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
