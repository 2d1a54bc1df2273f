// Topology.expression_basis: the 53 expression shapes reach a live client sparse and
// int16-quantised, and decode to the deltas of the original float32 ICT model (shared/)
// and of the daemon's own GLB within one quantisation step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "core/avatar/avatar_topology.h"
#include "core/common/error.h"
#include "core/io/mesh_export.h"
#include "core/model/face_model.h"
#include "headcast/v1/headcast.pb.h"
#include "service/wire/avatar_messages.h"
#include "service/wire/rig_messages.h"

namespace headcast {
namespace {

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

const AvatarTopology& topology() {
  static const AvatarTopology t = AvatarTopology::build(model());
  return t;
}

// The topology as a client has it: serialized, parsed, decoded.
AvatarTopology through_the_wire(const AvatarTopology& t, size_t* bytes = nullptr) {
  v1::Topology msg;
  wire::fill_topology(t, &msg);
  const std::string s = msg.SerializeAsString();
  if (bytes) *bytes = s.size();
  v1::Topology back;
  EXPECT_TRUE(back.ParseFromString(s));
  return wire::topology_from_proto(back);
}

int target_index(const std::string& name) {
  const auto& n = model().expression_names();
  return static_cast<int>(std::find(n.begin(), n.end(), name) - n.begin());
}

TEST(RigWire, Carries53TargetsInTheMorphTargetOrder) {
  const AvatarTopology got = through_the_wire(topology());
  ASSERT_EQ(got.rig.targets.size(), 53u);
  for (int j = 0; j < 53; ++j) EXPECT_EQ(got.rig.targets[j].name, got.morph_target_names[j]);
  EXPECT_EQ(got.morph_target_names[target_index("jawOpen")], "jawOpen");
}

// The fixed reference: the ICT model's original float32 expression deltas (shared/, as in
// CI), not anything this code computed.
TEST(RigWire, DecodesToTheOriginalFloat32DeltasWithinOneStep) {
  const std::string path = std::string(HEADCAST_TEST_SHARED_DIR) + "/facemodel/ict/expression.f32";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is missing (shared/ beside the checkout)";
  const size_t v3 = model().neutral().size();
  std::vector<float> original(53 * v3);
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(original.data()), static_cast<std::streamsize>(original.size() * 4));
  ASSERT_TRUE(in) << path << " is shorter than 53 expressions";
  const AvatarTopology got = through_the_wire(topology());
  const int np = topology().num_positions();
  for (int j = 0; j < 53; ++j) {
    const SparseMorphTarget& t = got.rig.targets[j];
    // data/ict's own packing adds up to 0.0006 mm (data/ict/HEADCAST.md); ours half a step.
    const float tol = 0.5f * t.scale_m + 6e-7f + 1e-9f;
    const std::vector<float> d = t.dense(np);
    double worst = 0;
    for (int p = 0; p < np; ++p) {
      const float* o = &original[j * v3 + 3 * size_t(topology().position_vertex[p])];
      const float big = 0.01f * std::max({std::fabs(o[0]), std::fabs(o[1]), std::fabs(o[2])});
      for (int a = 0; a < 3; ++a) {
        const double err = std::fabs(d[3 * p + a] - 0.01f * o[a]);
        // A dropped position may be off by the threshold: it moves less than 10 µm.
        const double allowed = d[3 * p] == 0 && d[3 * p + 1] == 0 && d[3 * p + 2] == 0 && big < kRigZeroBelowM + tol
                                   ? kRigZeroBelowM + tol
                                   : tol;
        ASSERT_LE(err, allowed) << t.name << " position " << p << " axis " << a;
        worst = std::max(worst, err);
      }
    }
    EXPECT_LT(t.scale_m, 2e-6f) << t.name << ": a step under 2 µm (largest ICT delta ~5 cm)";
  }
}

// The daemon's own GLB (--out-dir, GetAvatar) has these morph targets: the wire rig must
// give the same ones, vertex for vertex, within half a quantisation step.
TEST(RigWire, WireMeshHasTheDaemonGlbMorphTargets) {
  const AvatarTopology got = through_the_wire(topology());
  const std::vector<float> shape = model().shape({1.0f, -0.5f});
  const ExportMesh daemon = build_export_mesh(model(), shape);
  const ExportMesh watch = wire::export_mesh_from_wire(got, topology().positions_m(shape), {});
  ASSERT_EQ(watch.morph_targets.size(), 53u);
  ASSERT_EQ(daemon.morph_targets.size(), 53u);
  for (int j = 0; j < 53; ++j) {
    const auto& a = daemon.morph_targets[j].position_deltas;
    const auto& b = watch.morph_targets[j].position_deltas;
    EXPECT_EQ(daemon.morph_targets[j].name, watch.morph_targets[j].name);
    ASSERT_EQ(a.size(), b.size());
    const float tol = 0.5f * got.rig.targets[j].scale_m + 1e-9f;
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_NEAR(a[i], b[i], tol) << daemon.morph_targets[j].name << " value " << i;
      ASSERT_EQ(a[i] == 0, b[i] == 0) << "the same positions are dropped, " << i;
    }
  }
}

