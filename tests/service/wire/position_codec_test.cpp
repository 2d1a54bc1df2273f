// The MeshUpdate position encodings: fixed byte sequences for a tiny input (the wire format
// that headcast.proto documents, byte for byte), round trips within the documented step
// (10 micrometres, a literal here, not the encoder's constant), and the size that keeps a
// mesh update under 100 KB.
#include <gtest/gtest.h>

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <random>

#include "core/avatar/avatar_topology.h"
#include "core/model/face_model.h"
#include "service/wire/position_codec.h"

namespace headcast::wire {
namespace {

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

// A plausible person: the neutral head plus random identity coefficients.
std::vector<float> person(uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0, 1);
  std::vector<float> c(40);
  for (float& x : c) x = n(rng);
  return model().shape(c);
}

float max_error(const std::vector<float>& a, const std::vector<float>& b) {
  float e = 0;
  for (size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

TEST(PositionCodec, EveryEncodingRoundTripsWithinItsStep) {
  const AvatarTopology t = AvatarTopology::build(model());
  const std::vector<float> p = t.positions_m(person(1));
  const size_t n = t.num_positions();
  const auto f = encode_positions(p, t.base_positions_m, Encoding::kFloat32);
  EXPECT_EQ(decode_positions(f, t.base_positions_m, n), p);
  const auto q = encode_positions(p, t.base_positions_m, Encoding::kInt16);
  EXPECT_LE(max_error(decode_positions(q, t.base_positions_m, n), p), 0.51f * *std::max_element(q.scale.begin(), q.scale.end()));
  const auto d = encode_positions(p, t.base_positions_m, Encoding::kInt16Delta);
  // The proto promises 10 micrometre steps for heads (their deltas span far less than
  // 65534 steps): a coarser step is a wire-format change, not a tuning.
  EXPECT_LE(max_error(decode_positions(d, t.base_positions_m, n), p), 0.51f * 1e-5f + 1e-7f);
  for (float s : d.scale) EXPECT_FLOAT_EQ(s, 1e-5f);
}

std::string hex(const std::string& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) {
    if (!out.empty()) out += ' ';
    out += digits[c >> 4];
    out += digits[c & 15];
  }
  return out;
}

// Three positions, written out by hand from the layout in headcast.proto. In metres, the
// deltas from the base are x: 0, 0.1, 0.2 mm; y: 0.05 mm each; z: -0.3, +0.3, 0 mm.
const std::vector<float> kBase = {0.1f, 0.2f, 0.3f, 0.1f, 0.2f, 0.3f, 0.1f, 0.2f, 0.3f};
const std::vector<float> kTiny = {0.1f, 0.20005f, 0.2997f, 0.1001f, 0.20005f, 0.3003f, 0.1002f, 0.20005f, 0.3f};

TEST(PositionCodec, Int16DeltaIsPlanarDifferencedAndByteSplit) {
  const auto e = encode_positions(kTiny, kBase, Encoding::kInt16Delta);
  // Per axis: offset = the middle of the deltas' range, step 1e-5 m (the range is tiny).
  // (float32 subtraction near 0.3 m is exact to ~3e-8 m: 1 % of a step.)
  EXPECT_NEAR(e.offset[0], 1e-4f, 1e-7f);
  EXPECT_NEAR(e.offset[1], 5e-5f, 1e-7f);
  EXPECT_NEAR(e.offset[2], 0.f, 1e-7f);
  for (float s : e.scale) EXPECT_FLOAT_EQ(s, 1e-5f);
  // q:  x -10 0 10, y 0 0 0, z -30 30 0 (planar: all x, then all y, then all z)
  // differences from the previous q of the plane (the first from 0), int16 wrapping:
  //     x -10 +10 +10 = fff6 000a 000a, y 0 0 0, z -30 +60 -30 = ffe2 003c ffe2
  // then the 9 low bytes, then the 9 high bytes. 18 bytes do not deflate smaller.
  EXPECT_FALSE(e.deflated);
  EXPECT_EQ(hex(e.bytes),
            "f6 0a 0a 00 00 00 e2 3c e2 "
            "ff 00 00 00 00 00 ff 00 ff");
  const std::vector<float> back = decode_positions(e, kBase, 3);
  EXPECT_LE(max_error(back, kTiny), 0.51e-5f);
}

TEST(PositionCodec, Int16DeltaDeflatesTheSameBytesWhenThatIsSmaller) {
  // 200 copies of the tiny mesh: the planes repeat, so zlib wins; inflated, the bytes are
  // the same layout (x plane: q -10 0 10 -10 0 10 ..., differences -10 +10 +10 -20 +10 +10).
  std::vector<float> p, base;
  for (int i = 0; i < 200; ++i) {
    p.insert(p.end(), kTiny.begin(), kTiny.end());
    base.insert(base.end(), kBase.begin(), kBase.end());
  }
  const auto e = encode_positions(p, base, Encoding::kInt16Delta);
  ASSERT_TRUE(e.deflated);
  std::string raw(p.size() * 2, '\0');
  uLongf size = raw.size();
  ASSERT_EQ(uncompress(reinterpret_cast<Bytef*>(raw.data()), &size, reinterpret_cast<const Bytef*>(e.bytes.data()),
                       e.bytes.size()),
            Z_OK);
  ASSERT_EQ(size, raw.size());
  const size_t n = 600;  // positions
  // x plane, low bytes (-20 = ffec).
  EXPECT_EQ(hex(raw.substr(0, 6)), "f6 0a 0a ec 0a 0a");
  EXPECT_EQ(hex(raw.substr(p.size(), 6)), "ff 00 00 ff 00 00");  // their high bytes
  EXPECT_EQ(hex(raw.substr(2 * n, 6)), "e2 3c e2 e2 3c e2");      // z plane, low bytes
  EXPECT_EQ(hex(raw.substr(p.size() + 2 * n, 6)), "ff 00 ff ff 00 ff");
  EXPECT_LE(max_error(decode_positions(e, base, n), p), 0.51e-5f);
}

TEST(PositionCodec, Int16IsInterleavedOverEachAxisRange) {
  // x spans -1..1 m, y is constant, z -2..2 m: offset = the middle, scale = range / 65534.
  const std::vector<float> p = {-1.f, 0.5f, -2.f, 0.f, 0.5f, 2.f, 1.f, 0.5f, 0.f};
  const auto e = encode_positions(p, {}, Encoding::kInt16);
  EXPECT_FLOAT_EQ(e.scale[0], 2.f / 65534);
  EXPECT_FLOAT_EQ(e.scale[2], 4.f / 65534);
  EXPECT_FLOAT_EQ(e.offset[1], 0.5f);
  // x y z of each position in turn, little-endian: -32767 = 8001, 32767 = 7fff.
  EXPECT_EQ(hex(e.bytes),
            "01 80 00 00 01 80 "
            "00 00 00 00 ff 7f "
            "ff 7f 00 00 00 00");
  EXPECT_LE(max_error(decode_positions(e, {}, 3), p), 1e-4f);
}

TEST(PositionCodec, Float32IsLittleEndianIeee) {
  const auto e = encode_positions({1.f, -2.f, 0.5f}, {}, Encoding::kFloat32);
  EXPECT_EQ(hex(e.bytes), "00 00 80 3f 00 00 00 c0 00 00 00 3f");
}

TEST(PositionCodec, AMeshUpdateStaysUnder100KB) {
  const AvatarTopology t = AvatarTopology::build(model());
  for (uint32_t seed : {1u, 2u, 3u}) {
    const std::vector<float> p = t.positions_m(person(seed));
    const auto d = encode_positions(p, t.base_positions_m, Encoding::kInt16Delta);
    const auto q = encode_positions(p, t.base_positions_m, Encoding::kInt16);
    std::printf("[ codec ] %d positions: float32 %zu B, int16 %zu B, int16-delta+deflate %zu B\n", t.num_positions(),
                p.size() * 4, q.bytes.size(), d.bytes.size());
    EXPECT_TRUE(d.deflated);
    EXPECT_LT(d.bytes.size(), 100u * 1000);
  }
}

TEST(PositionCodec, CorruptOrMismatchedBytesAreErrors) {
  const AvatarTopology t = AvatarTopology::build(model());
  const std::vector<float> p = t.positions_m(model().neutral());
  auto d = encode_positions(p, t.base_positions_m, Encoding::kInt16Delta);
  EXPECT_THROW(decode_positions(d, t.base_positions_m, t.num_positions() - 1), std::exception);
  d.bytes.resize(d.bytes.size() / 2);
  EXPECT_THROW(decode_positions(d, t.base_positions_m, t.num_positions()), std::exception);
  auto f = encode_positions(p, t.base_positions_m, Encoding::kFloat32);
  f.bytes.pop_back();
  EXPECT_THROW(decode_positions(f, t.base_positions_m, t.num_positions()), std::exception);
}

}  // namespace
}  // namespace headcast::wire
