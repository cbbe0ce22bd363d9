# Tests, one folder per area; each folder registers its own CTest tests.
# SPDX-License-Identifier: MIT
pfr_add_children(${CMAKE_CURRENT_SOURCE_DIR})
