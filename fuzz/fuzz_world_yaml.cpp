// World files: any text gives a WorldDef or a LoadError, nothing else (no other exception,
// no crash, no hang). Relative map paths resolve against fuzz/maps/: 34 x 34 px copies of the maps,
// since decoding a 333 x 333 image would take most of each run (fuzz_map_image fuzzes the decoder).
#include <cstdint>
#include <filesystem>
#include <string>

#include "arena/core/error.h"
#include "arena/core/world_def.h"

// ASan records two frames per allocation (default 30). Debian's yaml-cpp is built without frame
// pointers, so the fast unwinder reads garbage beyond the caller and nearly every allocation
// made a new entry in ASan's never-freed stack depot: the process grew by 1 MB per ~1,300 inputs,
// toward libFuzzer's 2 GB limit near 2 M. ASAN_OPTIONS overrides this, e.g. to rerun a finding.
extern "C" const char* __asan_default_options() { return "malloc_context_size=2"; }

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    arena::ParseWorld(text, ARENA_FUZZ_MAP_DIR, "fuzz.yaml");
  } catch (const arena::LoadError&) {
  }
  return 0;
}
