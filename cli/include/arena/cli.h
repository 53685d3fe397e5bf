// Command-line options every Arena program has: --version and --log-level.
#pragma once

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <string>

#include "arena/version.h"

namespace arena::cli {

/// Adds --version (prints "PROGRAM VERSION" and exits 0) and --log-level (stored in `level`) to `app`.
inline void AddStandardOptions(CLI::App& app, const std::string& program, std::string& level) {
  app.set_version_flag("--version", program + " " + kVersion, "print the version and exit");
  app.add_option("--log-level", level, "stderr log level: trace, debug, info, warn, error, critical, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();
}

/// Makes spdlog's default logger write to stderr, named `program`, at `level` (one AddStandardOptions accepts).
inline void StartLogging(const std::string& program, const std::string& level) {
  spdlog::set_default_logger(spdlog::stderr_color_mt(program));
  spdlog::set_level(spdlog::level::from_str(level));
}

}  // namespace arena::cli
