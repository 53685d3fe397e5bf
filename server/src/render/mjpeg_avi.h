#pragma once
// A Motion-JPEG video in an AVI (RIFF) container, written frame by frame: JPEG frames by
// stb_image_write, the container by hand. It keeps the renderer off OpenCV's video and image
// codecs, whose ~230 shared libraries cost every arena-server start 0.3 s (bench/README.md).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

namespace arena {

class MjpegAviWriter {
 public:
  /// Opens `path` for frames of width x height at `fps`; throws std::runtime_error naming it
  /// when it cannot be created.
  MjpegAviWriter(const std::filesystem::path& path, int width, int height, double fps);
  /// Writes the index and the frame counts (a file not closed has frames but no index).
  ~MjpegAviWriter();
  MjpegAviWriter(const MjpegAviWriter&) = delete;
  MjpegAviWriter& operator=(const MjpegAviWriter&) = delete;

  /// Appends one frame of 8-bit BGR rows, width * height * 3 bytes.
  void Write(const unsigned char* bgr);
  int frames() const { return int(index_.size()); }

 private:
  void Finish();
  std::filesystem::path path_;
  std::ofstream out_;
  int width_, height_;
  std::streamoff movi_at_ = 0;  // the 'movi' list's type field, which index offsets count from
  struct Chunk {
    uint32_t offset, size;
  };
  std::vector<Chunk> index_;
  uint32_t largest_ = 0;
  std::vector<unsigned char> rgb_, jpeg_;
};

}  // namespace arena
