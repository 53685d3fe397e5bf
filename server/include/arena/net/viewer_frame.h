#pragma once
// The messages the browser viewer receives (docs/viewer.md): the map once, then frames (every
// robot's true pose, estimate and flags, the crumbs alive, the task's totals) and the details of
// the robot a viewer selected. Poses are written as the shortest text that reads back exactly.
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "arena/core/sensors.h"
#include "arena/core/snapshot.h"
#include "arena/core/world_def.h"
#include "arena/record/recording.h"

namespace arena::net {

/// The map message: the recording header of the run plus the sensors' geometry and `extra`
/// (whether the viewer may control the run, the replay's tick range).
std::string EncodeViewerMap(const WorldDef& def, const RecordingInfo& info, const nlohmann::json& extra);

/// A frame: the snapshot and `status` (paused, speed).
std::string EncodeViewerFrame(const Snapshot& snapshot, const nlohmann::json& status);

/// What a viewer sees of one robot it clicked.
struct RobotDetail {
  int robot = 0;
  int64_t tick = 0;
  std::string controller;                                 ///< name given in join, empty when unclaimed
  const std::map<std::string, double>* report = nullptr;  ///< the controller's reported values
  const SensorReading* reading = nullptr;                 ///< null in a replay: recordings hold no readings
  bool laser = false;                                     ///< the robot carries a laser
};

/// The detail message of a selected robot.
std::string EncodeViewerDetail(const RobotDetail& detail);

}  // namespace arena::net
