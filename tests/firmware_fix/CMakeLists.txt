# Unit tests of the fixed-point library firmware/core/fix.{h,c}, built with UBSan (no recovery).
# SPDX-License-Identifier: MIT

# A private, UBSan-instrumented copy of fix.c rather than pfr_fw_core: the sanitizer must see the
# out-of-line code too. It is an object library so that it keeps the firmware's strict C warning set
# (pfr_gtest applies the C++ set, which the C compiler does not all accept).
add_library(pfr_test_fix_core OBJECT ${PROJECT_SOURCE_DIR}/firmware/core/fix.c)
target_include_directories(pfr_test_fix_core PRIVATE ${PROJECT_SOURCE_DIR}/firmware/core)
pfr_c_target(pfr_test_fix_core)
target_compile_options(pfr_test_fix_core PRIVATE -fsanitize=undefined -fno-sanitize-recover=undefined)

pfr_gtest(test_fix SOURCES test_fix.cpp $<TARGET_OBJECTS:pfr_test_fix_core>)
target_include_directories(test_fix PRIVATE ${PROJECT_SOURCE_DIR}/firmware/core)
target_compile_options(test_fix PRIVATE -fsanitize=undefined -fno-sanitize-recover=undefined)
target_link_options(test_fix PRIVATE -fsanitize=undefined -fno-sanitize-recover=undefined)
