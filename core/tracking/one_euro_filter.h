#pragma once
// The One-Euro filter (Casiez, Roussel, Vogel, CHI 2012): a low-pass filter whose cut-off
// rises with the signal's speed, so a still head's pose stops jittering while a turning
// head's pose follows with little lag. Cut-off = min_cutoff_hz + beta * |speed|.
#include <cstdint>

#include "core/landmarks/head_pose.h"

namespace headcast {

struct OneEuroParams {
  double min_cutoff_hz = 1.0;  // smoothing of a still signal (lower: smoother, more lag)
  double beta = 0.05;          // per unit/s of speed (higher: less lag when moving)
  double d_cutoff_hz = 1.0;    // smoothing of the speed estimate itself
};

class OneEuroFilter {
 public:
  explicit OneEuroFilter(const OneEuroParams& p = {}) : p_(p) {}
  // Filters x at time t (seconds, increasing). The first call returns x.
  double filter(double x, double t_s);
  void reset() { initialised_ = false; }

 private:
  OneEuroParams p_;
  bool initialised_ = false;
  double x_ = 0, dx_ = 0, t_ = 0;
};

// One-Euro on yaw, pitch, roll (degrees) and translation (cm) of a head pose.
struct PoseSmootherParams {
  OneEuroParams angles{1.0, 0.05, 1.0};        // speeds in deg/s
  OneEuroParams translation{1.0, 0.1, 1.0};    // speeds in cm/s
};

class PoseSmoother {
 public:
  explicit PoseSmoother(const PoseSmootherParams& p = {});
  HeadPose smooth(const HeadPose& raw, int64_t timestamp_us);
  void reset();

 private:
  OneEuroFilter angle_[3], translation_[3];
};

}  // namespace headcast
