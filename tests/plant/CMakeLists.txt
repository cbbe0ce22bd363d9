# Plant tests: motor physics against closed forms, RK4 order, loads, sensors, the time-optimal
# bound (GoogleTest).
# SPDX-License-Identifier: MIT
pfr_gtest(test_plant
  SOURCES test_model.cpp test_motor_physics.cpp test_integrator.cpp test_loads.cpp
          test_sensors.cpp test_time_optimal.cpp
  LIBS pfr_plant)

# Articulated plant: energy, mass matrix, gravity and Coriolis vs finite differences, the RSIMREV1
# listing's terms, motor limits, parameter checks (GoogleTest).
pfr_gtest(test_plant_articulated
  SOURCES test_articulated.cpp
  LIBS pfr_plant)
