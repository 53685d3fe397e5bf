#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "arena/record/recording.h"
#include "recording_format.h"

namespace arena {

namespace {

gzFile Gz(void* p) { return static_cast<gzFile>(p); }

// how long the writer thread lets ticks gather before it writes them
constexpr auto kBatchWait = std::chrono::milliseconds(20);

// shortest text that reads back as the same double (fmt's round-trip formatting)
void Num(std::string& out, double v) { fmt::format_to(std::back_inserter(out), "{}", v); }

}  // namespace

RecordingWriter::RecordingWriter(const std::filesystem::path& path, const WorldDef& def, const RecordingInfo& info)
    : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path.string() + ": cannot create recording: " + std::strerror(errno));
  const int gz_fd = ::dup(fd_);
  // level 1: the recorder runs on the simulation's thread, and level 1 already shrinks the text ~5x
  gz_ = gz_fd < 0 ? nullptr : gzdopen(gz_fd, "wb1");
  if (!gz_) {
    if (gz_fd >= 0) ::close(gz_fd);
    ::close(fd_);
    throw std::runtime_error(path.string() + ": cannot open a gzip stream");
  }
  gzbuffer(Gz(gz_), 1 << 17);
  try {
    Put(RecordingHeaderJson(def, info).dump());
  } catch (...) {
    Finish();
    throw;
  }
  gzflush(Gz(gz_), Z_SYNC_FLUSH);
  last_flush_ = std::chrono::steady_clock::now();
  thread_ = std::thread([this] { Run(); });
}

RecordingWriter::~RecordingWriter() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  Finish();
}

void RecordingWriter::Write(Snapshot snapshot) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return queue_.size() < kMaxQueued || !error_.empty(); });
  if (!error_.empty()) throw std::runtime_error(error_);
  queue_.push_back(std::move(snapshot));
  // the writer wakes by itself every kBatchWait; a wake-up per tick would cost the run more
  if (queue_.size() == kMaxQueued / 2) changed_.notify_all();
}

void RecordingWriter::Close(const std::string& end_reason) {
  {
    std::lock_guard lock(mutex_);
    end_reason_ = end_reason;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  Finish();
  if (!error_.empty()) throw std::runtime_error(error_);
}

void RecordingWriter::Run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait_for(lock, kBatchWait, [this] { return queue_.size() >= kMaxQueued / 2 || end_reason_ || stop_; });
    std::deque<Snapshot> batch;
    batch.swap(queue_);
    const std::optional<std::string> end = end_reason_;
    const bool stop = stop_;
    lock.unlock();
    changed_.notify_all();
    try {
      for (const Snapshot& s : batch) Format(s);
      if (end) Put(nlohmann::json{{"end", *end}, {"ticks", ticks_written_}}.dump());
      // a killed run keeps everything up to the last flush
      const auto now = std::chrono::steady_clock::now();
      if (!end && now - last_flush_ >= std::chrono::seconds(1)) {
        gzflush(Gz(gz_), Z_SYNC_FLUSH);
        last_flush_ = now;
      }
    } catch (const std::exception& e) {
      lock.lock();
      error_ = e.what();
      changed_.notify_all();
      return;
    }
    lock.lock();
    if ((end || stop) && queue_.empty()) return;
  }
}

void RecordingWriter::Put(const std::string& line) {
  if (!gz_) return;
  if (gzwrite(Gz(gz_), line.data(), unsigned(line.size())) != int(line.size()) || gzputc(Gz(gz_), '\n') < 0) {
    int err = 0;
    const char* message = gzerror(Gz(gz_), &err);
    throw std::runtime_error(path_.string() +
                             ": cannot write recording: " + (err == Z_ERRNO ? std::strerror(errno) : message));
  }
}

void RecordingWriter::Format(const Snapshot& s) {
  // {"k":tick,"r":[[x,y,a,ex,ey,eh,speed,turn,flags,deliveries],...],"cd":[i,...],"ca":[[x,y,h],...],
  //  "d":deliveries,"fg":first_goal_s,"fr":first_goal_robot}
  line_.clear();
  fmt::format_to(std::back_inserter(line_), "{{\"k\":{},\"r\":[", s.tick);
  for (size_t i = 0; i < s.robots.size(); ++i) {
    const RobotSnapshot& r = s.robots[i];
    line_ += i ? ",[" : "[";
    for (double v : {r.position_m.x(), r.position_m.y(), r.angle_rad, r.estimate_m.x(), r.estimate_m.y(),
                     r.estimate_rad, r.demand_speed_mps, r.demand_turn_radps}) {
      Num(line_, v);
      line_ += ',';
    }
    fmt::format_to(std::back_inserter(line_), "{},{}]", RobotFlags(r), r.deliveries);
  }
  // the crumbs: those of the last tick that are gone, by index, then the new ones
  line_ += "],\"cd\":[";
  size_t kept = 0;
  bool first = true;
  for (size_t i = 0; i < crumbs_.size(); ++i) {
    if (kept < s.crumbs.size() && crumbs_[i] == s.crumbs[kept]) {
      ++kept;
      continue;
    }
    if (!std::exchange(first, false)) line_ += ',';
    fmt::format_to(std::back_inserter(line_), "{}", i);
  }
  line_ += "],\"ca\":[";
  for (size_t i = kept; i < s.crumbs.size(); ++i) {
    const CrumbMark& c = s.crumbs[i];
    line_ += i > kept ? ",[" : "[";
    Num(line_, c.position_m.x());
    line_ += ',';
    Num(line_, c.position_m.y());
    line_ += ',';
    Num(line_, c.heading_rad);
    line_ += ']';
  }
  fmt::format_to(std::back_inserter(line_), "],\"d\":{}", s.deliveries);
  if (s.first_goal_s) {
    line_ += ",\"fg\":";
    Num(line_, *s.first_goal_s);
  }
  if (s.first_goal_robot) fmt::format_to(std::back_inserter(line_), ",\"fr\":{}", *s.first_goal_robot);
  line_ += '}';
  Put(line_);
  crumbs_ = s.crumbs;
  ++ticks_written_;
}

void RecordingWriter::Finish() {
  if (!gz_) return;
  gzclose(Gz(gz_));
  gz_ = nullptr;
  ::fsync(fd_);
  ::close(fd_);
  fd_ = -1;
}

}  // namespace arena
