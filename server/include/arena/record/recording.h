#pragma once
// Recordings of runs (docs/recording.md): gzip-compressed JSON Lines, a header line with the
// map and zones, then one line per tick with every robot's state and the change in the crumbs
// alive, then an end line. Written as the run goes and flushed every second, so a killed run
// leaves a readable prefix; read back into the snapshots the run had.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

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

/// Writes a recording on a thread of its own, so that the simulation's thread only hands over
/// snapshots; the lines are formatted, compressed and flushed (every second) there.
class RecordingWriter {
 public:
  /// Creates the file and writes the header; throws std::runtime_error naming the file.
  RecordingWriter(const std::filesystem::path& path, const WorldDef& def, const RecordingInfo& info);
  /// Stops the writer thread and closes the file, without an end line if Close() was not called.
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  /// Queues one tick; waits while kMaxQueued ticks are queued (the disk is slower than the run).
  /// Throws std::runtime_error naming the file once writing has failed.
  void Write(Snapshot snapshot);
  /// Writes the end line, closes the file and fsyncs it; throws as Write does.
  void Close(const std::string& end_reason);

  static constexpr size_t kMaxQueued = 4096;

 private:
  void Run();
  void Put(const std::string& line);
  void Format(const Snapshot& s);
  void Finish();

  std::filesystem::path path_;
  void* gz_ = nullptr;  // gzFile, kept out of the header
  int fd_ = -1;
  // shared with the writer thread
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Snapshot> queue_;
  std::optional<std::string> end_reason_;
  bool stop_ = false;
  std::string error_;
  // the writer thread's own
  std::string line_;
  std::vector<CrumbMark> crumbs_;  // the crumbs of the last tick written, to write only the change
  std::chrono::steady_clock::time_point last_flush_;
  int64_t ticks_written_ = 0;
  std::thread thread_;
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
