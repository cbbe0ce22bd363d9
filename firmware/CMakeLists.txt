# Firmware: the pure core and the serial link (native and cross), the app, and the port for the
# target being built. Outside pfr (add_subdirectory(path/to/pfr/firmware) from another project, or
# `cmake -S firmware`) only the core and the link, which need no LCM, GTest or OpenCV.
# SPDX-License-Identifier: MIT
#
# Targets for users: pfr::fw_core (firmware/core), pfr::fw_link (firmware/link), the same names
# find_package(pfr_fw_core CONFIG) gives for an installed core (component fw, see core/).
# Paths are relative to this file, never PROJECT_SOURCE_DIR: from another project that is theirs.

# As a top-level project: e.g. to install the core package without the host tools' dependencies.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.20)
endif()

# The package version is pfr's; outside pfr, read from pfr's project() line so there is one place.
if(PROJECT_NAME STREQUAL "pfr")
  set(PFR_FW_PACKAGE_VERSION ${PROJECT_VERSION})
else()
  file(STRINGS ${CMAKE_CURRENT_LIST_DIR}/../CMakeLists.txt _pfr_project_line
    REGEX "^project\\(pfr VERSION [0-9]")
  string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" PFR_FW_PACKAGE_VERSION "${_pfr_project_line}")
  if(NOT PFR_FW_PACKAGE_VERSION)
    message(FATAL_ERROR "no 'project(pfr VERSION x.y.z' line in ${CMAKE_CURRENT_LIST_DIR}/../CMakeLists.txt")
  endif()
endif()

if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  project(pfr_fw VERSION ${PFR_FW_PACKAGE_VERSION} LANGUAGES C)
endif()
get_property(_pfr_fw_languages GLOBAL PROPERTY ENABLED_LANGUAGES)
if(NOT "C" IN_LIST _pfr_fw_languages)
  message(FATAL_ERROR "pfr firmware is C: enable it in the including project, project(... LANGUAGES C)")
endif()

# Warnings: pfr's set where the compiler takes it (inside pfr, cmake/pfr.cmake is included already
# and PFR_WERROR decides -Werror; outside, PFR_WERROR is unset, so another compiler version's new
# warning does not break someone else's build).
if(NOT COMMAND pfr_c_target)
  if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    include(${CMAKE_CURRENT_LIST_DIR}/../cmake/pfr.cmake)
  else()
    function(pfr_c_target tgt)
    endfunction()
  endif()
endif()

# Install rules of the core package: on in pfr and for `cmake -S firmware`; off by default under
# add_subdirectory, where the including project decides what it installs (turn it on if an
# installed target of theirs links pfr::fw_core).
if(PROJECT_NAME STREQUAL "pfr" OR CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(_pfr_fw_install_default ON)
else()
  set(_pfr_fw_install_default OFF)
endif()
option(PFR_FW_INSTALL "Install the firmware core package (component fw)" ${_pfr_fw_install_default})

add_subdirectory(core)
add_subdirectory(link)
add_library(pfr::fw_link ALIAS pfr_fw_link)

if(NOT PROJECT_NAME STREQUAL "pfr")
  # link/ names hal/ through PROJECT_SOURCE_DIR, which is pfr's top only inside pfr.
  target_include_directories(pfr_fw_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/hal)
  return()
endif()

# The cross build has no top-level lcmtypes/ (the host build adds it before firmware/): add it here
# for the lcm-gen C of the MCU's messages, which the app image's firmware/app needs.
if(CMAKE_CROSSCOMPILING)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../lcmtypes ${PROJECT_BINARY_DIR}/lcmtypes)
endif()
add_subdirectory(app)
if(CMAKE_CROSSCOMPILING)
  # The LM3S6965 is a Cortex-M3: an image for another core (cmake/arm-none-eabi.cmake's
  # PFR_ARM_CPU) would not run on it, so there is none; the libraries above still build.
  if(DEFINED PFR_ARM_CPU AND NOT PFR_ARM_CPU STREQUAL "cortex-m3")
    message(STATUS "pfr firmware: PFR_ARM_CPU=${PFR_ARM_CPU}: no LM3S6965 images (a Cortex-M3 "
      "board); building the core, link and app libraries only")
  else()
    add_subdirectory(port/lm3s6965)
  endif()
else()
  add_subdirectory(port/host)
  add_subdirectory(port/sil)
endif()
