#include "arena/core/map.h"

#include <stb/stb_image.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <string_view>

#include "arena/core/error.h"

namespace arena {

bool OccupancyGrid::OccupiedAt(const Vec2& p) const {
  const Vec2 c = (p - origin_m) / resolution_m;
  return Occupied(int(std::floor(c.x())), int(std::floor(c.y())));
}

void RequireRegularFile(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) throw LoadError(path.string(), what + " not found");
  if (ec) throw LoadError(path.string(), what + " cannot be read: " + ec.message());
  // a FIFO or device would block or never end the read
  if (status.type() != std::filesystem::file_type::regular)
    throw LoadError(path.string(), what + " is not a regular file");
}

OccupancyGrid LoadBitmap(const BitmapDef& def) {
  const std::string file = def.image.string();
  RequireRegularFile(def.image, "map image");
  if (!(def.resolution_m > 1e-4 && def.resolution_m <= 100.0))
    throw LoadError(file, "resolution " + std::to_string(def.resolution_m) + " m/pixel is outside (0.0001, 100]");
  if (!(def.free_thresh >= 0 && def.occupied_thresh <= 1 && def.free_thresh <= def.occupied_thresh))
    throw LoadError(file, "thresholds must satisfy 0 <= free_thresh <= occupied_thresh <= 1");
  if (!def.origin_m.allFinite()) throw LoadError(file, "origin is not finite");

  char magic[4] = {};
  std::ifstream(def.image, std::ios::binary).read(magic, sizeof magic);
  // check the header before decoding so an absurd size fails fast, without the allocation
  int w = 0, h = 0, channels = 0;
  if (!stbi_info(file.c_str(), &w, &h, &channels))
    throw LoadError(file, std::string("not a readable PNG, PGM or BMP image (") + stbi_failure_reason() + ")");
  // only the documented formats reach the decoder: stb_image's PPM path crashes on some
  // headers (fuzz_map_image), and its other formats are not part of the world-file contract
  const bool png = std::string_view(magic, 4) == "\x89PNG", bmp = std::string_view(magic, 2) == "BM";
  const bool pgm = magic[0] == 'P' && magic[1] == '5';
  if (!png && !bmp && !pgm) throw LoadError(file, "not a PNG, PGM or BMP image");
  if (stbi_is_16_bit(file.c_str())) throw LoadError(file, "16-bit images are not supported (8-bit grey or colour)");
  const std::string size = std::to_string(w) + "x" + std::to_string(h);
  if (w <= 0 || h <= 0 || w > kMaxGridSide || h > kMaxGridSide)
    throw LoadError(file,
                    "image size " + size + " is outside the accepted 1.." + std::to_string(kMaxGridSide) + " per side");
  if (int64_t(w) * h > kMaxGridCells)
    throw LoadError(file, "image size " + size + " has " + std::to_string(int64_t(w) * h) + " cells, at most " +
                              std::to_string(kMaxGridCells));
  unsigned char* pixels = stbi_load(file.c_str(), &w, &h, &channels, 1);
  if (!pixels) throw LoadError(file, std::string("corrupt image: ") + stbi_failure_reason());

  OccupancyGrid grid;
  grid.width = w;
  grid.height = h;
  grid.resolution_m = def.resolution_m;
  grid.origin_m = def.origin_m;
  grid.cells.resize(size_t(w) * h);
  // occupancy probability as ROS defines it: dark is occupied unless negated
  for (int row = 0; row < h; ++row) {
    const int cy = h - 1 - row;  // the image's top row is the grid's top (+y)
    for (int cx = 0; cx < w; ++cx) {
      const double v = pixels[size_t(row) * w + cx] / 255.0;
      const double p = def.negate ? v : 1.0 - v;
      grid.cells[size_t(cy) * w + cx] = (p < def.free_thresh) ? 0 : 1;  // unknown counts as occupied
    }
  }
  stbi_image_free(pixels);
  return grid;
}

