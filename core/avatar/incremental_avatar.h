#pragma once
// Incremental reconstruction of one person: a first mesh from the first good frontal
// frame, then a new AvatarVersion each time a slot improves. A better frontal frame
// re-runs the shape (ShapeMethods, 12-60 ms); so does a better side view when the method
// uses side views (all but mean and regions: their landmarks constrain depth). A new side view
// or a new shape re-runs the texture, when a texture function is given.
//
// Shape and texture are separate versions: update() makes the new shape and returns it
// at once (with the previous textures, if any), and the NEXT update() with the same
// slots makes its texture. So the first mesh never waits for a texture (hundreds of ms),
// and a caller that got a newer job meanwhile skips the stale texture. Every version is
// a complete avatar.
//
// Not thread-safe: one per session, driven by one reconstruction worker.
#include <functional>
#include <optional>

#include "core/avatar/avatar_version.h"
#include "core/shape/shape_methods.h"
#include "core/tracking/tracking_types.h"

namespace headcast {

// The best frame of each slot so far; revision[s] increases whenever best[s] is replaced,
// so a consumer can tell what changed since the version it made last.
struct AvatarSlots {
  std::array<std::optional<SelectedFrame>, kNumSlots> best;
  std::array<uint64_t, kNumSlots> revision{};

  const SelectedFrame* frontal() const {
    const auto& f = best[static_cast<int>(Slot::kFrontal)];
    return f ? &*f : nullptr;
  }
  int filled() const;
  // The filled slots' frames as views, frontal first (the slot order), as ShapeMethods and
  // the texture builder expect them.
  std::vector<FaceView> views() const;
};

// Makes the textures of a shape (one per textured material) from the slots' frames;
// nullopt when it cannot (yet). Throws Error on bad input.
using AvatarTextureFn =
    std::function<std::optional<AvatarTextures>(const std::vector<float>& vertices_cm, const AvatarSlots& slots)>;

class IncrementalAvatar {
 public:
  // Keeps a reference to the methods. texture may be empty: versions stay untextured.
  explicit IncrementalAvatar(const ShapeMethods& shape, AvatarTextureFn texture = {},
                             ShapeMethod method = kDefaultShapeMethod);

  // A new version when the slots changed anything that matters, else nullopt (also while
  // there is no frontal frame: side views alone make no shape). Call it again until it
  // returns nullopt to get the texture of a new shape. Throws Error if the shape or the
  // texture pipeline rejects the frames; the previous version then stays the latest.
  std::optional<AvatarVersion> update(const AvatarSlots& slots);

  // The latest version, or null before the first mesh.
  const AvatarVersion* latest() const { return latest_ ? &*latest_ : nullptr; }

 private:
  const ShapeMethods& shape_;
  AvatarTextureFn texture_;
  ShapeMethod method_;
  std::optional<AvatarVersion> latest_;
};

}  // namespace headcast
