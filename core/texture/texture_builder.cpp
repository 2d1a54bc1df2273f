#include "core/texture/texture_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/texture/exposure_compensation.h"
#include "core/texture/eye_colour.h"
#include "core/texture/hair.h"
#include "core/texture/image_band.h"
#include "core/texture/large_buffers.h"
#include "core/texture/skin_texture.h"
#include "core/texture/skin_tone.h"
#include "core/texture/texture_compose.h"

namespace headcast {

const char* texture_method_name(TextureMethod m) {
  return m == TextureMethod::kPaper ? "paper" : "projective";
}

namespace {

void check_params(const TextureParams& p) {
  if (p.head_size < 1 || p.head_size > 8192 || p.eye_size < 16 || p.eye_size > 8192)
    throw Error("texture: head and eye texture sizes must be within 1..8192 and 16..8192");
  if (!(p.feather >= 0.f && p.feather < 0.5f) || p.feather_downscale < 1 || p.feather_downscale > 64)
    throw Error("texture: feather must be in [0, 0.5) and its downscale in 1..64");
}

}  // namespace

TextureBuilder::TextureBuilder(const FaceModel& model, const TextureParams& params)
    : model_(model), params_(params), layout_(face_uv_layout(model, params.size)) {
  check_params(params_);
  average_ = make_skin_texture(layout_, params_.average);
  cv::Mat skin_uv = face_skin_mask(average_.size(), layout_.landmarks) & layout_.chart;
  average_median_ = median_bgr(average_, skin_uv);
  not_chart_.push_back(~layout_.chart);
  cv::Mat scratch;
  border_ramp_ = coarse_feather(~layout_.outside, cv::Mat(), params_.average.border_fade * params_.size,
                                params_.feather_downscale, scratch);
  eye_layout_ = eye_texture_layout(model, params_.eye_size, params_.eyes);
  strands_ = hair_strands(256, params_.hair.strand_contrast);
  visible_triangles_ = visible_triangles(model);
  // The head border on the feather's grid, once: what coarse_feather would scale down per build.
  const int cells = (params_.size + params_.feather_downscale - 1) / params_.feather_downscale;
  cv::resize(layout_.outside, outside_cells_, cv::Size(cells, cells), 0, 0, cv::INTER_AREA);
  outside_cells_ = outside_cells_ > 0;
  eyes_ = paint_eye_texture(eye_layout_, params_.eyes);
  paper_ = headcast::paper_triangulation(layout_, params_.paper);
  for (int k = 1; k <= 3; ++k) {
    const cv::Size small(params_.size >> k, params_.size >> k);
    cv::Mat avg;
    cv::resize(average_, avg, small, 0, 0, cv::INTER_AREA);
    average_small_.push_back(avg);
    // The chart as the work size rasterises it, so that its holes are exactly the texels
    // no triangle draws there.
    not_chart_.push_back(small.width >= 16 ? ~face_uv_layout(model, small.width).chart : cv::Mat());
  }
  projective_ = std::make_unique<ProjectiveTexturer>(model, layout_);
}

int TextureBuilder::work_size(const std::vector<TextureView>& views) const {
  if (params_.min_texels_per_pixel <= 0.f) return params_.size;
  const double texels = cv::norm(layout_.landmarks[36] - layout_.landmarks[45]);
  double ratio = 1e9;  // texels per image pixel in the sharpest view
  for (const TextureView& v : views) {
    const double px = cv::norm(v.landmarks[36] - v.landmarks[45]);
    if (px > 1.0) ratio = std::min(ratio, texels / px);
  }
  int k = 0;
  while (k < 3 && (params_.size >> (k + 1)) >= 16 && ratio / (1 << (k + 1)) >= params_.min_texels_per_pixel) ++k;
  return params_.size >> k;
}

TextureResult TextureBuilder::build(const std::vector<float>& x, const std::vector<TextureView>& views) const {
  const auto t0 = std::chrono::steady_clock::now();
  if (views.empty()) throw Error("texture: no view to take the texture from");
  if (x.size() != static_cast<size_t>(model_.num_vertices()) * 3)
    throw Error("texture: the mesh has " + std::to_string(x.size() / 3) + " vertices, the model " +
                std::to_string(model_.num_vertices()));
  size_t frontal = 0;
  for (size_t k = 0; k < views.size(); ++k) {
    if (views[k].image.type() != CV_8UC3 || views[k].image.empty())
      throw Error("texture: view " + std::to_string(k) + " is not an 8-bit BGR image");
    if (std::abs(views[k].yaw_deg) < std::abs(views[frontal].yaw_deg)) frontal = k;
  }

  TextureResult out;
  out.method = params_.method;
  // Every view at the frontal view's exposure and white balance before anything is
  // blended (exposure_compensation.h); the frontal view itself is unchanged.
  std::vector<TextureView> compensated;
  // It needs each view's camera (the paper mode does not, and may get views without one).
  const bool cameras = std::all_of(views.begin(), views.end(), [](const TextureView& v) {
    return v.camera.width == v.image.cols && v.camera.height == v.image.rows;
  });
  if (params_.compensate_exposure && views.size() > 1 && cameras) {
    const ViewGains gains = solve_view_gains(model_, x, views, frontal, params_.exposure);
    compensated = apply_view_gains(views, gains);
    out.view_gains = gains.gain;
    out.seconds_exposure = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } else {
    out.view_gains.assign(views.size(), cv::Vec3f(1, 1, 1));
  }
  const std::vector<TextureView>& used = compensated.empty() ? views : compensated;
  const TextureView& f = used[frontal];
  out.skin_median = median_bgr(f.image, face_skin_mask(f.image.size(), f.landmarks));
  const ToneShift tone = tone_shift(average_median_, out.skin_median);

  std::unique_lock<std::mutex> lock(workspace_mutex_, std::try_to_lock);
  Workspace own;
  Workspace& ws = lock.owns_lock() ? workspace_ : own;
  const int work = work_size(views);
  // The result is always a fresh buffer (the caller keeps it); at full size the photo
  // part is written straight into it.
  create_large(out.face_bgr, params_.size, params_.size, CV_8UC3);
  cv::Mat& colour = work == params_.size ? out.face_bgr : ws.colour;
  cv::Mat& coverage = ws.coverage;
  ViewEvidence frontal_evidence;  // the frontal view's z-buffer and skin mask, for the hair
  if (params_.method == TextureMethod::kPaper) {
    paper_partial_texture(paper_, params_.size, work, used, params_.paper, colour, coverage);
  } else {
    projective_->partial_texture(x, used, params_.projective, work, colour, coverage, &out.seconds_views,
                                 frontal, &frontal_evidence);
  }
  const auto t1 = std::chrono::steady_clock::now();
  out.seconds_texels = std::chrono::duration<double>(t1 - t0).count() - out.seconds_views - out.seconds_exposure;
  // Fade (at the work size, where it is cheaper): the feathered coverage of the photos
  // (the chart's own holes do not count as gaps) times the head-border ramp. The coarse
  // grid is the same at every work size, so the two ramps line up.
  const int k = static_cast<int>(std::lround(std::log2(static_cast<double>(params_.size) / work)));
  const int downscale = std::max(1, params_.feather_downscale >> k);
  cv::Mat ramp = coarse_feather(coverage, not_chart_[k], params_.feather * work, downscale, ws.scratch,
                                outside_cells_, params_.inner_feather * work);
  cv::resize(ramp, ramp, border_ramp_.size(), 0, 0, cv::INTER_NEAREST);  // same size unless rounding differs
  cv::multiply(ramp, border_ramp_, ramp);
  blend_alpha(coverage, ramp, ws.alpha);
  cv::Mat* alpha = &ws.alpha;
  if (work != params_.size) {
    // Unseen texels take the shifted average first, so that scaling up does not smear
    // undefined colours into the seen ones next to them.
    const cv::Mat& avg = average_small_[k - 1];
    for (int y = 0; y < work; ++y) {
      cv::Vec3b* c = colour.ptr<cv::Vec3b>(y);
      const cv::Vec3b* a = avg.ptr<cv::Vec3b>(y);
      const uint8_t* w = coverage.ptr<uint8_t>(y);
      for (int xx = 0; xx < work; ++xx)
        if (w[xx] == 0) c[xx] = tone.apply(a[xx]);
    }
    // Bilinear scaling up attenuates the finest detail the work size holds (2 texels
    // per photo pixel: 0.25 cycles per work texel, where its response is sinc^2 = 0.81);
    // a 3x3 pre-sharpening with s = 1/8 (response 1 + 2s there) makes up for it. Measured
    // as good as bicubic (docs/TEXTURE.md) at a third of its 15 ms.
    constexpr float s = 0.125f;
    static const cv::Mat kernel = (cv::Mat_<float>(3, 3) << 0, -s, 0, -s, 1 + 4 * s, -s, 0, -s, 0);
    cv::filter2D(colour, ws.sharpened, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    cv::resize(ws.sharpened, out.face_bgr, out.face_bgr.size(), 0, 0, cv::INTER_LINEAR);
    create_large(ws.alpha_full, params_.size, params_.size, CV_8U);
    cv::resize(ws.alpha, ws.alpha_full, ws.alpha_full.size(), 0, 0, cv::INTER_LINEAR);
    alpha = &ws.alpha_full;
  }
  // The fill: the average skin at the person's tone, continuing the photo part's tone.
  continue_photo_tone(out.face_bgr, *alpha, average_, tone, border_ramp_, params_.fill_tone, ws.fill);
  compose_texture(out.face_bgr, *alpha, ws.fill, ToneShift{});
  if (params_.keep_photo_alpha) out.photo_alpha = alpha->clone();

  // The head tile is the shifted base tone: the face tile fades to exactly that colour.
  out.skin = tone.apply(params_.average.base);
  out.head_bgr = cv::Mat(params_.head_size, params_.head_size, CV_8UC3, cv::Scalar(out.skin[0], out.skin[1], out.skin[2]));
  // Hair on the scalp where the frontal view shows it (hair.h); bald heads stay bald.
  if (params_.hair.enabled && cameras) {
    // The projective pass has the frontal view's z-buffer and skin mask already; the paper
    // mode, or a texture without the skin mask, renders them here.
    const HairEstimate hair = !frontal_evidence.skin.empty()
                                  ? estimate_hair(f, frontal_evidence.depth, frontal_evidence.skin, params_.hair)
                                  : estimate_hair(model_, x, f, visible_triangles_, params_.hair);
    if (hair.found) {
      paint_hair(model_, layout_, hair_weights(model_, x, hair, params_.hair), hair.colour, strands_, *alpha,
                 out.face_bgr, out.head_bgr);
      out.hair = true;
      out.hair_colour = hair.colour;
    }
  }
  out.eye_colours = params_.eyes;
  if (params_.eye_colours_from_photo) {
    if (const auto e = estimate_eye_colours(f.image, f.landmarks, params_.eye_colour)) {
      out.eye_colours.iris = e->iris;
      if (e->sclera) out.eye_colours.sclera = *e->sclera;
      out.eyes_bgr = paint_eye_texture(eye_layout_, out.eye_colours);
      out.eye_colours_measured = true;
    }
  }
  if (!out.eye_colours_measured) out.eyes_bgr = eyes_.clone();  // the default colours
  const auto t2 = std::chrono::steady_clock::now();
  out.seconds_compose = std::chrono::duration<double>(t2 - t1).count();
  out.seconds = std::chrono::duration<double>(t2 - t0).count();
  return out;
}

TextureResult build_texture(const FaceModel& model, const std::vector<float>& mesh_vertices_cm,
                            const std::vector<TextureView>& views, const TextureParams& params) {
  return TextureBuilder(model, params).build(mesh_vertices_cm, views);
}

}  // namespace headcast
