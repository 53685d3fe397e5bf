#pragma once
// The files a run leaves behind: metrics.json (PROTOCOL.md, metrics) and the crumbs alive at the end.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "arena/core/canvas.h"
#include "arena/core/world.h"
#include "arena/net/server.h"
#include "connection_registry.h"
#include "crumb_relay.h"
#include "session.h"

namespace arena::net {

/// Everything the metrics are made of, gathered at the end of a run.
struct RunSummary {
  const ServerOptions& options;
  const World& world;
  std::string run_id;
  std::string end_reason;
  std::span<const RobotRecord> records;
  int robots_claimed = 0;
  double wall_s = 0.0;                          ///< wall seconds from the first tick to the end
  std::optional<int> deliveries_at_first_goal;  ///< task deliveries when the first robot reached the goal
  CrumbStats crumbs;
  size_t datagrams_stored = 0;
  SessionStats sessions;
  uint64_t refused_connections = 0;
  std::span<const double> tick_lateness_ms;
  std::span<const double> tick_work_ms;
};

/// p50, p90, p99, max and the sample count of samples (which must not be empty).
nlohmann::json Percentiles(std::vector<double> samples);

/// The metrics document of a run.
nlohmann::json MetricsJson(const RunSummary& run);

/// Writes json to a temporary file beside path and renames it over path (indent -1: one line); false, and logged naming
/// what, on failure.
bool WriteJsonFile(const std::string& path, const nlohmann::json& json, int indent, const std::string& what);

/// The crumbs as [[x_m, y_m, heading_rad], ...].
nlohmann::json CrumbsJson(std::span<const CrumbMark> crumbs);

}  // namespace arena::net
