# Plant: DC motors, the cartesian and the articulated arm (RK4, sensors in Q15.16), the one-joint
# time-optimal bound, plus the plant's micro-benchmark.
# SPDX-License-Identifier: MIT
add_library(pfr_plant STATIC arm.cpp articulated.cpp cartesian.cpp disturbance.cpp sensors.cpp
            time_optimal.cpp)
target_include_directories(pfr_plant PUBLIC ${PROJECT_SOURCE_DIR}/host/include)
target_link_libraries(pfr_plant PUBLIC Eigen3::Eigen pfr_common)
pfr_cxx_target(pfr_plant)

add_executable(pfr-bench-plant bench_plant.cpp)
target_link_libraries(pfr-bench-plant PRIVATE pfr_common pfr_plant)
pfr_cxx_target(pfr-bench-plant)

# The step is the SIL's inner loop (budget: well under 10 us per tick, see pfr-bench-plant). With
# no build type CMake passes no -O at all and Eigen runs ~20x slower, so optimise these two anyway;
# any explicit CMAKE_BUILD_TYPE (Debug included) is left alone.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  target_compile_options(pfr_plant PRIVATE -O2)
  target_compile_options(pfr-bench-plant PRIVATE -O2)
endif()
