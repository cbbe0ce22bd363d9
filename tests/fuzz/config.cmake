# Initial cache of a fuzz build directory (`make fuzz` and `make test` configure build/clang-fuzz so):
#   cmake -S . -B build/clang-fuzz -G Ninja -C tests/fuzz/config.cmake
# clang for libFuzzer; -O1 -gline-tables-only as OSS-Fuzz builds (about 40 % less compile time
# than -O2 -g with the sanitizers, and assertions on); no tests but the fuzzers'. The project's
# sources are built without -Werror here: clang 14 warns where the GCC build, which keeps
# -Werror, does not (e.g. -Wbitwise-instead-of-logical in host/src/plant); the fuzzers' own
# sources keep it (tests/fuzz/CMakeLists.txt).
# SPDX-License-Identifier: MIT
set(CMAKE_C_COMPILER clang CACHE STRING "")
set(CMAKE_CXX_COMPILER clang++ CACHE STRING "")
set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "")
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O1 -gline-tables-only" CACHE STRING "")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -gline-tables-only" CACHE STRING "")
set(PFR_FUZZ ON CACHE BOOL "")
set(PFR_TESTS OFF CACHE BOOL "")
set(PFR_WERROR OFF CACHE BOOL "")
