// The animated PNG writer of crumble-render --movie (viz/apng.cpp): the chunk sequence of the
// APNG format (acTL with the frame count, an fcTL before each picture, IDAT for the first and
// fdAT for the others, sequence numbers 0, 1, 2, ... without a gap, every CRC right), and its
// refusals: a picture of another size, bytes that are not a PNG, fewer pictures than announced.
#include <gtest/gtest.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkUnsignedCharArray.h>
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apng.hpp"

namespace {

// A w x h RGB picture filled with one grey level, as PNG bytes (VTK's encoder).
std::string png_of(int w, int h, unsigned char grey) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(w, h, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* p = static_cast<unsigned char*>(image->GetScalarPointer());
  for (int k = 0; k < 3 * w * h; ++k) p[k] = grey;
  vtkNew<vtkPNGWriter> writer;
  writer->WriteToMemoryOn();
  writer->SetInputData(image);
  writer->Write();
  vtkUnsignedCharArray* bytes = writer->GetResult();
  return std::string(reinterpret_cast<const char*>(bytes->GetPointer(0)),
                     std::size_t(bytes->GetNumberOfValues()));
}

std::uint32_t be32(const std::string& s, std::size_t at) {
  return std::uint32_t(std::uint8_t(s[at])) << 24 | std::uint32_t(std::uint8_t(s[at + 1])) << 16 |
         std::uint32_t(std::uint8_t(s[at + 2])) << 8 | std::uint32_t(std::uint8_t(s[at + 3]));
}

struct Chunk {
  std::string type, data;
};

// The chunks of a file, each CRC checked against zlib's crc32 of type and data.
std::vector<Chunk> chunks(const std::string& file) {
  std::vector<Chunk> out;
  EXPECT_EQ(file.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  for (std::size_t at = 8; at + 12 <= file.size();) {
    const std::uint32_t n = be32(file, at);
    const std::string body = file.substr(at + 4, 4 + n);
    const auto crc = std::uint32_t(crc32(0L, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size())));
    EXPECT_EQ(be32(file, at + 8 + n), crc) << "chunk " << out.size() << " " << body.substr(0, 4);
    out.push_back({body.substr(0, 4), body.substr(4)});
    at += 12 + n;
  }
  return out;
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const std::string kDir = CRUMBLE_BINARY_DIR "/test_apng";

}  // namespace

TEST(Apng, ChunksInTheOrderAndNumberingOfTheFormat) {
  std::filesystem::create_directories(kDir);
  const std::string path = kDir + "/three.png";
  crumble::ApngWriter movie(path, 3, 4);
  for (unsigned char g : {10, 120, 240}) movie.add(png_of(16, 12, g));
  movie.finish();
  const std::vector<Chunk> c = chunks(read(path));
  ASSERT_GE(c.size(), 9u);
  EXPECT_EQ(c.front().type, "IHDR");
  EXPECT_EQ(be32(c.front().data, 0), 16u);  // width
  EXPECT_EQ(be32(c.front().data, 4), 12u);  // height
  EXPECT_EQ(c[1].type, "acTL");
  EXPECT_EQ(be32(c[1].data, 0), 3u);  // frames
  EXPECT_EQ(be32(c[1].data, 4), 0u);  // plays: for ever
  EXPECT_EQ(c.back().type, "IEND");
  std::uint32_t next = 0;
  int fctl = 0, idat = 0, fdat = 0;
  for (const Chunk& k : c) {
    if (k.type == "fcTL") {
      EXPECT_EQ(be32(k.data, 0), next++);
      EXPECT_EQ(be32(k.data, 4), 16u);
      EXPECT_EQ(be32(k.data, 8), 12u);
      EXPECT_EQ(std::uint8_t(k.data[20]) << 8 | std::uint8_t(k.data[21]), 1);  // delay 1/4 s
      EXPECT_EQ(std::uint8_t(k.data[22]) << 8 | std::uint8_t(k.data[23]), 4);
      ++fctl;
    } else if (k.type == "fdAT") {
      EXPECT_EQ(be32(k.data, 0), next++);
      EXPECT_GT(fctl, 1) << "fdAT belongs to the second picture on";
      ++fdat;
    } else if (k.type == "IDAT") {
      EXPECT_EQ(fctl, 1) << "IDAT holds the first picture only";
      ++idat;
    }
  }
  EXPECT_EQ(fctl, 3);
  EXPECT_GE(idat, 1);
  EXPECT_GE(fdat, 2);
}

TEST(Apng, RefusesWhatItCannotWrite) {
  std::filesystem::create_directories(kDir);
  crumble::ApngWriter movie(kDir + "/bad.png", 2, 10);
  movie.add(png_of(16, 12, 50));
  try {
    movie.add(png_of(20, 12, 50));
    ADD_FAILURE() << "a picture of another size was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("differs in size"), std::string::npos) << e.what();
  }
  EXPECT_THROW(movie.add("not a png at all"), std::invalid_argument);
  EXPECT_THROW(movie.finish(), std::logic_error);  // 1 of 2 pictures
  EXPECT_THROW(crumble::ApngWriter(kDir + "/none.png", 0, 10), std::invalid_argument);
  EXPECT_THROW(crumble::ApngWriter(kDir + "/slow.png", 2, 0), std::invalid_argument);
}
