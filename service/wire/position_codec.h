#pragma once
// The vertex-position encodings of MeshUpdate (proto/headcast/v1/headcast.proto), without
// protobuf, so the daemon, the client and the benchmark share one tested implementation.
//
// INT16_DELTA, exactly: d = p - base (metres); per axis a, q = round((d - offset[a]) /
// scale[a]) as int16, with scale[a] = max(kDeltaStepM, range[a] / 65534); stored planar
// (q of every position for x, then y, then z), each plane as successive differences
// (int16, wrapping), then all low bytes followed by all high bytes, then zlib (deflate)
// if that is smaller. Why: a mesh update must stay under 100 KB, and plain int16 of the
// 25959 exported positions is 156 KB. Neighbouring vertex ids lie close on the ICT mesh,
// so the differences are small and the high bytes nearly constant, which deflate squeezes:
// 77-83 KB for sampled identities (tests/service/wire/position_codec_test.cpp).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace headcast::wire {

enum class Encoding { kFloat32 = 1, kInt16 = 2, kInt16Delta = 3 };  // = proto's values

// 10 micrometres: ~1/12 of a 2048-texel on the face, far below what anyone can see.
constexpr float kDeltaStepM = 1e-5f;

struct EncodedPositions {
  Encoding encoding = Encoding::kFloat32;
  std::string bytes;
  std::array<float, 3> scale{1, 1, 1}, offset{0, 0, 0};
  bool deflated = false;
};

// positions: 3 floats per position, metres; base: the same size (INT16_DELTA only).
EncodedPositions encode_positions(const std::vector<float>& positions, const std::vector<float>& base,
                                  Encoding encoding);
// Throws headcast::Error if the bytes do not match num_positions (or do not inflate).
std::vector<float> decode_positions(const EncodedPositions& e, const std::vector<float>& base, size_t num_positions);

}  // namespace headcast::wire
