# Shared CMake helpers: warning sets, OpenCV lookup without the full libopencv-dev, subfolder discovery.
# SPDX-License-Identifier: MIT

# Firmware C: strict; the core must compile clean under all of these.
set(PFR_C_WARNINGS -Wall -Wextra -Wconversion -Wsign-conversion -Wshadow -Wstrict-prototypes
    -Wmissing-prototypes -Wpedantic -Wdouble-promotion -Wfloat-equal -Wundef -Wcast-qual)
set(PFR_CXX_WARNINGS -Wall -Wextra -Wconversion -Wshadow -Wpedantic -Wnon-virtual-dtor)
if(PFR_WERROR)
  list(APPEND PFR_C_WARNINGS -Werror)
  list(APPEND PFR_CXX_WARNINGS -Werror)
endif()

function(pfr_c_target tgt)
  target_compile_options(${tgt} PRIVATE ${PFR_C_WARNINGS})
endfunction()

function(pfr_cxx_target tgt)
  target_compile_options(${tgt} PRIVATE ${PFR_CXX_WARNINGS})
  if(PFR_SANITIZE)
    target_compile_options(${tgt} PRIVATE -fsanitize=undefined,address -fno-omit-frame-pointer)
    target_link_options(${tgt} PRIVATE -fsanitize=undefined,address)
  endif()
endfunction()

# A GoogleTest executable registered with CTest. Usage: pfr_gtest(name SOURCES a.cpp b.cpp LIBS x y)
function(pfr_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  pfr_cxx_target(${name})
  include(GoogleTest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)
endfunction()

# Debian splits OpenCV into per-module -dev packages; the CMake config comes only with the whole
# libopencv-dev. We need core, imgproc and imgcodecs, so find them directly; freetype too, when
# libopencv-contrib-dev is there (pfr::opencv_freetype).
function(pfr_find_opencv)
  find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  add_library(pfr_opencv INTERFACE)
  target_include_directories(pfr_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
  foreach(m core imgproc imgcodecs)
    find_library(OPENCV_${m}_LIB opencv_${m} REQUIRED)
    target_link_libraries(pfr_opencv INTERFACE ${OPENCV_${m}_LIB})
  endforeach()
  add_library(pfr::opencv ALIAS pfr_opencv)
  # The freetype module (libopencv-contrib-dev) sets the report's text in a TrueType font; without
  # it the report falls back to OpenCV's Hershey font.
  find_library(OPENCV_freetype_LIB opencv_freetype)
  find_path(OPENCV_FREETYPE_INCLUDE_DIR opencv2/freetype.hpp PATHS ${OPENCV_INCLUDE_DIR} NO_DEFAULT_PATH)
  add_library(pfr_opencv_freetype INTERFACE)
  if(OPENCV_freetype_LIB AND OPENCV_FREETYPE_INCLUDE_DIR)
    target_link_libraries(pfr_opencv_freetype INTERFACE ${OPENCV_freetype_LIB} pfr_opencv)
    target_compile_definitions(pfr_opencv_freetype INTERFACE PFR_REPORT_FREETYPE=1)
  else()
    message(WARNING "OpenCV's freetype module not found (libopencv-contrib-dev): report figures "
                    "will use the Hershey font")
    target_compile_definitions(pfr_opencv_freetype INTERFACE PFR_REPORT_FREETYPE=0)
  endif()
  add_library(pfr::opencv_freetype ALIAS pfr_opencv_freetype)
endfunction()

# add_subdirectory() every immediate child of DIR that has a CMakeLists.txt, in sorted order.
function(pfr_add_children dir)
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${dir} ${dir}/*)
  list(SORT children)
  foreach(c ${children})
    if(IS_DIRECTORY ${dir}/${c} AND EXISTS ${dir}/${c}/CMakeLists.txt)
      add_subdirectory(${dir}/${c})
    endif()
  endforeach()
endfunction()
