#pragma once
// Real face photos that texture the evaluation's test heads: faces from dlib's example
// pictures (PASCAL VOC and press photos installed with libdlib19.1's documentation, in
// /usr/share/doc/libdlib19.1/examples/faces, or $HEADCAST_EVAL_PHOTOS). They are not
// copied into the repository because their licences are the photographers', not dlib's.
//
// Each source is one clear, near-frontal face (|yaw| <= 13 degrees by PnP, box >= 88 px),
// chosen by looking at the detections; bald_guys.jpg is a collage, so a source is a crop
// of it around one face.
#include <string>

#include <opencv2/core.hpp>

#include "core/regions/face_regions.h"

namespace headcast {
class LandmarkDetector;
}

namespace headcast::eval {

struct PhotoFace {
  std::string name;       // e.g. "bald_guys.jpg@861,901"
  cv::Mat image;          // the crop around the face, 8-bit BGR
  Landmarks2d landmarks;  // dlib's 68 points in the crop (corner-origin pixels)
};

int num_photo_faces();
std::string photos_dir();

// Source i (0 <= i < num_photo_faces()): the crop and the detected face nearest its
// centre. Cached per process (thread-safe). Throws Error if the photo is missing or the
// face is not found where it should be.
const PhotoFace& photo_face(int i, LandmarkDetector& detector);

}  // namespace headcast::eval
