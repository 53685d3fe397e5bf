#pragma once
// Real arena-server and arena-trial processes for the integration tests, started on port 0.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "child_process.h"

namespace arena::testing {

namespace fs = std::filesystem;

/// A scratch directory removed at the end of the test.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("arena_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }
  fs::path Write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return path_ / name;
  }

 private:
  fs::path path_;
};

/// A 20 m x 10 m walled room, home left, goal right, robots at fixed poses facing +x.
inline std::string RoomWorld(int robots,
                             const std::string& sensors = "[position, compass, odometry, sonar, regions, landmarks]") {
  std::string poses;
  for (int i = 0; i < robots; ++i)
    poses += "[" + std::to_string(2.0 + 1.5 * (i % 10)) + ", " + std::to_string(2.0 + 1.5 * (i / 10)) + ", 0.0], ";
  return "map:\n  ascii: |\n"
         "    ####################\n"
         "    #..................#\n    #..................#\n    #..................#\n    #..................#\n"
         "    #..................#\n    #..................#\n    #..................#\n    #..................#\n"
         "    ####################\n"
         "  resolution_m: 1.0\n"
         "zones:\n  - {name: home, min_m: [1, 1], max_m: [4, 9]}\n  - {name: goal, min_m: [16, 1], max_m: [19, 9]}\n"
         "robots:\n  poses: [" +
         poses.substr(0, poses.size() - 2) + "]\n  sensors: " + sensors + "\n";
}

/// arena-server on 127.0.0.1 port 0; parses its first line.
class ServerProcess {
 public:
  ServerProcess(const fs::path& world, std::vector<std::string> args, const fs::path& log) {
    std::vector<std::string> argv = {std::string(ARENA_BIN_DIR) + "/arena-server", "--world", world.string(), "--port",
                                     "0"};
    argv.insert(argv.end(), args.begin(), args.end());
    process_ = std::make_unique<launch::ChildProcess>(argv, log.string(), true);
    std::string line;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < until) {
      pollfd p{process_->stdout_fd(), POLLIN, 0};
      if (::poll(&p, 1, 100) > 0) {
        char c;
        if (::read(process_->stdout_fd(), &c, 1) != 1) break;
        if (c == '\n') break;
        line += c;
      }
    }
    std::smatch m;
    static const std::regex kLine(R"(tcp=([^:]+):(\d+) udp=(\d+) run=(\S+))");
    if (!std::regex_search(line, m, kLine)) throw std::runtime_error("arena-server did not start: '" + line + "'");
    host_ = m[1];
    port_ = uint16_t(std::stoi(m[2]));
    udp_ = uint16_t(std::stoi(m[3]));
    run_ = m[4];
    line_ = line;
  }
  uint16_t port() const { return port_; }
  /// The server's first stdout line ("arena-server listening tcp=... [unix=PATH]").
  const std::string& listening_line() const { return line_; }
  uint16_t udp() const { return udp_; }
  const std::string& run() const { return run_; }
  std::string address() const { return host_ + ":" + std::to_string(port_); }
  launch::ChildProcess& process() { return *process_; }
  /// Waits for the server to exit; its status.
  std::optional<int> Wait(double timeout_s) { return process_->Wait(timeout_s); }

 private:
  std::unique_ptr<launch::ChildProcess> process_;
  std::string host_;
  uint16_t port_ = 0, udp_ = 0;
  std::string run_, line_;
};

inline nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("missing " + path.string());
  return nlohmann::json::parse(in);
}

/// A /proc file's bytes; std::nullopt once its process is gone. (A process that exits between the
/// open and the read makes the read fail with ESRCH, which std::ifstream turns into an exception.)
inline std::optional<std::string> ReadProcFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::string bytes;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof buf)) > 0) bytes.append(buf, size_t(n));
  ::close(fd);
  if (n < 0) return std::nullopt;
  return bytes;
}

/// Pids of live processes whose command line mentions `needle`.
inline std::vector<int> ProcessesMentioning(const std::string& needle) {
  std::vector<int> pids;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto cmdline = ReadProcFile(entry.path() / "cmdline");
    const auto stat = ReadProcFile(entry.path() / "stat");
    if (!cmdline || !stat) continue;  // it exited meanwhile
    const bool zombie = stat->find(") Z ") != std::string::npos;
    if (!zombie && cmdline->find(needle) != std::string::npos && std::stoi(name) != ::getpid())
      pids.push_back(std::stoi(name));
  }
  return pids;
}

}  // namespace arena::testing
