#pragma once
// The three slots of the paper's frame picking: frontal, and the two ~30 degree views.
// The one slot enum of the project: the selector fills slots (frame_selector.h) and the
// avatar is built from them (core/avatar/incremental_avatar.h: AvatarSlots, indexed by it).
// kLeft: yaw ~ -30 degrees (head turned to the subject's right, the camera sees the
// subject's LEFT cheek); kRight: yaw ~ +30 degrees.
namespace headcast {

enum class Slot { kFrontal = 0, kLeft = 1, kRight = 2 };
constexpr int kNumSlots = 3;
const char* slot_name(Slot s);

}  // namespace headcast