OccupancyGrid LoadRosMap(const std::filesystem::path& yaml_path) {
  const std::string file = yaml_path.string();
  RequireRegularFile(yaml_path, "map YAML");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw LoadError(file, std::string("invalid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw LoadError(file, "expected a mapping of map_server keys");
  static const std::set<std::string> kKeys = {"image",           "resolution",  "origin", "negate",
                                              "occupied_thresh", "free_thresh", "mode"};
  for (const auto& kv : root) {
    const std::string line = " (line " + std::to_string(kv.first.Mark().line + 1) + ")";
    if (!kv.first.IsScalar()) throw LoadError(file, "a key that is not a name" + line);
    const std::string key = kv.first.Scalar();
    if (!kKeys.count(key)) throw LoadError(file, "unknown key '" + key + "'" + line);
  }
  auto need = [&](const char* key) {
    if (!root[key]) throw LoadError(file, std::string("missing key '") + key + "'");
    return root[key];
  };
  BitmapDef def;
  try {
    const std::filesystem::path image = need("image").as<std::string>();
    def.image = image.is_absolute() ? image : yaml_path.parent_path() / image;
    def.resolution_m = need("resolution").as<double>();
    const YAML::Node origin = need("origin");
    if (!origin.IsSequence() || origin.size() < 2 || origin.size() > 3)
      throw LoadError(file, "key 'origin' must be [x, y] or [x, y, yaw]");
    def.origin_m = {origin[0].as<double>(), origin[1].as<double>()};
    if (!def.origin_m.allFinite()) throw LoadError(file, "key 'origin': not finite");
    if (origin.size() == 3 && origin[2].as<double>() != 0.0)
      throw LoadError(file, "key 'origin': a rotated map (yaw != 0) is not supported");
    if (root["negate"]) def.negate = root["negate"].as<int>() != 0;
    if (root["occupied_thresh"]) def.occupied_thresh = root["occupied_thresh"].as<double>();
    if (root["free_thresh"]) def.free_thresh = root["free_thresh"].as<double>();
    if (root["mode"]) {
      const std::string mode = root["mode"].as<std::string>();
      if (mode != "trinary" && mode != "scale")
        throw LoadError(file, "key 'mode': '" + mode + "' is not supported (trinary or scale)");
    }
  } catch (const YAML::Exception& e) {
    throw LoadError(file, std::string("bad value: ") + e.what());
  }
  return LoadBitmap(def);
}

OccupancyGrid GridFromAscii(std::string_view rows, double resolution_m, Vec2 origin_m) {
  std::vector<std::string_view> lines;
  size_t start = 0;
  while (start < rows.size()) {
    size_t end = rows.find('\n', start);
    if (end == std::string_view::npos) end = rows.size();
    if (end > start) lines.push_back(rows.substr(start, end - start));
    start = end + 1;
  }
  size_t width = 0;
  for (auto line : lines) width = std::max(width, line.size());
  if (lines.empty() || width == 0) throw LoadError("ascii map", "no cells");
  if (width > size_t(kMaxGridSide) || lines.size() > size_t(kMaxGridSide))
    throw LoadError("ascii map", std::to_string(width) + "x" + std::to_string(lines.size()) + " cells, at most " +
                                     std::to_string(kMaxGridSide) + " per side");
  if (int64_t(width) * int64_t(lines.size()) > kMaxGridCells)
    throw LoadError("ascii map", std::to_string(width) + "x" + std::to_string(lines.size()) + " cells, at most " +
                                     std::to_string(kMaxGridCells) + " in all");
  OccupancyGrid grid;
  grid.height = int(lines.size());
  grid.width = int(width);
  grid.resolution_m = resolution_m;
  grid.origin_m = origin_m;
  grid.cells.assign(size_t(grid.width) * grid.height, 0);
  for (int row = 0; row < grid.height; ++row)
    for (int cx = 0; cx < int(lines[row].size()); ++cx)
      grid.cells[size_t(grid.height - 1 - row) * grid.width + cx] = lines[row][cx] == '#';
  return grid;
}

std::vector<CellRect> MergeOccupiedCells(const OccupancyGrid& grid) {
  // runs of each row; a run identical in extent to an open rectangle in the row below
  // extends it upward, otherwise it opens a new rectangle
  std::vector<CellRect> done;
  std::vector<CellRect> open;  // rectangles ending at the previous row, sorted by x0
  for (int cy = 0; cy < grid.height; ++cy) {
    std::vector<CellRect> next;
    size_t o = 0;
    for (int cx = 0; cx < grid.width;) {
      if (!grid.Occupied(cx, cy)) {
        ++cx;
        continue;
      }
      const int x0 = cx;
      while (cx < grid.width && grid.Occupied(cx, cy)) ++cx;
      while (o < open.size() && open[o].x0 < x0) done.push_back(open[o++]);
      if (o < open.size() && open[o].x0 == x0 && open[o].x1 == cx) {
        CellRect r = open[o++];
        r.y1 = cy + 1;
        next.push_back(r);
      } else {
        next.push_back({x0, cy, cx, cy + 1});
      }
    }
    while (o < open.size()) done.push_back(open[o++]);
    open = std::move(next);
  }
  done.insert(done.end(), open.begin(), open.end());
  return done;
}

namespace {

// one-dimensional squared distance transform of a sampled function (Felzenszwalb and
// Huttenlocher, "Distance Transforms of Sampled Functions", 2012)
void Edt1d(const float* f, int n, float* d, int* v, float* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<float>::infinity();
  z[1] = std::numeric_limits<float>::infinity();
  for (int q = 1; q < n; ++q) {
    auto intersect = [&](int r) { return ((f[q] + float(q) * q) - (f[r] + float(r) * r)) / (2.0f * float(q - r)); };
    float s = intersect(v[k]);
    while (s <= z[k]) s = intersect(v[--k]);  // z[0] = -inf ends the loop (values are finite)
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<float>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const float dq = float(q - v[k]);
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

std::vector<uint8_t> ClearanceField(const OccupancyGrid& grid) {
  // square-to-square distance at offset (dx, dy) is sqrt(max(0,|dx|-1)^2 + max(0,|dy|-1)^2),
  // which equals the centre-to-centre distance to the occupied set dilated by one cell:
  // so dilate (3x3), then take the usual Euclidean distance transform of cell centres.
  // pad by one cell on every side: the outside of the grid is occupied
  const int w = grid.width + 2, h = grid.height + 2;
  const float kInf = 1e20f;
  std::vector<float> sq(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool near = false;
      for (int ny = y - 2; ny <= y && !near; ++ny)
        for (int nx = x - 2; nx <= x && !near; ++nx) near = grid.Occupied(nx, ny);
      sq[size_t(y) * w + x] = near ? 0.0f : kInf;
    }
  const int n = std::max(w, h);
  std::vector<float> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  // columns, then rows
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) f[y] = sq[size_t(y) * w + x];
    Edt1d(f.data(), h, d.data(), v.data(), z.data());
    for (int y = 0; y < h; ++y) sq[size_t(y) * w + x] = d[y];
  }
  for (int y = 0; y < h; ++y) {
    Edt1d(&sq[size_t(y) * w], w, d.data(), v.data(), z.data());
    std::copy(d.begin(), d.begin() + w, sq.begin() + size_t(y) * w);
  }
  std::vector<uint8_t> out(size_t(grid.width) * grid.height);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x)
      out[size_t(y) * grid.width + x] = uint8_t(std::min(255.0f, std::floor(std::sqrt(sq[size_t(y + 1) * w + x + 1]))));
  return out;
}

}  // namespace arena
