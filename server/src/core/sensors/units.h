#pragma once
// The sensor units, one per file of this directory; registry.cpp lists them in SensorId order.
#include "arena/core/sensor_unit.h"

namespace arena::sensors {

extern const SensorUnit kPosition;
extern const SensorUnit kCompass;
extern const SensorUnit kOdometry;
extern const SensorUnit kSonar;
extern const SensorUnit kLaser;
extern const SensorUnit kRegions;
extern const SensorUnit kLandmarks;

}  // namespace arena::sensors
