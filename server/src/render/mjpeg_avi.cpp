#include "mjpeg_avi.h"

#include <stb/stb_image_write.h>

#include <cmath>
#include <stdexcept>

namespace arena {

namespace {

// AVI field offsets from the start of the file, for the values known only at the end
constexpr std::streamoff kRiffSize = 4, kTotalFrames = 48, kLargestChunk = 60, kStreamLength = 140, kStreamBuffer = 144,
                         kMoviSize = 216;

void Put32(std::ostream& out, uint32_t v) {
  const char b[4] = {char(v), char(v >> 8), char(v >> 16), char(v >> 24)};
  out.write(b, 4);
}
void Put16(std::ostream& out, uint16_t v) {
  const char b[2] = {char(v), char(v >> 8)};
  out.write(b, 2);
}
void Tag(std::ostream& out, const char (&fourcc)[5]) { out.write(fourcc, 4); }

}  // namespace

MjpegAviWriter::MjpegAviWriter(const std::filesystem::path& path, int width, int height, double fps)
    : path_(path), out_(path, std::ios::binary | std::ios::trunc), width_(width), height_(height) {
  if (!out_) throw std::runtime_error(path.string() + ": cannot create the video file");
  const uint32_t rate = uint32_t(std::lround(fps * 1000)), w = uint32_t(width), h = uint32_t(height);
  Tag(out_, "RIFF");
  Put32(out_, 0);  // kRiffSize
  Tag(out_, "AVI ");
  Tag(out_, "LIST");
  Put32(out_, 4 + 8 + 56 + 8 + 4 + 8 + 56 + 8 + 40);
  Tag(out_, "hdrl");
  Tag(out_, "avih");
  Put32(out_, 56);
  Put32(out_, uint32_t(std::lround(1e6 / fps)));  // microseconds per frame
  Put32(out_, 0);                                 // max bytes per second
  Put32(out_, 0);                                 // padding granularity
  Put32(out_, 0x10);                              // AVIF_HASINDEX
  Put32(out_, 0);                                 // kTotalFrames
  Put32(out_, 0);                                 // initial frames
  Put32(out_, 1);                                 // streams
  Put32(out_, 0);                                 // kLargestChunk: suggested buffer size
  Put32(out_, w);
  Put32(out_, h);
  for (int i = 0; i < 4; ++i) Put32(out_, 0);
  Tag(out_, "LIST");
  Put32(out_, 4 + 8 + 56 + 8 + 40);
  Tag(out_, "strl");
  Tag(out_, "strh");
  Put32(out_, 56);
  Tag(out_, "vids");
  Tag(out_, "MJPG");
  Put32(out_, 0);     // flags
  Put16(out_, 0);     // priority
  Put16(out_, 0);     // language
  Put32(out_, 0);     // initial frames
  Put32(out_, 1000);  // scale: rate / scale = frames per second
  Put32(out_, rate);
  Put32(out_, 0);           // start
  Put32(out_, 0);           // kStreamLength
  Put32(out_, 0);           // kStreamBuffer
  Put32(out_, 0xffffffff);  // quality: the codec's default
  Put32(out_, 0);           // sample size: varies
  Put16(out_, 0);
  Put16(out_, 0);
  Put16(out_, uint16_t(w));
  Put16(out_, uint16_t(h));
  Tag(out_, "strf");  // BITMAPINFOHEADER
  Put32(out_, 40);
  Put32(out_, 40);
  Put32(out_, w);
  Put32(out_, h);
  Put16(out_, 1);
  Put16(out_, 24);
  Tag(out_, "MJPG");
  Put32(out_, w * h * 3);
  for (int i = 0; i < 4; ++i) Put32(out_, 0);
  Tag(out_, "LIST");
  Put32(out_, 0);  // kMoviSize
  movi_at_ = out_.tellp();
  Tag(out_, "movi");
  if (!out_ || movi_at_ != kMoviSize + 4) throw std::runtime_error(path.string() + ": cannot write the video file");
}

MjpegAviWriter::~MjpegAviWriter() {
  try {
    Finish();
  } catch (...) {
    // a destructor cannot report: the file keeps its frames without an index
  }
}

void MjpegAviWriter::Write(const unsigned char* bgr) {
  const size_t n = size_t(width_) * height_;
  rgb_.resize(n * 3);
  for (size_t p = 0; p < n; ++p) {
    rgb_[3 * p] = bgr[3 * p + 2];
    rgb_[3 * p + 1] = bgr[3 * p + 1];
    rgb_[3 * p + 2] = bgr[3 * p];
  }
  jpeg_.clear();
  auto append = [](void* ctx, void* data, int size) {
    auto* jpeg = static_cast<std::vector<unsigned char>*>(ctx);
    jpeg->insert(jpeg->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
  };
  if (!stbi_write_jpg_to_func(append, &jpeg_, width_, height_, 3, rgb_.data(), 90))
    throw std::runtime_error(path_.string() + ": cannot encode a video frame");
  const uint32_t size = uint32_t(jpeg_.size());
  index_.push_back({uint32_t(out_.tellp() - movi_at_), size});
  largest_ = std::max(largest_, size);
  Tag(out_, "00dc");
  Put32(out_, size);
  out_.write(reinterpret_cast<const char*>(jpeg_.data()), std::streamsize(size));
  if (size % 2) out_.put(0);  // chunks are padded to even sizes
  if (!out_) throw std::runtime_error(path_.string() + ": cannot write a video frame");
}

void MjpegAviWriter::Finish() {
  if (!out_.is_open()) return;
  const std::streamoff movi_end = out_.tellp();
  Tag(out_, "idx1");
  Put32(out_, uint32_t(16 * index_.size()));
  for (const Chunk& c : index_) {
    Tag(out_, "00dc");
    Put32(out_, 0x10);  // AVIIF_KEYFRAME: every MJPG frame stands alone
    Put32(out_, c.offset);
    Put32(out_, c.size);
  }
  const std::streamoff end = out_.tellp();
  auto patch = [&](std::streamoff at, uint32_t v) {
    out_.seekp(at);
    Put32(out_, v);
  };
  patch(kRiffSize, uint32_t(end - 8));
  patch(kTotalFrames, uint32_t(index_.size()));
  patch(kLargestChunk, largest_);
  patch(kStreamLength, uint32_t(index_.size()));
  patch(kStreamBuffer, largest_);
  patch(kMoviSize, uint32_t(movi_end - kMoviSize - 4));
  out_.close();
}

}  // namespace arena
