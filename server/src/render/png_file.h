#pragma once
// PNG files written with zlib: 8-bit RGB, no per-row filter, zlib's fastest level. Every trial
// writes a picture; stb_image_write's own deflate took 8% of a trial's CPU time (bench/README.md).
#include <filesystem>

namespace arena {

/// Writes `height` rows of `width` BGR pixels, row r at bgr + r * stride, as an RGB PNG; throws
/// std::runtime_error naming the file when it cannot be written.
void WritePng(const std::filesystem::path& path, int width, int height, const unsigned char* bgr, size_t stride);

}  // namespace arena
