# pfr: top-level build (host tools, native firmware, tests). The Cortex-M3 image is built separately
# with cmake/arm-none-eabi.cmake (see `make firmware`).
# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.20)
project(pfr VERSION 0.4.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(PFR_WERROR "Treat warnings as errors" ON)
option(PFR_TESTS "Build the tests" ON)
option(PFR_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, a build dir of its own: make fuzz)" OFF)
option(PFR_SANITIZE "ASan, LSan and UBSan (fatal) on every native target, firmware included" OFF)
include(cmake/pfr.cmake)

if(CMAKE_CROSSCOMPILING)
  # Cortex-M3 image: only the firmware.
  add_subdirectory(firmware)
  return()
endif()

# The version every program's --version prints: the project's, and the git commit it was
# configured from (reconfigure to refresh it; "+dirty" when the tree had local changes).
set(PFR_VERSION_STRING ${PROJECT_VERSION})
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty=+dirty --abbrev=12
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE _pfr_git
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _pfr_git_rc)
  if(_pfr_git_rc EQUAL 0 AND _pfr_git)
    set(PFR_VERSION_STRING "${PROJECT_VERSION} (${_pfr_git})")
  endif()
endif()

include(CTest)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(muparser REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
pfr_find_opencv()

add_subdirectory(lcmtypes)
add_subdirectory(firmware)
add_subdirectory(host)
if(PFR_TESTS)
  add_subdirectory(tests)
endif()
if(PFR_FUZZ AND NOT PFR_TESTS) # with the tests, tests/ adds it
  add_subdirectory(tests/fuzz)
endif()
