# A project outside pfr that uses the firmware core, as a user would (tests/package builds it).
# SPDX-License-Identifier: MIT
#
#   cmake -S . -B b -DCMAKE_PREFIX_PATH=<install prefix>        find_package of an installed core
#   cmake -S . -B b -DPFR_FW_SOURCE_DIR=<pfr>/firmware           add_subdirectory of pfr's sources
cmake_minimum_required(VERSION 3.20)
project(pfr_consumer LANGUAGES C)

set(PFR_FW_SOURCE_DIR "" CACHE PATH "pfr's firmware/ to add_subdirectory (empty: find_package)")
if(PFR_FW_SOURCE_DIR)
  add_subdirectory(${PFR_FW_SOURCE_DIR} pfr_fw)
  # Outside pfr only the core and the link come in: nothing that needs LCM or lcm-gen.
  if(TARGET pfr_fw_app OR TARGET pfr_lcmtypes_c)
    message(FATAL_ERROR "add_subdirectory(firmware) from another project added pfr's app")
  endif()
else()
  # SameMajorVersion: an installed 0.x must not satisfy a request for 1.0.
  find_package(pfr_fw_core 1.0 CONFIG QUIET)
  if(pfr_fw_core_FOUND)
    message(FATAL_ERROR "find_package(pfr_fw_core 1.0) accepted ${pfr_fw_core_VERSION}")
  endif()
  find_package(pfr_fw_core 0.1 CONFIG REQUIRED)
  message(STATUS "pfr_fw_core ${pfr_fw_core_VERSION} from ${pfr_fw_core_DIR}")
endif()

add_executable(pfr_consumer main.c)
target_link_libraries(pfr_consumer PRIVATE pfr::fw_core)
if(PFR_FW_SOURCE_DIR)
  # Built, though main.c does not call it: the link must compile outside pfr too.
  target_link_libraries(pfr_consumer PRIVATE pfr::fw_link)
endif()
