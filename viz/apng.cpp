#include "apng.hpp"

#include <zlib.h>

#include <stdexcept>
#include <vector>

namespace crumble {
namespace {

constexpr char kSignature[] = "\x89PNG\r\n\x1a\n";  // 8 bytes

void put32(std::string& s, std::uint32_t v) {  // big-endian, as every PNG integer
  for (int shift = 24; shift >= 0; shift -= 8) s += char((v >> shift) & 0xFF);
}
void put16(std::string& s, std::uint16_t v) {
  s += char(v >> 8);
  s += char(v & 0xFF);
}
std::uint32_t get32(const std::string& s, std::size_t at) {
  return std::uint32_t(std::uint8_t(s[at])) << 24 | std::uint32_t(std::uint8_t(s[at + 1])) << 16 |
         std::uint32_t(std::uint8_t(s[at + 2])) << 8 | std::uint32_t(std::uint8_t(s[at + 3]));
}

struct Chunk {
  std::string type, data;
};

// The chunks of a PNG file, in order; checks the signature and that every chunk fits.
std::vector<Chunk> chunks_of(const std::string& png) {
  if (png.compare(0, 8, kSignature, 8) != 0) throw std::invalid_argument("not a PNG file");
  std::vector<Chunk> out;
  std::size_t at = 8;
  while (at + 12 <= png.size()) {
    const std::uint32_t n = get32(png, at);
    if (at + 12 + std::size_t(n) > png.size()) break;
    out.push_back({png.substr(at + 4, 4), png.substr(at + 8, n)});
    at += 12 + std::size_t(n);
    if (out.back().type == "IEND") return out;
  }
  throw std::invalid_argument("truncated PNG file (no IEND chunk)");
}

}  // namespace

ApngWriter::ApngWriter(const std::string& path, int frames, int fps)
    : path_(path), out_(path, std::ios::binary | std::ios::trunc), frames_(frames), fps_(fps) {
  if (frames < 1) throw std::invalid_argument(path + ": a movie needs at least one picture");
  if (fps < 1 || fps > 100) {
    throw std::invalid_argument(path + ": " + std::to_string(fps) +
                                " pictures per second, allowed 1 to 100");
  }
  if (!out_) throw std::runtime_error(path + ": cannot write the movie");
  out_.write(kSignature, 8);
}

void ApngWriter::chunk(const char type[4], const std::string& data) {
  std::string bytes;
  put32(bytes, std::uint32_t(data.size()));
  bytes.append(type, 4);
  bytes += data;
  // The CRC covers the type and the data (PNG specification, section 5.3).
  const auto* p = reinterpret_cast<const Bytef*>(bytes.data() + 4);
  put32(bytes, std::uint32_t(crc32(crc32(0L, Z_NULL, 0), p, uInt(4 + data.size()))));
  out_.write(bytes.data(), std::streamsize(bytes.size()));
}

void ApngWriter::add(const std::string& png) {
  if (added_ == frames_) throw std::logic_error(path_ + ": more pictures than announced");
  const std::vector<Chunk> in = chunks_of(png);
  if (in.empty() || in[0].type != "IHDR" || in[0].data.size() != 13) {
    throw std::invalid_argument(path_ + ": picture " + std::to_string(added_) + " has no IHDR");
  }
  if (added_ == 0) {
    ihdr_ = in[0].data;
    chunk("IHDR", ihdr_);
    std::string actl;
    put32(actl, std::uint32_t(frames_));
    put32(actl, 0);  // plays: 0 = loop for ever
    chunk("acTL", actl);
  } else if (in[0].data != ihdr_) {
    throw std::invalid_argument(path_ + ": picture " + std::to_string(added_) +
                                " differs in size or colour type from the first");
  }
  std::string fctl;
  put32(fctl, sequence_++);
  fctl.append(ihdr_, 0, 8);  // width, height: the whole canvas
  put32(fctl, 0);            // x offset
  put32(fctl, 0);            // y offset
  put16(fctl, 1);            // delay numerator: 1/fps s
  put16(fctl, std::uint16_t(fps_));
  fctl += char(0);  // dispose: none (the next picture covers the canvas)
  fctl += char(0);  // blend: source (replace)
  chunk("fcTL", fctl);
  for (const Chunk& c : in) {
    if (c.type != "IDAT") continue;
    if (added_ == 0) {
      chunk("IDAT", c.data);
    } else {
      std::string fdat;
      put32(fdat, sequence_++);
      chunk("fdAT", fdat + c.data);
    }
  }
  ++added_;
}

void ApngWriter::finish() {
  if (added_ != frames_) {
    throw std::logic_error(path_ + ": " + std::to_string(added_) + " of " +
                           std::to_string(frames_) + " pictures added");
  }
  chunk("IEND", "");
  out_.close();
  if (out_.fail()) throw std::runtime_error(path_ + ": cannot write the movie");
}

}  // namespace crumble
