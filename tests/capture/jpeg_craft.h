#pragma once
// Hostile JPEGs made byte by byte: the exact inputs of issue 13.
#include <cstdint>
#include <string>
#include <vector>

namespace headcast::capture::testing {

// A 156-byte baseline greyscale JPEG whose frame header declares width x height pixels
// (SOI, one quantisation table, SOF0, SOS, 60 bytes of entropy data, EOI). Its header is
// valid; decoding it fully would need width * height * 3 bytes of output.
inline std::string jpeg_declaring(int width, int height) {
  std::vector<uint8_t> b = {0xFF, 0xD8,                     // SOI
                            0xFF, 0xDB, 0x00, 0x43, 0x00};  // DQT, 67 bytes, table 0, 8-bit
  for (int i = 0; i < 64; ++i) b.push_back(1);
  const std::vector<uint8_t> sof = {0xFF,
                                    0xC0,
                                    0x00,
                                    0x0B,
                                    0x08,  // SOF0, 11 bytes, 8-bit
                                    static_cast<uint8_t>(height >> 8),
                                    static_cast<uint8_t>(height & 0xFF),
                                    static_cast<uint8_t>(width >> 8),
                                    static_cast<uint8_t>(width & 0xFF),
                                    0x01,
                                    0x01,
                                    0x11,
                                    0x00};  // 1 component: id 1, 1x1, table 0
  b.insert(b.end(), sof.begin(), sof.end());
  const std::vector<uint8_t> sos = {0xFF, 0xDA, 0x00, 0x08, 0x01, 0x01, 0x00, 0x00, 0x3F, 0x00};
  b.insert(b.end(), sos.begin(), sos.end());
  while (b.size() < 154) b.push_back(0x00);
  b.push_back(0xFF);
  b.push_back(0xD9);  // EOI
  return {b.begin(), b.end()};
}

}  // namespace headcast::capture::testing
