# Nodes: thin executables around the libraries (pfr-mcu lives in firmware/port/host).
# SPDX-License-Identifier: MIT
add_executable(pfr-plant plant_main.cpp)
target_link_libraries(pfr-plant PRIVATE pfr_run)
pfr_cxx_target(pfr-plant)
