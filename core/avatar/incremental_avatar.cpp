#include "core/avatar/incremental_avatar.h"

#include <chrono>

#include "core/landmarks/head_pose.h"

namespace headcast {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::vector<FaceView> AvatarSlots::views() const {
  std::vector<FaceView> out;
  for (const auto& b : best)
    if (b) out.push_back(*b);
  return out;
}

int AvatarSlots::filled() const {
  int n = 0;
  for (const auto& b : best) n += b.has_value();
  return n;
}

IncrementalAvatar::IncrementalAvatar(const ShapeMethods& shape, AvatarTextureFn texture, ShapeMethod method)
    : shape_(shape), texture_(std::move(texture)), method_(method) {}

std::optional<AvatarVersion> IncrementalAvatar::update(const AvatarSlots& slots) {
  const SelectedFrame* frontal = slots.frontal();
  if (!frontal) return std::nullopt;
  constexpr int kF = static_cast<int>(Slot::kFrontal);

  const bool uses_side_views = method_ != ShapeMethod::kMean && method_ != ShapeMethod::kRegions;
  const bool reshape = !latest_ || latest_->slot_revisions[kF] != slots.revision[kF] ||
                       (uses_side_views && latest_->slot_revisions != slots.revision);
  if (reshape) {
    AvatarVersion next = latest_ ? *latest_ : AvatarVersion{};
    const auto t0 = std::chrono::steady_clock::now();
    MethodShape r = shape_.reconstruct(method_, slots.views());
    next.vertices_cm = std::make_shared<const std::vector<float>>(std::move(r.vertices));
    next.seconds_shape = seconds_since(t0);
    next.seconds_texture = 0;
    ++next.mesh_version;
    next.slot_revisions = slots.revision;
    latest_ = next;
    return next;
  }
  // The texture belongs to a shape (it is projected through it): a new shape needs a new
  // texture even when no view changed.
  if (!texture_ || (latest_->texture_mesh_version == latest_->mesh_version &&
                    latest_->texture_slot_revisions == slots.revision))
    return std::nullopt;
  AvatarVersion next = *latest_;
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<AvatarTextures> tex = texture_(*next.vertices_cm, slots);
  next.texture_mesh_version = next.mesh_version;
  next.texture_slot_revisions = slots.revision;
  next.seconds_shape = 0;
  next.seconds_texture = seconds_since(t0);
  if (tex) {
    next.textures = std::make_shared<const AvatarTextures>(std::move(*tex));
    ++next.texture_version;
  }
  latest_ = next;
  return tex ? std::optional<AvatarVersion>(next) : std::nullopt;
}

}  // namespace headcast
