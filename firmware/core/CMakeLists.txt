# The firmware core (pure fixed-point C, no I/O) as pfr_fw_core / pfr::fw_core, and its package:
# libpfr_fw_core.a, headers in include/pfr/fw/, a CMake config and pfr_fw_core.pc (component fw).
# SPDX-License-Identifier: MIT
#
# Consumers: find_package(pfr_fw_core 0.4 CONFIG REQUIRED) + target_link_libraries(x PRIVATE
# pfr::fw_core), or `pkg-config --cflags --libs pfr_fw_core`, or add_subdirectory(pfr/firmware);
# in all three the code writes #include <pfr/fw/ctl.h>. tests/package builds all three.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(PFR_FW_CORE_HEADERS config.h ctl.h fix.h seq.h servo.h)
add_library(pfr_fw_core STATIC fix.c config.c servo.c seq.c ctl.c)
add_library(pfr::fw_core ALIAS pfr_fw_core)
# The core is C11 wherever it is built (inside pfr these equal the top-level defaults); the
# headers only need C99, so nothing is imposed on consumers.
set_target_properties(pfr_fw_core PROPERTIES
  C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  EXPORT_NAME fw_core)
pfr_c_target(pfr_fw_core)
# Natively the core is compiled as one translation unit (CMake's unity build) and ctl_tick inlines
# what it calls (PFR_FW_ONE_TU: ctl.c). Not for the Cortex-M3 (at -Os inlining the drive measured
# 836.3 -> 825.9 mean but 1408.75 -> 1422.5 max instructions per tick under QEMU, and more text)
# nor the coverage build (gcov counts per source file).
if(NOT CMAKE_CROSSCOMPILING AND NOT PFR_COVERAGE)
  set_target_properties(pfr_fw_core PROPERTIES UNITY_BUILD ON)
  target_compile_definitions(pfr_fw_core PRIVATE PFR_FW_ONE_TU)
endif()

# Installed, the headers are include/pfr/fw/*.h, used as <pfr/fw/ctl.h>: config.h, fix.h and
# ctl.h are names too common to put straight on a consumer's include path, and pfr/<module>/ is
# the host headers' layout too (STYLE.md). The headers include each other in quotes, which resolve
# beside the including header, so they need no change. The build tree offers the same path through
# a symlink; pfr's own code keeps including "ctl.h" through this directory.
set(_pfr_fw_build_inc ${CMAKE_CURRENT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${_pfr_fw_build_inc}/pfr)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${_pfr_fw_build_inc}/pfr/fw SYMBOLIC)
target_include_directories(pfr_fw_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  INTERFACE $<BUILD_INTERFACE:${_pfr_fw_build_inc}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

if(NOT PFR_FW_INSTALL)
  return()
endif()

set(_pfr_fw_cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/pfr_fw_core)
install(TARGETS pfr_fw_core EXPORT pfr_fw_coreTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT fw)
install(FILES ${PFR_FW_CORE_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pfr/fw COMPONENT fw)
install(EXPORT pfr_fw_coreTargets NAMESPACE pfr:: DESTINATION ${_pfr_fw_cmakedir} COMPONENT fw)

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/../../cmake/pfr_fw_coreConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/pfr_fw_coreConfig.cmake
  INSTALL_DESTINATION ${_pfr_fw_cmakedir})
# The version file also rejects a core built for another pointer size (e.g. the Cortex-M build's
# install offered to a 64-bit host project).
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pfr_fw_coreConfigVersion.cmake
  VERSION ${PFR_FW_PACKAGE_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pfr_fw_coreConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/pfr_fw_coreConfigVersion.cmake
  DESTINATION ${_pfr_fw_cmakedir} COMPONENT fw)

# pkg-config: the prefix is found from the .pc file's own place (${pcfiledir}), so the file stays
# right under `cmake --install --prefix P` for any P, like the CMake config.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(PFR_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  set(PFR_PC_LIBDIR "${CMAKE_INSTALL_FULL_LIBDIR}")
  set(PFR_PC_INCLUDEDIR "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
else()
  file(RELATIVE_PATH _pfr_pc_up /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
  string(REGEX REPLACE "/$" "" _pfr_pc_up "${_pfr_pc_up}")
  set(PFR_PC_PREFIX "\${pcfiledir}/${_pfr_pc_up}")
  set(PFR_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
  set(PFR_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
configure_file(${CMAKE_CURRENT_LIST_DIR}/../../cmake/pfr_fw_core.pc.in
  ${CMAKE_CURRENT_BINARY_DIR}/pfr_fw_core.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pfr_fw_core.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT fw)
