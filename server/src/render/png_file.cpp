#include "png_file.h"

#include <zlib.h>

#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace arena {

namespace {

void Put32(std::string& out, uint32_t v) {
  for (int shift : {24, 16, 8, 0}) out.push_back(char(v >> shift));
}

// a PNG chunk: length, type, data, and the CRC of type and data
void Chunk(std::string& out, const char* type, const unsigned char* data, size_t size) {
  Put32(out, uint32_t(size));
  const size_t at = out.size();
  out.append(type, 4);
  out.append(reinterpret_cast<const char*>(data), size);
  Put32(out, uint32_t(crc32(0, reinterpret_cast<const Bytef*>(out.data() + at), uInt(size + 4))));
}

}  // namespace

void WritePng(const std::filesystem::path& path, int width, int height, const unsigned char* bgr, size_t stride) {
  // each row: filter type 0 (none), then its RGB pixels
  const size_t row = 1 + size_t(width) * 3;
  std::vector<unsigned char> raw(row * size_t(height));
  for (int y = 0; y < height; ++y) {
    unsigned char* out = &raw[row * size_t(y)];
    const unsigned char* in = bgr + stride * size_t(y);
    out[0] = 0;
    for (int x = 0; x < width; ++x) {
      out[1 + 3 * x] = in[3 * x + 2];
      out[2 + 3 * x] = in[3 * x + 1];
      out[3 + 3 * x] = in[3 * x];
    }
  }
  uLongf packed_size = compressBound(uLong(raw.size()));
  std::vector<unsigned char> packed(packed_size);
  if (compress2(packed.data(), &packed_size, raw.data(), uLong(raw.size()), Z_BEST_SPEED) != Z_OK)
    throw std::runtime_error(path.string() + ": cannot compress the PNG");
  const unsigned char header[13] = {uint8_t(width >> 24),
                                    uint8_t(width >> 16),
                                    uint8_t(width >> 8),
                                    uint8_t(width),
                                    uint8_t(height >> 24),
                                    uint8_t(height >> 16),
                                    uint8_t(height >> 8),
                                    uint8_t(height),
                                    8,  // bits per sample
                                    2,  // colour type: RGB
                                    0,
                                    0,
                                    0};  // deflate, adaptive filtering (type 0 on every row), no interlace
  std::string file("\x89PNG\r\n\x1a\n", 8);
  Chunk(file, "IHDR", header, sizeof header);
  Chunk(file, "IDAT", packed.data(), packed_size);
  Chunk(file, "IEND", nullptr, 0);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(file.data(), std::streamsize(file.size()));
  if (!out) throw std::runtime_error(path.string() + ": cannot write PNG");
}

}  // namespace arena
