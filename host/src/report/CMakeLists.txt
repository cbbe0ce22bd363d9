# Report: the thesis' figures from a run trace, rendered off-screen with OpenCV (PNG, CSV, HTML).
# SPDX-License-Identifier: MIT
find_package(Threads REQUIRED)
find_package(PNG REQUIRED) # libpng-dev: the figures' PNG encoder (render.cpp's encode_png)
file(GLOB PFR_REPORT_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/host/include/pfr/report/*.hpp)
add_library(pfr_report STATIC
  compare.cpp decimate.cpp figures.cpp plot.cpp render.cpp synthetic.cpp ticks.cpp view3d.cpp
  ${PFR_REPORT_HEADERS})
target_include_directories(pfr_report PUBLIC ${PROJECT_SOURCE_DIR}/host/include)
target_link_libraries(pfr_report PUBLIC pfr::opencv PRIVATE Threads::Threads pfr_io PNG::PNG)
# TrueType text (opencv_freetype) and the servo parameters from a run's options JSON.
target_link_libraries(pfr_report PRIVATE pfr::opencv_freetype nlohmann_json::nlohmann_json)
pfr_cxx_target(pfr_report)

# `make bench`: {"report_s": ...} for every figure of a 505-point circle run (goal < 1 s).
add_executable(pfr-bench-report bench_report.cpp)
target_link_libraries(pfr-bench-report PRIVATE pfr_common pfr_report)
pfr_cxx_target(pfr-bench-report)
