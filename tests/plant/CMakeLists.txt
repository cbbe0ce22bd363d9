# Plant tests: motor physics against closed forms, RK4 order, loads, sensors (GoogleTest).
# SPDX-License-Identifier: MIT
pfr_gtest(test_plant
  SOURCES test_model.cpp test_motor_physics.cpp test_integrator.cpp test_loads.cpp
          test_sensors.cpp
  LIBS pfr_plant)
