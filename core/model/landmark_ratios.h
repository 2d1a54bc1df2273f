#pragma once
// Openings of the eyes and the mouth from the 68 iBUG landmarks: the frame selector
// (core/tracking/frame_quality.h) prefers open eyes and a closed mouth by them, and the
// texture (core/texture/eye_colour.h) reads the iris only where the lids are open. Here,
// below both layers, so that the two use one formula.
#include "core/model/landmarks2d.h"

namespace headcast {

// Eye aspect ratio (Soukupova and Cech 2016), the mean of both eyes: the lid opening
// over the eye's width, from landmarks 37-42 and 43-48. Open eyes ~0.25 (frontal; more
// when the head is turned, as the eye's width foreshortens), closed < 0.15.
double eye_aspect_ratio(const Landmarks2d& points);

// Mouth aspect ratio: the inner lips' opening over the mouth's width, from landmarks
// 61-68 (the mean of the three gaps 62-68, 63-67, 64-66 over the corners 61-65). A closed
// mouth ~0-0.05 (dlib puts the inner lips on each other), speech 0.1-0.3, jaw open > 0.4.
double mouth_aspect_ratio(const Landmarks2d& points);

}  // namespace headcast
