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

# Sanitizers (PFR_SANITIZE, `make sanitize`): ASan (with LeakSanitizer) and UBSan on every native
# target from here down: host C++, tests, the firmware C (core, link, app, the pfr-mcu and SIL
# ports) and the lcm-gen C the MCU decodes its messages with. UBSan does not recover
# (-fno-sanitize-recover=all): a finding ends the process with a non-zero status, so it fails the
# test that met it. Never on the Cortex-M build: no sanitizer runtime exists for the board.
#
# With GCC, UBSan's vptr check is left out (C++). GCC 12 miscompiles a call through a pointer to
# member function whose object is read through a polymorphic pointer under -fsanitize=vptr: it
# evaluates the (checked) object pointer only on the virtual-function branch of the call and reads
# a stale register on the other. LCM's C++ API dispatches every handler method that way
# ((subs->handler->*subs->handlerMethod)(...) in lcm/lcm-cpp-impl.hpp, LCMMH*Subscription), so
# pfr-plant and every other subscriber crashed on its first message (issue 16 finding 8;
# tests/sanitize/lcm_handler_method.cpp is the reproduction). Clang compiles it right and keeps it.
set(PFR_SANITIZE_FLAGS)
if(PFR_SANITIZE)
  if(CMAKE_CROSSCOMPILING)
    message(WARNING "PFR_SANITIZE is ignored in a cross build (no sanitizer runtime on the board)")
  else()
    set(PFR_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all)
    add_compile_options(${PFR_SANITIZE_FLAGS} -fno-omit-frame-pointer
                        $<$<COMPILE_LANG_AND_ID:CXX,GNU>:-fno-sanitize=vptr>)
    add_link_options(${PFR_SANITIZE_FLAGS})
  endif()
endif()
# What a program linking an installed sanitized libpfr_fw_core.a needs too (pfr_fw_core.pc.in's
# Libs; empty when not sanitized).
set(PFR_PC_SANITIZE_LIBS)
foreach(_f ${PFR_SANITIZE_FLAGS})
  string(APPEND PFR_PC_SANITIZE_LIBS " ${_f}")
endforeach()

# Branch coverage of the firmware (PFR_COVERAGE, `make coverage`): every C target handed to
# pfr_c_target (firmware/core, app, link, the pfr-mcu and SIL ports, and the private copies of
# the core the firmware tests compile, e.g. tests/firmware's pfr_fwt_core_ubsan) is compiled with
# gcc's --coverage at -O0 (after the build type's -O2, so the last -O wins: the branches gcov
# counts are the source's, not the optimiser's; the host C++ keeps its build type, so the suite
# runs at its usual speed). --coverage links libgcov: on every native link (a C++ test or program
# linking an instrumented object or library), on the static libraries' INTERFACE (an outside
# consumer of the installed pfr::fw_core, tests/package) and in pfr_fw_core.pc's Libs. The .gcda
# files go beside the objects (absolute paths), also from the processes the tests start
# (pfr-mcu in HIL, see tests/fw_app). Never on the Cortex-M build.
option(PFR_COVERAGE "gcov branch coverage (--coverage -O0) of the firmware C (make coverage)" OFF)
set(PFR_COVERAGE_FLAGS)
if(PFR_COVERAGE)
  if(CMAKE_CROSSCOMPILING)
    message(WARNING "PFR_COVERAGE is ignored in a cross build (no gcov on the board)")
  elseif(NOT CMAKE_C_COMPILER_ID STREQUAL "GNU")
    message(FATAL_ERROR "PFR_COVERAGE needs gcc (gcov and gcovr); the C compiler is ${CMAKE_C_COMPILER_ID}")
  else()
    set(PFR_COVERAGE_FLAGS --coverage)
    add_link_options(--coverage)
    string(APPEND PFR_PC_SANITIZE_LIBS " --coverage")
  endif()
endif()

function(pfr_c_target tgt)
  target_compile_options(${tgt} PRIVATE ${PFR_C_WARNINGS})
  if(PFR_COVERAGE_FLAGS) # PFR_COVERAGE above
    target_compile_options(${tgt} PRIVATE ${PFR_COVERAGE_FLAGS} -O0)
    # No sanitizer in the instrumented C, whatever the target adds after this call (as
    # tests/firmware's UBSan core does): each UBSan check is a branch to gcov, one never taken
    # (a shift's range, a signed overflow) on nearly every line, so the figure would be the
    # checks', not the source's. A source's options come after its target's on the command line.
    get_target_property(_csrcs ${tgt} SOURCES)
    set_property(SOURCE ${_csrcs} TARGET_DIRECTORY ${tgt} APPEND PROPERTY COMPILE_OPTIONS
                 -fno-sanitize=all)
    get_target_property(_ctype ${tgt} TYPE)
    if(_ctype STREQUAL "STATIC_LIBRARY" OR _ctype STREQUAL "OBJECT_LIBRARY")
      target_link_options(${tgt} INTERFACE ${PFR_COVERAGE_FLAGS})
    endif()
    # The libraries run in threads (SIL in a sweep's workers): their counters are updated
    # atomically, or racing increments leave arcs gcov cannot reconcile (negative branch counts,
    # which stop gcovr). The tests' private copies of the core run in one thread: plain updates.
    if(_ctype STREQUAL "STATIC_LIBRARY")
      target_compile_options(${tgt} PRIVATE -fprofile-update=atomic)
    endif()
  endif()
  # A sanitized static library needs the sanitizer runtimes wherever it is linked: also outside
  # this project (the installed pfr::fw_core's INTERFACE_LINK_OPTIONS).
  get_target_property(_type ${tgt} TYPE)
  if(PFR_SANITIZE_FLAGS AND _type STREQUAL "STATIC_LIBRARY")
    target_link_options(${tgt} INTERFACE ${PFR_SANITIZE_FLAGS})
  endif()
endfunction()

function(pfr_cxx_target tgt)
  target_compile_options(${tgt} PRIVATE ${PFR_CXX_WARNINGS})
endfunction()

# A GoogleTest executable registered with CTest.
# Usage: pfr_gtest(name SOURCES a.cpp b.cpp LIBS x y [LABEL l]); LABEL goes on each of its tests.
function(pfr_gtest name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  pfr_cxx_target(${name})
  include(GoogleTest)
  set(_props TIMEOUT 300)
  if(T_LABEL)
    list(APPEND _props LABELS ${T_LABEL})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES ${_props})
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
