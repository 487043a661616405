// An animated PNG (APNG) from PNG pictures of one size: the movie of crumble-render --movie.
// The format (the APNG specification of the Mozilla wiki, an extension of PNG that every current
// browser, ffmpeg and Pillow read): the PNG signature and the first picture's IHDR, an acTL chunk
// (frame count, plays), then per picture an fcTL chunk (its size, offset and display time) and
// its image data, as IDAT chunks for the first picture and as fdAT chunks (IDAT data behind a
// sequence number) for the others, then IEND. Viewers that know only PNG show the first picture.
#pragma once
#include <cstdint>
#include <fstream>
#include <string>

namespace crumble {

class ApngWriter {
 public:
  // Starts `path` for `frames` pictures, each shown 1/fps s, looping. Throws std::runtime_error
  // when the file cannot be written, std::invalid_argument for frames < 1 or fps outside 1-100.
  ApngWriter(const std::string& path, int frames, int fps);
  // Appends one picture: the bytes of a complete PNG file. Throws std::invalid_argument when
  // it is not a PNG, or its IHDR (size, depth, colour type) differs from the first picture's.
  void add(const std::string& png);
  // Ends the file; throws std::logic_error when fewer pictures were added than announced.
  void finish();

 private:
  void chunk(const char type[4], const std::string& data);

  std::string path_;
  std::ofstream out_;
  int frames_, fps_, added_ = 0;
  std::uint32_t sequence_ = 0;  // the fcTL/fdAT sequence number
  std::string ihdr_;            // the first picture's IHDR data
};

}  // namespace crumble
