# Run orchestration: options, waypoint streaming, the plant-side session, SIL, logs and outputs.
# SPDX-License-Identifier: MIT
add_library(pfr_run STATIC options.cpp streamer.cpp session.cpp sil.cpp steps.cpp sweep.cpp eventlog.cpp
            outputs.cpp hil.cpp args.cpp process.cpp finish.cpp)
target_include_directories(pfr_run PUBLIC ${PROJECT_SOURCE_DIR}/host/include)
target_link_libraries(pfr_run PUBLIC pfr_plant pfr_robot pfr_kinematics pfr_path pfr_report pfr_common pfr_io pfr_lcmtypes_cpp pfr_fw_sil CLI11::CLI11
                      nlohmann_json::nlohmann_json)
pfr_cxx_target(pfr_run)
