#include "core/io/eyelash_texture.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/common/error.h"
#include "core/model/face_model.h"

namespace headcast {
namespace {

// Texels of tile 6 that an eyelash triangle covers (255), in glTF image orientation.
cv::Mat card_coverage(const FaceModel& m, int size) {
  cv::Mat cover(size, size, CV_8U, cv::Scalar(0));
  int found = 0;
  for (int t = 0; t < m.num_triangles(); ++t) {
    const int g = m.geometry_of_polygon(m.triangle_polygon()[t]);
    if (g != kEyelashesLeft && g != kEyelashesRight) continue;
    cv::Point pts[3];
    for (int c = 0; c < 3; ++c) {
      const int uv = m.triangle_uv()[3 * t + c];
      const float u = m.uv()[2 * uv], v = m.uv()[2 * uv + 1];
      pts[c] = cv::Point(cvRound((u - std::floor(u)) * size), cvRound((1.0f - v) * size));
    }
    cv::fillConvexPoly(cover, pts, 3, cv::Scalar(255));
    ++found;
  }
  if (found == 0) throw Error("eyelash texture: the model has no eyelash triangles");
  return cover;
}

struct Card {
  int x0, x1, root_y, tip_y;  // columns [x0, x1), rows root_y (top) .. tip_y (bottom)
};

// Each card is a rectangle of the coverage: runs of covered rows in a column through the
// card, for each horizontal run of covered columns.
std::vector<Card> find_cards(const cv::Mat& cover) {
  std::vector<Card> cards;
  const int n = cover.rows;
  // Horizontal spans from the row with the most coverage in each row run.
  for (int y = 0; y < n;) {
    if (cv::countNonZero(cover.row(y)) == 0) {
      ++y;
      continue;
    }
    int y1 = y;
    while (y1 < n && cv::countNonZero(cover.row(y1)) > 0) ++y1;
    const int mid = (y + y1) / 2;
    const uint8_t* row = cover.ptr<uint8_t>(mid);
    for (int x = 0; x < n;) {
      if (!row[x]) {
        ++x;
        continue;
      }
      int x1 = x;
      while (x1 < n && row[x1]) ++x1;
      if (x1 - x >= 4 && y1 - y >= 4) cards.push_back({x, x1, y, y1 - 1});
      x = x1;
    }
    y = y1;
  }
  return cards;
}

}  // namespace

cv::Mat make_eyelash_texture(const FaceModel& model, const EyelashRecipe& r) {
  if (r.size < 16 || r.size > 4096) throw Error("eyelash texture: size must be within 16..4096");
  const cv::Mat cover = card_coverage(model, r.size);
  // Drawn at 4x and scaled down: sub-texel strands with smooth, area-averaged edges.
  constexpr int kSuper = 4;
  const int big = r.size * kSuper;
  cv::Mat alpha(big, big, CV_8U, cv::Scalar(0));
  std::mt19937 rng(r.seed);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  for (const Card& c : find_cards(cover)) {
    const float height = static_cast<float>(c.tip_y - c.root_y + 1);
    for (float x = c.x0 + 0.5f * r.spacing_px; x < c.x1; x += r.spacing_px) {
      const float root_x = x + (unit(rng) - 0.5f) * 0.8f * r.spacing_px;
      const float length = height * (r.min_length + (1.f - r.min_length) * unit(rng));
      const float lean = (unit(rng) - 0.5f) * 0.25f * length;  // tip offset sideways
      const float curl = (unit(rng) - 0.5f) * 0.12f * length;  // bow of the middle
      constexpr int kSegments = 8;
      cv::Point2f prev(root_x, static_cast<float>(c.root_y));
      for (int s = 1; s <= kSegments; ++s) {
        const float t = static_cast<float>(s) / kSegments;
        const cv::Point2f p(root_x + lean * t + curl * 4 * t * (1 - t), c.root_y + length * t);
        const float width = r.root_width_px * (1.f - 0.65f * (t - 0.5f / kSegments));
        cv::line(alpha, prev * kSuper, p * kSuper, cv::Scalar(255),
                 std::max(1, static_cast<int>(std::lround(width * kSuper))), cv::LINE_AA);
        prev = p;
      }
    }
  }
  cv::resize(alpha, alpha, cv::Size(r.size, r.size), 0, 0, cv::INTER_AREA);
  // MASK renders alpha >= cutoff as opaque and the rest not at all: make that explicit, so
  // that the file says what every engine will draw (and mipmaps thin out, not grey out).
  cv::threshold(alpha, alpha, 100, 255, cv::THRESH_BINARY);
  alpha &= cover;
  cv::Mat bgra(r.size, r.size, CV_8UC4, cv::Scalar(r.colour[0], r.colour[1], r.colour[2], 0));
  cv::Mat channels[4];
  cv::split(bgra, channels);
  channels[3] = alpha;
  cv::merge(channels, 4, bgra);
  return bgra;
}

std::vector<uint8_t> eyelash_texture_png(const FaceModel& model, const EyelashRecipe& recipe) {
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", make_eyelash_texture(model, recipe), png))
    throw Error("eyelash texture: PNG encoding failed");
  return png;
}

}  // namespace headcast
