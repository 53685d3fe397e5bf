#pragma once
// The parts of the recording format shared by its writer and reader (docs/recording.md).
#include <nlohmann/json.hpp>
#include <string>

#include "arena/record/recording.h"

namespace arena::record {

inline constexpr const char* kFormatName = "arena-recording";

/// The grid as alternating run lengths of free and occupied cells, free first, in cell order.
nlohmann::json GridRuns(const OccupancyGrid& grid);
/// Reads a header line back; throws std::runtime_error saying what is wrong.
void ParseHeader(const nlohmann::json& header, WorldDef& def, RecordingInfo& info);

}  // namespace arena::record
