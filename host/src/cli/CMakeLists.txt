# The pfr CLI: main.cpp plus every cmd_*.cpp in this folder (each registers one subcommand).
# SPDX-License-Identifier: MIT
file(GLOB PFR_CLI_CMDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(pfr main.cpp ${PFR_CLI_CMDS})
target_link_libraries(pfr PRIVATE CLI11::CLI11 pfr_common)
# Libraries the commands use; each module's folder defines pfr_<module>.
foreach(lib pfr_path pfr_plant pfr_sil pfr_report pfr_run)
  if(TARGET ${lib})
    target_link_libraries(pfr PRIVATE ${lib})
  endif()
endforeach()
pfr_cxx_target(pfr)
