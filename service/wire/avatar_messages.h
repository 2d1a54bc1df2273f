#pragma once
// Between core/avatar's types and the headcast.v1 messages, both ways: the daemon fills
// messages, `headcast watch` and the tests read them back.
#include <vector>

#include "core/avatar/avatar_topology.h"
#include "core/avatar/avatar_version.h"
#include "core/io/mesh_export.h"
#include "headcast/v1/headcast.pb.h"
#include "service/wire/position_codec.h"

namespace headcast::wire {

void fill_topology(const AvatarTopology& t, v1::Topology* out);
// Throws headcast::Error if the message is inconsistent (indices out of range, sizes).
AvatarTopology topology_from_proto(const v1::Topology& m);

void fill_mesh(const EncodedPositions& e, uint64_t version, int64_t ready_unix_us, v1::MeshUpdate* out);
EncodedPositions positions_from_proto(const v1::MeshUpdate& m);

// A GLB-ready mesh from what came over the wire: positions (metres, per topology
// position), smooth normals computed here, the textures received, and the 53 morph
// targets of Topology.expression_basis (none from an older daemon that sends no basis).
ExportMesh export_mesh_from_wire(const AvatarTopology& t, const std::vector<float>& positions_m,
                                 const AvatarTextures& textures);
// The same with the morph targets given (rig_morph_targets(t), made once per topology: they
// are ~17 MB of dense deltas, too much to rebuild for every mesh update).
ExportMesh export_mesh_from_wire(const AvatarTopology& t, const std::vector<float>& positions_m,
                                 const AvatarTextures& textures, const std::vector<ExportMorphTarget>& morph_targets);

}  // namespace headcast::wire
