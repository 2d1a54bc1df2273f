#pragma once
// The rig (core/avatar/expression_basis.h) as Topology.expression_basis, both ways, and as
// the morph targets of a GLB built from the wire.
#include "core/avatar/expression_basis.h"
#include "core/io/mesh_export.h"
#include "headcast/v1/headcast.pb.h"

namespace headcast {
struct AvatarTopology;
}

namespace headcast::wire {

void fill_expression_basis(const ExpressionRig& rig, v1::ExpressionBasis* out);
// The rig of a Topology message with num_positions positions and these target names
// (empty when the message has no basis, as from a daemon before it). Throws Error naming
// the target if its sizes disagree, a position is out of range or not ascending, or the
// count of targets differs from the names.
ExpressionRig expression_rig_from_proto(const v1::Topology& m);
// One morph target per rig target, dense over the export vertices (metres).
std::vector<ExportMorphTarget> rig_morph_targets(const AvatarTopology& t);

}  // namespace headcast::wire
