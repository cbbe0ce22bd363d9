# Output files (pfr::io, issue 16 finding 1): the writer itself, and the CLI's outputs on a full
# device, a FIFO and a symbolic link.
# SPDX-License-Identifier: MIT
pfr_gtest(test_io SOURCES test_io.cpp LIBS pfr_io pfr_run)

if(TARGET pfr)
  pfr_gtest(test_io_cli SOURCES test_io_cli.cpp LIBS)
  target_compile_definitions(test_io_cli PRIVATE PFR_CLI="$<TARGET_FILE:pfr>")
  add_dependencies(test_io_cli pfr)
endif()
