# Package tests: the firmware core as a product. The fw install component of this build tree, and
# consumer/ (a project outside pfr) built against it with find_package, with pkg-config and cc, and
# through add_subdirectory of firmware/; each consumer binary runs its checks.
# SPDX-License-Identifier: MIT
#
# They install from this build tree, so they test what was last built (`make test` builds first).
include(GNUInstallDirs)
set(_pkg_sh ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh)
set(_pkg_env
  PFR_PKG_BUILD=${CMAKE_BINARY_DIR}
  PFR_PKG_SOURCE=${PROJECT_SOURCE_DIR}
  PFR_PKG_CMAKE=${CMAKE_COMMAND}
  PFR_PKG_GENERATOR=${CMAKE_GENERATOR}
  PFR_PKG_CC=${CMAKE_C_COMPILER}
  PFR_PKG_PKG_CONFIG=${PKG_CONFIG_EXECUTABLE}
  PFR_PKG_LIBDIR=${CMAKE_INSTALL_LIBDIR}
  PFR_PKG_INCLUDEDIR=${CMAKE_INSTALL_INCLUDEDIR}
  PFR_PKG_VERSION=${PROJECT_VERSION})
foreach(m install find_package pkg_config add_subdirectory)
  add_test(NAME package.${m} COMMAND sh ${_pkg_sh} ${m})
  set_tests_properties(package.${m} PROPERTIES ENVIRONMENT "${_pkg_env}" TIMEOUT 60)
endforeach()
# cmake --install writes its manifest (install_manifest*.txt) into the build tree.
set_tests_properties(package.install package.find_package package.pkg_config PROPERTIES
  RESOURCE_LOCK pfr_package_install)
