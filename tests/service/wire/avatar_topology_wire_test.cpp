// service/wire: the avatar topology survives its message and rebuilds an encodable mesh.
#include <gtest/gtest.h>

#include "core/avatar/avatar_topology.h"
#include "core/io/glb_writer.h"
#include "core/model/face_model.h"
#include "headcast/v1/headcast.pb.h"
#include "service/wire/avatar_messages.h"

namespace headcast {
namespace {

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

TEST(AvatarTopology, SurvivesTheWireAndRebuildsAnEncodableMesh) {
  const AvatarTopology t = AvatarTopology::build(model());
  v1::Topology msg;
  wire::fill_topology(t, &msg);
  std::printf("[ avatar ] topology message: %zu bytes\n", msg.ByteSizeLong());
  const AvatarTopology back = wire::topology_from_proto(msg);
  EXPECT_EQ(back.position_index, t.position_index);
  EXPECT_EQ(back.base_positions_m, t.base_positions_m);
  const ExportMesh m = wire::export_mesh_from_wire(back, back.base_positions_m, {});
  EXPECT_NO_THROW(check_export_mesh(m));
  EXPECT_GT(encode_glb(m).size(), 1000u);
  msg.mutable_position_index()->Set(0, 1u << 30);
  EXPECT_THROW(wire::topology_from_proto(msg), std::exception);
}

}  // namespace
}  // namespace headcast
