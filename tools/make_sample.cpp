// Renders the bundled sample photo, data/samples/frontal.jpg: a head that is NOT in the
// default database (identity seed 4242), frontal, 640x480, 40 degree field of view,
// 55 cm away, the paper's five lights, on a plain background. The project can ship it
// because it is made only from the MIT-licensed ICT model.
//
//   make_sample OUTPUT.jpg
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "core/database/head_database.h"
#include "core/model/face_model.h"

int main(int argc, char** argv) {
  using namespace headcast;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTPUT.jpg\n", argv[0]);
    return 2;
  }
  const FaceModel model = FaceModel::load_default();
  HeadRenderSetup setup;
  setup.width = 640;
  setup.height = 480;
  setup.horizontal_fov_deg = 40;
  setup.distance_cm = 55;
  setup.options.background = cv::Vec3b(120, 110, 90);  // BGR: a muted blue-grey wall
  const HeadRender r = render_head(model, sample_database_heads(model, 1, 4242)[0].vertices, setup,
                                   visible_surface_mask(model));
  if (!cv::imwrite(argv[1], r.image, {cv::IMWRITE_JPEG_QUALITY, 92})) {
    std::fprintf(stderr, "make_sample: cannot write %s\n", argv[1]);
    return 1;
  }
  return 0;
}
