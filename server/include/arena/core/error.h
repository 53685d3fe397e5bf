#pragma once
#include <stdexcept>
#include <string>

namespace arena {

/// A bad input file (map image, map YAML, world file): names the file and the problem.
class LoadError : public std::runtime_error {
 public:
  LoadError(std::string file, std::string problem)
      : std::runtime_error(file + ": " + problem), file_(std::move(file)), problem_(std::move(problem)) {}
  const std::string& file() const { return file_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  std::string problem_;
};

}  // namespace arena
