#include "arena/protocol/crumbs.h"

#include <exception>
#include <limits>
#include <stdexcept>

#include "json.h"

namespace arena::protocol {

namespace {

// bytes one crumb adds to a datagram's "crumbs" array, not counting the separating comma
std::size_t EncodedCrumbBytes(const Crumb& crumb, std::string& scratch) {
  scratch.clear();
  scratch += '[';
  detail::AppendDouble(scratch, crumb.x_m);
  scratch += ',';
  detail::AppendDouble(scratch, crumb.y_m);
  scratch += ',';
  detail::AppendDouble(scratch, crumb.heading_rad);
  scratch += ',';
  detail::AppendDouble(scratch, crumb.time_s);
  scratch += ']';
  return scratch.size();
}

}  // namespace

std::vector<CrumbDatagram> ChunkCrumbs(std::string_view run, int sender, std::uint32_t first_seq,
                                       const std::vector<Crumb>& crumbs, std::size_t max_bytes) {
  std::vector<CrumbDatagram> out;
  if (crumbs.empty()) return out;

  // an upper bound on the header: every chunk holds at least one crumb, so part and parts
  // never exceed crumbs.size(), and seq has at most the digits of UINT32_MAX
  const int bound = crumbs.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())
                        ? std::numeric_limits<int>::max()
                        : static_cast<int>(crumbs.size());
  CrumbDatagram probe;
  probe.run = std::string(run);
  probe.sender = sender;
  probe.seq = std::numeric_limits<std::uint32_t>::max();
  probe.part = bound;
  probe.parts = bound;
  const std::size_t header_bytes = EncodeDatagram(probe).size();

  // greedy fill: a crumb joins the current chunk while the bound still fits in max_bytes
  std::string scratch;
  std::size_t used = header_bytes;
  for (const Crumb& crumb : crumbs) {
    const std::size_t bytes = EncodedCrumbBytes(crumb, scratch);
    if (header_bytes + bytes > max_bytes) {
      throw std::invalid_argument("ChunkCrumbs: max_bytes " + std::to_string(max_bytes) +
                                  " cannot hold a datagram with one crumb (" + std::to_string(header_bytes + bytes) +
                                  " bytes)");
    }
    const bool fits = !out.empty() && used + 1 + bytes <= max_bytes;
    if (fits) {
      out.back().crumbs.push_back(crumb);
      used += 1 + bytes;
    } else {
      CrumbDatagram d;
      d.run = probe.run;
      d.sender = sender;
      d.crumbs.push_back(crumb);
      out.push_back(std::move(d));
      used = header_bytes + bytes;
    }
  }

  // number the chunks; seq wraps modulo 2^32 like any uint32_t
  const int parts = static_cast<int>(out.size());
  for (int i = 0; i < parts; ++i) {
    CrumbDatagram& d = out[static_cast<std::size_t>(i)];
    d.seq = first_seq + static_cast<std::uint32_t>(i);
    d.part = i;
    d.parts = parts;
  }
  return out;
}

std::string EncodeDatagram(const CrumbDatagram& datagram) {
  std::string out;
  out.reserve(96 + datagram.run.size() + datagram.crumbs.size() * 80);
  detail::WriteDatagram(datagram, out);
  return out;
}

DecodeResult<CrumbDatagram> DecodeDatagram(std::string_view text) {
  try {
    if (text.size() > kMaxDatagramBytes) {
      return DecodeError{ErrorCode::kLineTooLong, "datagram: " + std::to_string(text.size()) + " bytes, the limit is " +
                                                      std::to_string(kMaxDatagramBytes)};
    }
    detail::Json tree;
    if (auto error = detail::ParseJson(text, tree)) return detail::ToDecodeError(*error, "datagram", "datagram: ");
    if (!tree.is_object()) {
      return DecodeError{ErrorCode::kMalformedJson, "datagram: expected a JSON object"};
    }
    const detail::Path root{nullptr, "datagram", 0, false};
    return detail::ReadDatagram(tree, root);
  } catch (detail::Failure& failure) {
    return DecodeError{failure.code, std::move(failure.message)};
  } catch (const std::exception& e) {
    return DecodeError{ErrorCode::kInternal, std::string("datagram: ") + e.what()};
  }
}

}  // namespace arena::protocol