// Physical facts of the ICT rig, independent of any encoding: an open jaw lowers the
// chin (landmark 9) by centimetres; a closed left eye lowers its upper lid (landmark 38).
TEST(RigWire, JawOpenLowersTheChinAndBlinkLowersTheLid) {
  const AvatarTopology got = through_the_wire(topology());
  const auto chin = got.rig.targets[target_index("jawOpen")].dense(got.num_positions());
  const uint32_t p9 = got.landmark_positions[8];
  EXPECT_LT(chin[3 * p9 + 1], -0.01f) << "jawOpen moves the chin down by over 1 cm";
  const auto blink = got.rig.targets[target_index("eyeBlink_L")].dense(got.num_positions());
  const uint32_t p44 = got.landmark_positions[43];  // +x side: the subject's left eye
  EXPECT_LT(blink[3 * p44 + 1], -0.003f) << "eyeBlink_L lowers the left upper lid by over 3 mm";
}

TEST(RigWire, AddsAFewMegabytesToTheTopology) {
  size_t with = 0, without = 0;
  through_the_wire(topology(), &with);
  AvatarTopology bare = topology();
  bare.rig = {};
  through_the_wire(bare, &without);
  size_t listed = 0;
  for (const auto& t : topology().rig.targets) listed += t.positions.size();
  std::cout << "[ rig      ] Topology " << without << " bytes without the basis, " << with << " with it (+"
            << with - without << " bytes, " << listed << " position deltas)\n";
  EXPECT_GT(with, without + 6 * listed) << "each listed position carries 6 delta bytes";
  EXPECT_LT(with - without, 9 * listed) << "and a varint index of 2 to 3 bytes";
}

TEST(RigWire, BadBasisIsAClearError) {
  v1::Topology msg;
  wire::fill_topology(topology(), &msg);
  {
    v1::Topology m = msg;
    m.mutable_expression_basis()->mutable_targets(3)->mutable_deltas()->resize(5);
    try {
      wire::topology_from_proto(m);
      FAIL() << "a short delta array must be refused";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(model().expression_names()[3]), std::string::npos) << e.what();
    }
  }
  {
    v1::Topology m = msg;
    m.mutable_expression_basis()->mutable_targets(0)->set_position(0, 1u << 30);
    EXPECT_THROW(wire::topology_from_proto(m), Error);
  }
  {
    v1::Topology m = msg;
    m.mutable_expression_basis()->mutable_targets()->RemoveLast();
    EXPECT_THROW(wire::topology_from_proto(m), Error);
  }
  {
    v1::Topology m = msg;  // an older daemon: no basis, no morph targets, no error
    m.clear_expression_basis();
    const AvatarTopology t = wire::topology_from_proto(m);
    EXPECT_TRUE(t.rig.empty());
    EXPECT_TRUE(wire::export_mesh_from_wire(t, t.base_positions_m, {}).morph_targets.empty());
  }
}

}  // namespace
}  // namespace headcast
