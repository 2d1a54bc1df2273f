#include "core/avatar/incremental_avatar.h"

#include <chrono>

#include "core/landmarks/head_pose.h"

namespace headcast {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const char* avatar_slot_name(AvatarSlot s) {
  switch (s) {
    case AvatarSlot::kFrontal: return "frontal";
    case AvatarSlot::kLeft: return "left";
    case AvatarSlot::kRight: return "right";
  }
  return "?";
}

int AvatarSlots::filled() const {
  int n = 0;
  for (const auto& b : best) n += b.has_value();
  return n;
}

IncrementalAvatar::IncrementalAvatar(const ShapeReconstructor& shape, AvatarTextureFn texture)
    : shape_(shape), texture_(std::move(texture)) {}

std::optional<AvatarVersion> IncrementalAvatar::update(const AvatarSlots& slots) {
  const AvatarView* frontal = slots.frontal();
  if (!frontal) return std::nullopt;
  constexpr int kF = static_cast<int>(AvatarSlot::kFrontal);

  const bool new_shape = !latest_ || latest_->slot_revisions[kF] != slots.revision[kF];
  bool new_views = false;
  for (int s = 0; s < kNumAvatarSlots; ++s)
    if (s != kF && (!latest_ || latest_->slot_revisions[s] != slots.revision[s])) new_views = true;
  // Side views only change the texture: without a texture function they change nothing.
  if (!new_shape && !(new_views && texture_)) return std::nullopt;

  AvatarVersion next = latest_ ? *latest_ : AvatarVersion{};
  next.seconds_shape = next.seconds_texture = 0;
  if (new_shape) {
    const auto t0 = std::chrono::steady_clock::now();
    ShapeResult r = shape_.reconstruct(frontal->image, frontal->landmarks.points,
                                       PoseIntrinsics::for_image(frontal->image.size()));
    next.vertices_cm = std::make_shared<const std::vector<float>>(std::move(r.vertices));
    next.seconds_shape = seconds_since(t0);
    ++next.mesh_version;
  }
  if (texture_) {
    const auto t0 = std::chrono::steady_clock::now();
    // The texture belongs to a shape (it is projected through it): a new shape needs a
    // new texture even when no side view changed.
    if (std::optional<AvatarTextures> tex = texture_(*next.vertices_cm, slots)) {
      next.textures = std::make_shared<const AvatarTextures>(std::move(*tex));
      ++next.texture_version;
    }
    next.seconds_texture = seconds_since(t0);
  }
  next.slot_revisions = slots.revision;
  latest_ = next;
  return next;
}

}  // namespace headcast
