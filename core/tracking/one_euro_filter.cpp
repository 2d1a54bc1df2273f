#include "core/tracking/one_euro_filter.h"

#include <cmath>

namespace headcast {
namespace {

// Weight of the new sample in an exponential smoother with this cut-off and time step.
double alpha(double cutoff_hz, double dt_s) {
  const double tau = 1.0 / (2 * M_PI * cutoff_hz);
  return 1.0 / (1.0 + tau / dt_s);
}

}  // namespace

double OneEuroFilter::filter(double x, double t) {
  if (!initialised_) {
    initialised_ = true;
    x_ = x;
    dx_ = 0;
    t_ = t;
    return x;
  }
  const double dt = t - t_;
  // A repeated or backwards timestamp carries no timing information: keep the state.
  if (!(dt > 0)) return x_;
  t_ = t;
  const double raw_dx = (x - x_) / dt;
  dx_ += alpha(p_.d_cutoff_hz, dt) * (raw_dx - dx_);
  const double cutoff = p_.min_cutoff_hz + p_.beta * std::abs(dx_);
  x_ += alpha(cutoff, dt) * (x - x_);
  return x_;
}

PoseSmoother::PoseSmoother(const PoseSmootherParams& p)
    : angle_{OneEuroFilter(p.angles), OneEuroFilter(p.angles), OneEuroFilter(p.angles)},
      translation_{OneEuroFilter(p.translation), OneEuroFilter(p.translation),
                   OneEuroFilter(p.translation)} {}

HeadPose PoseSmoother::smooth(const HeadPose& raw, int64_t timestamp_us) {
  const double t = timestamp_us * 1e-6;
  HeadPose s = raw;
  s.yaw_deg = angle_[0].filter(raw.yaw_deg, t);
  s.pitch_deg = angle_[1].filter(raw.pitch_deg, t);
  s.roll_deg = angle_[2].filter(raw.roll_deg, t);
  for (int i = 0; i < 3; ++i) s.translation_cm[i] = translation_[i].filter(raw.translation_cm[i], t);
  s.camera_from_model = frontal_camera_from_model() * head_rotation_matrix(s.rotation());
  return s;
}

void PoseSmoother::reset() {
  for (auto& f : angle_) f.reset();
  for (auto& f : translation_) f.reset();
}

}  // namespace headcast
