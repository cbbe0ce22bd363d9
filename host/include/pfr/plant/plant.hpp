// Umbrella header for the plant module (pfr::plant).
// SPDX-License-Identifier: MIT
#pragma once

#include "pfr/plant/cartesian.hpp"
#include "pfr/plant/dc_motor.hpp"
#include "pfr/plant/disturbance.hpp"
#include "pfr/plant/sensors.hpp"
