// Map images through the map loader: the bytes are written to a file (the loader reads
// files) and loaded as a PNG, PGM or BMP; any bytes give a grid or a LoadError.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "arena/core/error.h"
#include "arena/core/map.h"

namespace {

// the file the loader reads, in memory when there is a tmpfs (on disk an input costs
// milliseconds), removed at exit
struct ScratchFile {
  ScratchFile() {
    const std::filesystem::path shm = "/dev/shm";
    const auto dir = std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path();
    path = dir / ("arena_fuzz_map_" + std::to_string(::getpid()) + ".img");
  }
  ~ScratchFile() {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
  }
  std::filesystem::path path;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const ScratchFile scratch;
  const std::filesystem::path& file = scratch.path;
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  arena::BitmapDef def{file, 0.1};
  def.negate = size % 2 == 1;
  try {
    const arena::OccupancyGrid grid = arena::LoadBitmap(def);
    if (grid.width <= 0 || grid.height <= 0 || grid.cells.size() != size_t(grid.width) * size_t(grid.height))
      std::abort();
  } catch (const arena::LoadError&) {
  }
  return 0;
}
