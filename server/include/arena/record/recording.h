#pragma once
// Recordings of runs (docs/recording.md): gzip-compressed JSON Lines, a header line with the
// map and zones, then one line per tick with every robot's state and the change in the crumbs
// alive, then an end line. Written as the run goes and flushed every second, so a killed run
// leaves a readable prefix; read back into the snapshots the run had.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "arena/core/snapshot.h"
#include "arena/core/world_def.h"

namespace arena {

/// The recording format's version; a reader refuses any other.
inline constexpr int kRecordingVersion = 1;

/// What a recording says about its run besides the world.
struct RecordingInfo {
  std::string world_name;  ///< the world file's stem
  std::string run_id;
  std::string mode;  ///< "lockstep" or "realtime"
  uint64_t seed = 0;
};

class RecordingWriter {
 public:
  /// Creates the file and writes the header; throws std::runtime_error naming the file.
  RecordingWriter(const std::filesystem::path& path, const WorldDef& def, const RecordingInfo& info);
  /// Closes the file without an end line if Close() was not called.
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  /// Appends one tick; flushes when a second of wall time has passed since the last flush.
  void Write(const Snapshot& snapshot);
  /// Writes the end line, closes the file and fsyncs it.
  void Close(const std::string& end_reason);

  int64_t ticks_written() const { return ticks_written_; }

 private:
  void Put(const std::string& line);
  void Finish();

  std::filesystem::path path_;
  void* gz_ = nullptr;  // gzFile, kept out of the header
  int fd_ = -1;
  std::string line_;
  std::vector<CrumbMark> crumbs_;  // the crumbs of the last tick written, to write only the change
  std::chrono::steady_clock::time_point last_flush_;
  int64_t ticks_written_ = 0;
};

/// The header line of a recording of a run of `def`: format, version, run, map (as run lengths),
/// zones and what the robots carry; the viewer's map message is this plus the viewer's fields.
nlohmann::json RecordingHeaderJson(const WorldDef& def, const RecordingInfo& info);

/// A recording read back: the world's map and zones and the ticks, each a full snapshot.
struct Recording {
  RecordingInfo info;
  WorldDef def;  ///< grid, zones, zone roles, footprint, sensors and tick; what drawing needs
  std::vector<Snapshot> ticks;
  std::optional<std::string> end_reason;  ///< empty when the run was killed before it ended
  bool truncated = false;                 ///< the file ends before its end line (a killed run)
};

/// Reads a recording; throws std::runtime_error naming the file and line on a bad header or line.
/// A file cut short (a killed run) gives the ticks before the cut, with `truncated` set.
Recording ReadRecording(const std::filesystem::path& path);

/// The index of the last tick at or before `tick` (the first tick if none is).
size_t TickIndex(const Recording& recording, int64_t tick);

}  // namespace arena
