#include "client/commands/reconstruct_views.h"

#include <cmath>
#include <cstdio>

#include "capture/frame_source.h"
#include "core/landmarks/dense_head_pose.h"
#include "core/landmarks/landmarker.h"
#include "core/common/error.h"
#include "core/io/image_input.h"
#include "core/model/face_model.h"
#include "core/avatar/avatar_builder.h"
#include "core/texture/view_consistency.h"
#include "core/tracking/face_tracker.h"
#include "core/tracking/frame_selector.h"

namespace headcast::cli {
namespace {

void warn(const std::string& s) { std::fprintf(stderr, "headcast: warning: %s\n", s.c_str()); }

InputView detect_view(LandmarkDetector& detector, const LandmarkModelPoints& points, const std::string& path,
                      int min_face_px, double focal_px) {
  InputView v;
  v.name = path;
  v.image = read_image_or_throw(path);
  v.intrinsics = PoseIntrinsics::for_image(v.image.size(), focal_px);
  const std::vector<FaceLandmarks> faces = detector.detect(v.image);
  if (faces.empty()) throw Error("no face found in '" + path + "'");
  if (faces.size() > 1) warn(std::to_string(faces.size()) + " faces in '" + path + "'; using the largest");
  v.landmarks = faces.front();
  if (v.landmarks.box.width < min_face_px)
    throw Error("the face in '" + path + "' is too small (" + std::to_string(static_cast<int>(v.landmarks.box.width)) +
                " px wide; at least " + std::to_string(min_face_px) + " px are needed)");
  v.pose = estimate_face_pose(v.landmarks, points, v.intrinsics);  // the 468 points where given
  return v;
}

InputView from_selected(const SelectedFrame& f, const std::string& video) {
  InputView v;
  static_cast<FaceView&>(v) = f;
  v.name = video + " frame " + std::to_string(f.sequence);
  return v;
}

InputViews views_from_video(const ViewOptions& o, const LandmarkModelPoints& points) {
  auto source = capture::open_frame_source("file:" + o.video + "?realtime=0");
  TrackerParams tracking;
  tracking.focal_px = o.focal_px;
  FaceTracker tracker(make_landmark_detector(parse_landmarker(o.landmarker), o.landmark_model), points, tracking);
  FrameSelector selector;
  capture::Frame frame;
  int frames = 0;
  while (!source->finished()) {
    if (!source->read(frame, std::chrono::milliseconds(2000))) continue;
    ++frames;
    selector.offer(frame.bgr, tracker.track(frame.bgr, frame.timestamp_us, frame.sequence));
  }
  if (!selector.best(Slot::kFrontal))
    throw Error("no usable frontal frame in '" + o.video + "' (" + std::to_string(frames) + " frames read)");
  // Why each frame won: its score and the eye and mouth factors (open eyes, closed mouth).
  for (int i = 0; i < kNumSlots; ++i)
    if (const auto& b = selector.best(Slot(i)))
      std::printf("video %s: frame %llu, score %.3f (eyes %.2f, mouth %.2f)\n", slot_name(Slot(i)),
                  static_cast<unsigned long long>(b->sequence), b->score, b->factors.eyes, b->factors.mouth);
  InputViews views;
  views.frontal = from_selected(*selector.best(Slot::kFrontal), o.video);
  if (selector.best(Slot::kLeft)) views.left = from_selected(*selector.best(Slot::kLeft), o.video);
  else warn("no frame of '" + o.video + "' shows the head turned ~30 degrees to the subject's right");
  if (selector.best(Slot::kRight)) views.right = from_selected(*selector.best(Slot::kRight), o.video);
  else warn("no frame of '" + o.video + "' shows the head turned ~30 degrees to the subject's left");
  return views;
}

}  // namespace

InputViews load_views(const ViewOptions& o) {
  const FaceModel model = FaceModel::load_default();
  const LandmarkModelPoints points = LandmarkModelPoints::from_model(model);
  if (!o.video.empty()) {
    if (!o.frontal.empty() || !o.left.empty() || !o.right.empty())
      throw Error("--video cannot be combined with --frontal, --left or --right");
    return views_from_video(o, points);
  }
  if (o.frontal.empty()) throw Error("give --frontal IMAGE (or --video VIDEO)");
  auto detector = make_landmark_detector(parse_landmarker(o.landmarker), o.landmark_model);
  InputViews views;
  views.frontal = detect_view(*detector, points, o.frontal, o.min_face_px, o.focal_px);
  if (std::abs(views.frontal.pose.yaw_deg) > 15)
    warn("the frontal view '" + o.frontal + "' is turned by " + std::to_string(int(std::round(views.frontal.pose.yaw_deg))) +
         " degrees; the shape will suffer");
  std::vector<InputView> sides;
  for (const std::string* path : {&o.left, &o.right}) {
    if (path->empty()) continue;
    try {
      sides.push_back(detect_view(*detector, points, *path, o.min_face_px, o.focal_px));
    } catch (const Error& e) {
      warn(std::string(e.what()) + "; going on without this view");
    }
  }
  // Trust the estimated yaw over the labels: yaw < 0 is the left view (the camera sees
  // the subject's left cheek), yaw > 0 the right one.
  for (InputView& v : sides) {
    const double yaw = v.pose.yaw_deg;
    if (std::abs(std::abs(yaw) - o.side_yaw_deg) > o.side_tolerance_deg) {
      warn("'" + v.name + "' is turned by " + std::to_string(int(std::round(yaw))) + " degrees, too far from ±" +
           std::to_string(int(o.side_yaw_deg)) + "; going on without it");
      continue;
    }
    const bool labelled_left = v.name == o.left;
    const bool is_left = yaw < 0;
    if (labelled_left != is_left)
      warn("'" + v.name + "' was given as --" + (labelled_left ? "left" : "right") + " but shows the head turned to the " +
           (is_left ? "left view's" : "right view's") + " side (yaw " + std::to_string(int(std::round(yaw))) +
           "); using it as --" + (is_left ? "left" : "right"));
    std::optional<InputView>& slot = is_left ? views.left : views.right;
    if (slot) {
      warn("two views show the same side; keeping '" + slot->name + "'");
      continue;
    }
    slot = std::move(v);
  }
  return views;
}

void drop_other_people(InputViews& views, const LandmarkFitter& fitter, const FaceModel& model) {
  if (!views.left && !views.right) return;
  const std::vector<float> mesh = fitter.shape(fitter.fit({views.frontal}, {}).coeffs);
  const TextureView frontal = texture_view(views.frontal, mesh, model);
  const ViewConsistencyParams params;
  for (std::optional<InputView>* side : {&views.left, &views.right}) {
    if (!*side) continue;
    const ViewConsistency c = compare_views(model, mesh, frontal, texture_view(**side, mesh, model), params);
    if (c.same_person) continue;
    char detail[200];
    std::snprintf(detail, sizeof detail,
                  "mismatch score %.2f > %.2f: skin colour distance %.1f, colour pattern correlation %.2f, "
                  "shading-free grey correlation %.2f over %d points",
                  c.score, params.max_score, c.chroma_distance, c.chroma_ncc, c.albedo_ncc, c.points);
    warn("'" + (*side)->name + "' seems to show a different person than the frontal view '" +
         views.frontal.name + "' (" + detail + "); going on without it");
    side->reset();
  }
}

std::vector<FaceView> face_views(const InputViews& views) {
  std::vector<FaceView> out{views.frontal};
  for (const auto* side : {&views.left, &views.right})
    if (*side) out.push_back(**side);
  return out;
}

}  // namespace headcast::cli
