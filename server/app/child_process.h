#pragma once
// Child processes that cannot outlive their parent: each is started with
// PR_SET_PDEATHSIG(SIGKILL) and in its own process group, so a killed launcher takes its
// children with it and a normal exit kills whole groups. A GroupGuard also kills the groups,
// grandchildren included, when the launcher dies by SIGKILL.
#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace arena::launch {

class ChildProcess {
 public:
  /// Starts argv[0] (searched in PATH) with stdout to a pipe (capture_stdout) or to the log
  /// file, and stderr to the log file. Throws std::runtime_error.
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_path, bool capture_stdout = false);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  /// The read end of the stdout pipe, or -1.
  int stdout_fd() const { return stdout_fd_; }

  /// Non-blocking check; the exit status once the process has ended (128 + signal if killed).
  std::optional<int> Poll();
  /// Waits up to timeout_s; the exit status if it ended.
  std::optional<int> Wait(double timeout_s);
  /// Sends a signal to the whole process group.
  void Signal(int signo);
  /// SIGTERM, then SIGKILL after grace_s; returns the exit status.
  int Terminate(double grace_s);

  const std::string& command() const { return command_; }

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  std::optional<int> status_;
  std::string command_;
};

/// A watchdog process that kills every process group added to it once its creator has ended,
/// however it ended (it waits for the end of a pipe only the creator holds). A process that
/// leaves its group (setsid, setpgid) escapes it.
class GroupGuard {
 public:
  /// Forks the watchdog; create it before any other child. Throws std::runtime_error.
  GroupGuard();
  /// Closes the pipe: the watchdog kills the groups still alive and exits.
  ~GroupGuard();
  GroupGuard(const GroupGuard&) = delete;
  GroupGuard& operator=(const GroupGuard&) = delete;

  /// Adds the process group pgid to the groups killed when the creator ends.
  void Add(pid_t pgid);

 private:
  int pipe_fd_ = -1;
  pid_t pid_ = -1;
};

}  // namespace arena::launch
