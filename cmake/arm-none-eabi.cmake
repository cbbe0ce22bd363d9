# CMake toolchain file: Cortex-M3 (Thumb-2, no FPU) with Debian's arm-none-eabi-gcc and newlib-nano.
# SPDX-License-Identifier: MIT
#
# Usage (what `make firmware` runs):
#   cmake -S . -B build/arm -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake
# The board (startup code, linker script) is chosen by firmware/port/<board>/, not here.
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

# -mcpu=cortex-m3 has no FPU, so the multilib is thumb/v7-m/nofp: any float use would pull in
# soft-float helpers, which tests/board checks for. Sections per function/object so that
# --gc-sections drops everything the image does not reach.
set(PFR_ARM_CPU_FLAGS "-mcpu=cortex-m3 -mthumb -mfloat-abi=soft")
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
