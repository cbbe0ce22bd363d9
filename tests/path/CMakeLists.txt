# Path generator tests: Table 7.1 goldens, properties of shipped and seeded random paths,
# CARSC/CARLI, the bad-input corpus (bad/*.toml + .expected) through the library and the CLI.
# SPDX-License-Identifier: MIT
pfr_gtest(test_path SOURCES test_path.cpp test_path_bad.cpp test_path_hostile.cpp test_retime.cpp check.cpp
          LIBS pfr_path muparser::muparser)
target_compile_definitions(test_path PRIVATE PFR_TEST_BAD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bad"
                                             PFR_TEST_PATHS_DIR="${PROJECT_SOURCE_DIR}/paths")

# The same corpus through the `pfr` binary: exit status 2, the message, no partial --csv file.
if(TARGET pfr)
  pfr_gtest(test_path_cli SOURCES test_path_cli.cpp LIBS)
  target_compile_definitions(test_path_cli PRIVATE PFR_CLI="$<TARGET_FILE:pfr>"
                                                   PFR_TEST_BAD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bad")
  add_dependencies(test_path_cli pfr)
endif()
