#include <array>

#include "units.h"

namespace arena {

namespace {

constexpr std::array<const SensorUnit*, kSensorCount> kUnits = {
    &sensors::kPosition, &sensors::kCompass, &sensors::kOdometry, &sensors::kSonar,
    &sensors::kLaser,    &sensors::kRegions, &sensors::kLandmarks};

}  // namespace

std::span<const SensorUnit* const> SensorUnits() { return kUnits; }

const SensorUnit* FindSensor(std::string_view name) {
  for (const SensorUnit* unit : kUnits)
    if (unit->name == name) return unit;
  return nullptr;
}

std::string SensorNames() {
  std::string names;
  for (const SensorUnit* unit : kUnits) names += (names.empty() ? "" : ", ") + std::string(unit->name);
  return names;
}

void PublishReading(const SensorSet& carry, const SensorReading& s, protocol::Sensor& m) {
  for (const SensorUnit* unit : kUnits)
    if (carry.Has(unit->id) && (!unit->fresh || s.*unit->fresh)) unit->publish(s, m);
}

}  // namespace arena
