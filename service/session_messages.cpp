#include "service/session_messages.h"

#include "service/guidance.h"

namespace headcast::service {

void fill_pose(const PoseSample& p, v1::Pose* out) {
  out->set_found(p.found);
  out->set_yaw_deg(p.yaw_deg);
  out->set_pitch_deg(p.pitch_deg);
  out->set_roll_deg(p.roll_deg);
  out->mutable_translation_cm()->Add(p.translation_cm.begin(), p.translation_cm.end());
  out->set_timestamp_us(p.timestamp_us);
  out->set_sequence(p.sequence);
  out->set_session_id(p.session_id);
  out->mutable_expression_weights()->Add(p.expression_weights.begin(), p.expression_weights.end());
  out->mutable_landmarks_px()->Add(p.landmarks_px.begin(), p.landmarks_px.end());
  if (!p.image.empty()) {
    out->set_frame_width(static_cast<uint32_t>(p.image.cols));
    out->set_frame_height(static_cast<uint32_t>(p.image.rows));
  }
  out->set_tracked_unix_us(p.tracked_unix_us);
}

void fill_status(const SessionView& s, v1::SessionStatus* out) {
  out->set_session_id(s.id);
  out->set_state(static_cast<v1::SessionState>(s.state));
  for (int i = 0; i < kNumSlots; ++i) {
    v1::SlotStatus* slot = out->add_slots();
    slot->set_slot(static_cast<v1::Slot>(i + 1));  // proto's FRONTAL = 1, LEFT, RIGHT
    slot->set_filled(s.slots[i].filled);
    slot->set_score(s.slots[i].score);
    slot->set_yaw_deg(s.slots[i].yaw_deg);
  }
  if (s.version) {
    out->set_mesh_version(s.version->avatar().mesh_version);
    out->set_texture_version(s.version->avatar().texture_version);
  }
  fill_pose(s.pose, out->mutable_pose());
  out->set_message(s.message);
  const Guidance g = guidance_for({s.slots[0].filled, s.slots[1].filled, s.slots[2].filled},
                                  s.state == SessionState::kFinished);
  out->set_guidance_arrow(static_cast<v1::GuidanceArrow>(g.arrow));
  out->set_guidance(g.text);
}

void fill_info(const SessionView& s, v1::SessionInfo* out) {
  out->set_session_id(s.id);
  out->set_state(static_cast<v1::SessionState>(s.state));
  out->set_started_unix_ms(s.started_unix_ms);
  out->set_ended_unix_ms(s.ended_unix_ms);
  if (s.version) {
    out->set_mesh_version(s.version->avatar().mesh_version);
    out->set_texture_version(s.version->avatar().texture_version);
  }
  int filled = 0;
  for (const SlotInfo& i : s.slots) filled += i.filled;
  out->set_slots_filled(filled);
  out->set_glb_path(s.glb_path);
  for (const uint64_t seq : s.slot_frame_sequences) out->add_slot_frame_sequences(seq);
}

}  // namespace headcast::service
