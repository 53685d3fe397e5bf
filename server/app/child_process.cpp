#include "child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace arena::launch {

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::string& log_path, bool capture_stdout) {
  for (const auto& a : argv) command_ += (command_.empty() ? "" : " ") + a;
  const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) throw std::runtime_error("cannot open log " + log_path + ": " + std::strerror(errno));
  int out[2] = {-1, -1};
  if (capture_stdout && ::pipe2(out, O_CLOEXEC) != 0) {
    ::close(log);
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    // the child: dies with its parent, leads its own group, logs to the file
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::setpgid(0, 0);
    ::dup2(capture_stdout ? out[1] : log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::execvp(args[0], args.data());
    const std::string why = std::string("exec ") + args[0] + ": " + std::strerror(errno) + "\n";
    (void)!::write(STDERR_FILENO, why.data(), why.size());
    ::_exit(127);
  }
  ::setpgid(pid_, pid_);  // also from the parent: no race with an early Signal()
  ::close(log);
  if (capture_stdout) {
    ::close(out[1]);
    stdout_fd_ = out[0];
  }
}

ChildProcess::~ChildProcess() {
  if (!status_) Terminate(1.0);
  if (stdout_fd_ >= 0) ::close(stdout_fd_);
}

std::optional<int> ChildProcess::Poll() {
  if (status_) return status_;
  int st = 0;
  const pid_t r = ::waitpid(pid_, &st, WNOHANG);
  if (r == pid_) status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return status_;
}

std::optional<int> ChildProcess::Wait(double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!Poll() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return status_;
}

void ChildProcess::Signal(int signo) {
  if (!status_) ::kill(-pid_, signo);
}

int ChildProcess::Terminate(double grace_s) {
  if (Poll()) return *status_;
  Signal(SIGTERM);
  if (!Wait(grace_s)) {
    Signal(SIGKILL);
    Wait(5.0);
  }
  return status_.value_or(-1);
}

GroupGuard::GroupGuard() {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    // the watchdog: its own group, so that killing the creator's group does not reach it
    ::setpgid(0, 0);
    for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) ::signal(s, SIG_IGN);
    ::close(fds[1]);
    if (const int null = ::open("/dev/null", O_RDWR); null >= 0) {
      ::dup2(null, STDIN_FILENO);
      ::dup2(null, STDOUT_FILENO);
    }
    std::vector<pid_t> groups;
    pid_t pgid = 0;
    for (;;) {
      const ssize_t n = ::read(fds[0], &pgid, sizeof pgid);
      if (n == ssize_t(sizeof pgid))
        groups.push_back(pgid);
      else if (n < 0 && errno == EINTR)
        continue;
      else
        break;  // the creator has ended: its end of the pipe is closed
    }
    for (pid_t g : groups) ::kill(-g, SIGKILL);
    ::_exit(0);
  }
  ::close(fds[0]);
  pipe_fd_ = fds[1];
}

GroupGuard::~GroupGuard() {
  ::close(pipe_fd_);
  int st = 0;
  ::waitpid(pid_, &st, 0);
}

void GroupGuard::Add(pid_t pgid) { (void)!::write(pipe_fd_, &pgid, sizeof pgid); }

}  // namespace arena::launch
