# PIL: the bridge between the board's framed UART (QEMU or a serial port) and the LCM channels of
# a run (library pfr_pil), and its executable pfr-pil.
# SPDX-License-Identifier: MIT
add_library(pfr_pil STATIC bridge.cpp ports.cpp)
target_include_directories(pfr_pil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The framing is firmware/link's, compiled for the host: the board and the bridge share one codec.
target_link_libraries(pfr_pil PUBLIC pfr_fw_link pfr_lcmtypes_cpp)
pfr_cxx_target(pfr_pil)

add_executable(pfr-pil pil_main.cpp)
target_link_libraries(pfr-pil PRIVATE pfr_pil pfr_common pfr_io CLI11::CLI11 nlohmann_json::nlohmann_json)
pfr_cxx_target(pfr-pil)
