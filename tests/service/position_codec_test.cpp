// The MeshUpdate position encodings: exact round trips within their quantisation step,
// and the size that keeps a mesh update under 100 KB.
#include <gtest/gtest.h>

#include <cmath>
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
  EXPECT_LE(max_error(decode_positions(d, t.base_positions_m, n), p), 0.51f * kDeltaStepM + 1e-7f);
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
