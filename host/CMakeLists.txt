# Host C++17 libraries (one folder per module under src/) and, last, the pfr CLI that uses them.
# SPDX-License-Identifier: MIT
file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/src
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
list(SORT children)
foreach(c ${children})
  if(NOT c STREQUAL "cli" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${c}/CMakeLists.txt)
    add_subdirectory(src/${c})
  endif()
endforeach()
add_subdirectory(src/cli)
