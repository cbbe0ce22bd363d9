# CMake toolchain file: Cortex-M (Thumb-2) with Debian's arm-none-eabi-gcc and newlib-nano;
# Cortex-M3 without FPU unless the cache variables below say otherwise.
# SPDX-License-Identifier: MIT
#
# Usage (what `make firmware` runs):
#   cmake -S . -B build/arm -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake
# The board (startup code, linker script) is chosen by firmware/port/<board>/, not here.
#
# The CPU, as cache variables (-D on the first configure of a build dir):
#   PFR_ARM_CPU        -mcpu=; default cortex-m3
#   PFR_ARM_FPU        -mfpu=, or none for no -mfpu; default none
#   PFR_ARM_FLOAT_ABI  -mfloat-abi=: soft, softfp or hard; default soft (softfp and hard need an FPU)
# composed into PFR_ARM_CPU_FLAGS, which every compile and link line gets. Examples:
#   Cortex-M4F: -DPFR_ARM_CPU=cortex-m4 -DPFR_ARM_FPU=fpv4-sp-d16 -DPFR_ARM_FLOAT_ABI=hard
#   Cortex-M33: -DPFR_ARM_CPU=cortex-m33
# They are fixed for the life of a build dir: CMake turns them into CMAKE_C_FLAGS and runs its
# compiler checks with them only on the first configure, so a later change would be silently
# ignored; it is an error instead (use a new build dir, as for a change of compiler).
# The LM3S6965 port is a Cortex-M3 board: with another PFR_ARM_CPU, firmware/CMakeLists.txt builds
# the core, link and app libraries but no images.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(PFR_ARM_PREFIX arm-none-eabi- CACHE STRING "Prefix of the cross binutils and compilers")
set(CMAKE_C_COMPILER ${PFR_ARM_PREFIX}gcc)
set(CMAKE_CXX_COMPILER ${PFR_ARM_PREFIX}g++)
set(CMAKE_ASM_COMPILER ${PFR_ARM_PREFIX}gcc)
find_program(CMAKE_OBJCOPY ${PFR_ARM_PREFIX}objcopy REQUIRED)
find_program(CMAKE_SIZE ${PFR_ARM_PREFIX}size REQUIRED)

# No hosted executable can be linked before the port supplies startup code and a linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# This file is read again, with an empty cache, for each of CMake's test projects (compiler
# checks, try_compile); the CPU reaches those as plain variables through
# CMAKE_TRY_COMPILE_PLATFORM_VARIABLES. The value is taken before set(CACHE), which would hide such
# a plain variable behind the default (policy CMP0126 OLD under cmake_minimum_required 3.20).
macro(_pfr_arm_cache_var name default doc)
  if(NOT DEFINED ${name})
    set(${name} ${default})
  endif()
  set(${name} "${${name}}" CACHE STRING "${doc}")
endmacro()
_pfr_arm_cache_var(PFR_ARM_CPU cortex-m3 "Cortex-M core, -mcpu= (e.g. cortex-m3, cortex-m4, cortex-m33)")
_pfr_arm_cache_var(PFR_ARM_FPU none "FPU, -mfpu= (e.g. fpv4-sp-d16, fpv5-sp-d16), or none")
_pfr_arm_cache_var(PFR_ARM_FLOAT_ABI soft "Float ABI, -mfloat-abi=: soft, softfp or hard")
set_property(CACHE PFR_ARM_FLOAT_ABI PROPERTY STRINGS soft softfp hard)
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES PFR_ARM_CPU PFR_ARM_FPU PFR_ARM_FLOAT_ABI)

if(NOT PFR_ARM_FLOAT_ABI MATCHES "^(soft|softfp|hard)$")
  message(FATAL_ERROR "PFR_ARM_FLOAT_ABI=${PFR_ARM_FLOAT_ABI}: want soft, softfp or hard")
endif()
if(PFR_ARM_FPU STREQUAL "none" AND NOT PFR_ARM_FLOAT_ABI STREQUAL "soft")
  message(FATAL_ERROR "PFR_ARM_FLOAT_ABI=${PFR_ARM_FLOAT_ABI} needs an FPU: set PFR_ARM_FPU "
    "(e.g. fpv4-sp-d16 for a Cortex-M4F)")
endif()

# Cortex-M3 (the default) has no FPU, so the multilib is thumb/v7-m/nofp: any float use would pull
# in soft-float helpers, which tests/board checks for. The flags' order is the one this file had
# before the CPU became configurable, so that the default build's command lines are unchanged.
set(_pfr_arm_flags "-mcpu=${PFR_ARM_CPU} -mthumb")
if(NOT PFR_ARM_FPU STREQUAL "none")
  string(APPEND _pfr_arm_flags " -mfpu=${PFR_ARM_FPU}")
endif()
string(APPEND _pfr_arm_flags " -mfloat-abi=${PFR_ARM_FLOAT_ABI}")
if(DEFINED CACHE{PFR_ARM_CPU_FLAGS} AND NOT "$CACHE{PFR_ARM_CPU_FLAGS}" STREQUAL _pfr_arm_flags)
  message(FATAL_ERROR "The CPU of this build dir is '$CACHE{PFR_ARM_CPU_FLAGS}'; PFR_ARM_CPU, "
    "PFR_ARM_FPU and PFR_ARM_FLOAT_ABI now ask for '${_pfr_arm_flags}'. Configure a new build dir "
    "for another CPU (CMAKE_C_FLAGS and the compiler checks were derived from the first one), or "
    "set them back here.")
endif()
set(PFR_ARM_CPU_FLAGS "${_pfr_arm_flags}" CACHE INTERNAL "CPU flags of every compile and link")

# Sections per function/object so that --gc-sections drops everything the image does not reach.
set(CMAKE_C_FLAGS_INIT "${PFR_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${PFR_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${PFR_ARM_CPU_FLAGS}")
# newlib-nano: the image uses at most memcpy/memset from libc; no syscall stubs are linked, so any
# accidental stdio/malloc use fails at link time instead of growing the image.
set(CMAKE_EXE_LINKER_FLAGS_INIT "${PFR_ARM_CPU_FLAGS} -specs=nano.specs -Wl,--gc-sections")

# Look for libraries and headers only in the cross environment, programs only on the build host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
