#include "service/wire/rig_messages.h"

#include <cmath>
#include <cstring>

#include "core/avatar/avatar_topology.h"
#include "core/common/error.h"

namespace headcast::wire {

void fill_expression_basis(const ExpressionRig& rig, v1::ExpressionBasis* out) {
  for (const SparseMorphTarget& t : rig.targets) {
    v1::MorphDelta* d = out->add_targets();
    d->mutable_position()->Add(t.positions.begin(), t.positions.end());
    std::string bytes(2 * t.q.size(), '\0');
    for (size_t i = 0; i < t.q.size(); ++i) {  // little-endian on any host
      const uint16_t u = static_cast<uint16_t>(t.q[i]);
      bytes[2 * i] = static_cast<char>(u & 0xff);
      bytes[2 * i + 1] = static_cast<char>(u >> 8);
    }
    d->set_deltas(std::move(bytes));
    d->set_scale_m(t.scale_m);
  }
}

ExpressionRig expression_rig_from_proto(const v1::Topology& m) {
  ExpressionRig rig;
  if (!m.has_expression_basis()) return rig;
  const auto& targets = m.expression_basis().targets();
  if (targets.size() != m.morph_target_names_size())
    throw Error("topology: the expression basis has " + std::to_string(targets.size()) + " targets for " +
                std::to_string(m.morph_target_names_size()) + " morph target names");
  for (int j = 0; j < targets.size(); ++j) {
    const v1::MorphDelta& d = targets[j];
    SparseMorphTarget t;
    t.name = m.morph_target_names(j);
    const std::string what = "topology: morph target '" + t.name + "'";
    if (d.deltas().size() != 6 * static_cast<size_t>(d.position_size()))
      throw Error(what + " has " + std::to_string(d.deltas().size()) + " delta bytes for " +
                  std::to_string(d.position_size()) + " positions (6 each expected)");
    if (!(std::isfinite(d.scale_m()) && d.scale_m() >= 0)) throw Error(what + " has no valid scale_m");
    t.positions.assign(d.position().begin(), d.position().end());
    for (size_t i = 0; i < t.positions.size(); ++i) {
      if (t.positions[i] >= m.num_positions()) throw Error(what + " moves a position past num_positions");
      if (i > 0 && t.positions[i] <= t.positions[i - 1]) throw Error(what + ": positions are not ascending");
    }
    t.q.resize(3 * t.positions.size());
    const auto* b = reinterpret_cast<const unsigned char*>(d.deltas().data());
    for (size_t i = 0; i < t.q.size(); ++i) t.q[i] = static_cast<int16_t>(uint16_t(b[2 * i] | (b[2 * i + 1] << 8)));
    t.scale_m = d.scale_m();
    rig.targets.push_back(std::move(t));
  }
  return rig;
}

std::vector<ExportMorphTarget> rig_morph_targets(const AvatarTopology& t) {
  std::vector<ExportMorphTarget> out;
  for (const SparseMorphTarget& s : t.rig.targets)
    out.push_back({s.name, t.expand(s.dense(t.num_positions()))});
  return out;
}

}  // namespace headcast::wire
