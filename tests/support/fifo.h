#pragma once
// A named pipe for tests that a loader must refuse: should a loader open it anyway, a
// watcher opens the write end and closes it, so the read ends at once instead of hanging.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>

namespace arena::testing {

class Fifo {
 public:
  explicit Fifo(std::filesystem::path path) : path_(std::move(path)) {
    if (::mkfifo(path_.c_str(), 0600) != 0) throw std::runtime_error("mkfifo " + path_.string());
    watcher_ = std::thread([this] {
      while (!stop_) {
        // fails with ENXIO until someone opens the read end
        const int fd = ::open(path_.c_str(), O_WRONLY | O_NONBLOCK);
        if (fd >= 0) {
          ::close(fd);
          opened_ = true;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }
  ~Fifo() {
    stop_ = true;
    watcher_.join();
    std::filesystem::remove(path_);
  }
  const std::filesystem::path& path() const { return path_; }
  /// True when something opened the pipe for reading.
  bool opened() const { return opened_; }

 private:
  std::filesystem::path path_;
  std::atomic<bool> stop_{false}, opened_{false};
  std::thread watcher_;
};

}  // namespace arena::testing
