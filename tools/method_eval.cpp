// The evaluation of docs/EVALUATION.md in full: every shape method (mean, regions, fit,
// regions-fit) on held-out in-model heads (ICT identities outside the database) and
// out-of-model heads (Surrey Face Model samples, a test fixture: non-commercial), with
// landmark, pose, shape (NoW-style), texture and frame-selection errors. Deterministic:
// the same command gives the same table (tools/eval/method_evaluation.h says how each
// figure is measured).
//
//   method_eval [--in-model N] [--out-of-model N] [--videos N] [--no-texture]
//               [--methods mean,regions,fit,regions-fit] [--stills DIR] [--quiet]
//   diagnostics and tuning: [--exact-landmarks] [--sigma-px S] [--robust-sigma-px S] [--huber K]
//               [--part-scale PART=S] (robust-fit's relative noise of jaw, brows, nose, eyes, mouth)
//               [--turned-jaw drop|contour] [--contour-scale S] (the jaw of turned views)
//               [--photo-weight W] [--photo-iterations N] [--photo-margin-iod M] [--photo-detail-px S]
//               [--prior-sd S] [--landmark-stats] [--in-model-seed N] [--out-of-model-seed N]
//               [--no-morph]
//
// Defaults: 12 + 12 subjects, 3 head-turn videos per set; about 3 minutes on 2 cores.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "core/common/error.h"
#include "core/database/database_cache.h"
#include "core/landmarks/landmark_detector.h"
#include "core/model/face_model.h"
#include "tools/eval/method_evaluation.h"
#include "tools/eval/surrey_model.h"

using namespace headcast;

namespace {

// dlib's error per landmark (px), frontal and side stills: what the fit's noise model needs.
void print_landmark_stats(const eval::SetReport& r) {
  std::printf("landmark error px (%s), point: frontal side\n", r.name.c_str());
  for (int i = 0; i < 68; ++i)
    std::printf("%2d: %.2f %.2f%s", i + 1, r.landmark_error_frontal_px[i], r.landmark_error_side_px[i],
                i % 6 == 5 ? "\n" : " | ");
  std::printf("\n");
}

void print_usage() {
  std::printf(
      "method_eval: every shape method on held-out in-model and out-of-model heads\n"
      "(docs/EVALUATION.md)\n\n"
      "  method_eval [--in-model N] [--out-of-model N] [--videos N] [--no-texture]\n"
      "      [--landmarker dlib|mesh|hybrid] [--methods mean,regions,fit,regions-fit,robust-fit,dense-fit,photo-fit]\n"
      "      [--dense-sigma-iod S] [--dense-prior-sd S] [--dense-table PATH] [--stills DIR] [--quiet]\n"
      "  diagnostics and tuning:\n"
      "      [--frontal-only] [--exact-landmarks] [--sigma-px S] [--robust-sigma-px S] [--huber K]\n"
      "      [--part-scale PART=S] (PART: jaw, brows, nose, eyes, mouth) [--prior-sd S]\n"
      "      [--turned-jaw drop|contour] [--contour-scale S]\n"
      "      [--photo-weight W] [--photo-iterations N] [--photo-margin-iod M] [--photo-detail-px S] (photo-fit)\n"
      "      [--sigma-iod S] [--robust-sigma-iod S] [--landmark-stats]\n"
      "      [--in-model-seed N] [--out-of-model-seed N] [--no-morph]\n"
      "      [--fill-tone-sigma S] (the texture fill's tone continuation, fraction of the tile; 0: off)\n"
      "      [--no-view-alignment] (texture through the landmarks' cameras, as before view_alignment.h)\n"
      "      [--plain-fill] (the fill as before the seam work: difference continuation only, one blend band)\n"
      "      [--face-tile-render] (render-back and novel views of the face tile alone, as before 2026-12-25)\n"
      "      [--texture-size N] (the face tile's side; 1024 by default, the product's is 2048)\n"
      "      [--default-eyes] (the avatar's eyes in the default colours, not the frontal view's)\n"
      "      [--smile] (the in-model heads seen smiling with the mouth open, mouthSmile 0.7, jawOpen 0.5;\n"
      "       their truth, and the novel views', stay the neutral head: how much of the expression leaks into the avatar)\n\n"
      "Defaults: 12 + 12 subjects, 3 head-turn videos per set; about 3 minutes on 2 cores.\n");
}

}  // namespace

int main(int argc, char** argv) {
  try {
    int in_model = 12, out_of_model = 12;
    // The reported table uses the default seeds; parameters were tuned on others
    // (--in-model-seed 555 --out-of-model-seed 3030), so the table is not fitted to itself.
    uint64_t in_model_seed = 777, out_of_model_seed = 2016;
    bool landmark_stats = false, smile = false;
    eval::EvaluationOptions o;
    o.selection_subjects = 3;
    o.verbose = true;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw Error(a + " needs a value");
        return argv[++i];
      };
      if (a == "--help" || a == "-h") {
        print_usage();
        return 0;
      }
      if (a == "--in-model") in_model = std::stoi(value());
      else if (a == "--out-of-model") out_of_model = std::stoi(value());
      else if (a == "--videos") o.selection_subjects = std::stoi(value());
      else if (a == "--no-texture") o.texture = false;
      else if (a == "--no-view-alignment") o.align_views = false;
      else if (a == "--face-tile-render") o.face_tile_render = true;
      else if (a == "--texture-size") o.texture_size = std::stoi(value());
      else if (a == "--default-eyes") o.eye_colours_from_photo = false;
      else if (a == "--plain-fill") {
        o.fill_tone.colour_reach = 0;
        o.fill_tone.relax = 0;
        o.inner_feather = TextureParams{}.feather;
      }
      else if (a == "--fill-tone-sigma") {
        o.fill_tone.sigma = std::stof(value());
        o.fill_tone.enabled = o.fill_tone.sigma > 0;
      }
      else if (a == "--stills") o.stills_dir = value();
      else if (a == "--quiet") o.verbose = false;
      else if (a == "--exact-landmarks") o.exact_landmarks = true;
      else if (a == "--landmarker") o.landmarker = parse_landmarker(value());
      else if (a == "--frontal-only") o.frontal_only = true;
      else if (a == "--sigma-px") o.fit.fit.sigma_px = std::stod(value());
      else if (a == "--prior-sd") o.fit.fit.prior_sd = o.fit.robust.prior_sd = std::stod(value());
      else if (a == "--robust-sigma-px") o.fit.robust.sigma_px = std::stod(value());
      else if (a == "--sigma-iod") o.fit.fit.sigma_iod = std::stod(value());
      else if (a == "--robust-sigma-iod") o.fit.robust.sigma_iod = std::stod(value());
      else if (a == "--dense-sigma-iod") o.fit.dense.dense_sigma_iod = std::stod(value());
      else if (a == "--dense-table") o.dense_table = value();
      else if (a == "--dense-prior-sd") o.fit.dense.prior_sd = std::stod(value());
      else if (a == "--huber") o.fit.robust.huber_k = std::stod(value());
      else if (a == "--photo-weight") o.fit.photo.weight = std::stod(value());
      else if (a == "--photo-iterations") o.fit.photo.iterations = std::stoi(value());
      else if (a == "--photo-margin-iod") o.fit.photo.inner_margin_iod = std::stod(value());
      else if (a == "--photo-detail-px") o.fit.photo.detail_sigma_px = std::stod(value());
      else if (a == "--turned-jaw") {  // drop | contour (LandmarkFitParams::TurnedJaw)
        const std::string s = value();
        if (s != "drop" && s != "contour") throw Error("--turned-jaw wants drop or contour");
        o.fit.robust.turned_jaw = o.fit.dense.turned_jaw =
            s == "drop" ? LandmarkFitParams::TurnedJaw::kDrop : LandmarkFitParams::TurnedJaw::kContour;
      } else if (a == "--contour-scale")
        o.fit.robust.contour_scale = o.fit.dense.contour_scale = std::stod(value());
      else if (a == "--part-scale") {  // PART=SCALE for robust-fit: jaw, brows, nose, eyes, mouth
        const std::string spec = value();
        const size_t eq = spec.find('=');
        if (eq == std::string::npos) throw Error("--part-scale wants PART=SCALE, e.g. brows=3");
        const std::string part = spec.substr(0, eq);
        const double scale = std::stod(spec.substr(eq + 1));
        const int first = part == "jaw" ? 0 : part == "brows" ? 17 : part == "nose" ? 27 : part == "eyes" ? 36
                        : part == "mouth" ? 48 : -1;
        if (first < 0) throw Error("--part-scale: unknown part '" + part + "' (jaw, brows, nose, eyes, mouth)");
        const int last = part == "jaw" ? 16 : part == "brows" ? 26 : part == "nose" ? 35 : part == "eyes" ? 47 : 67;
        for (int i = first; i <= last; ++i) o.fit.robust.point_scale[i] = scale;
      }
      else if (a == "--no-morph") o.shape.apply_morph = false;
      else if (a == "--landmark-stats") landmark_stats = true;
      else if (a == "--smile") smile = true;
      else if (a == "--photo-expression-cm") o.fit.photo.expression_moved_cm = std::stod(value());
      else if (a == "--photo-neutral-cameras") o.fit.photo_cameras_with_expression = false;
      else if (a == "--in-model-seed") in_model_seed = std::stoull(value());
      else if (a == "--out-of-model-seed") out_of_model_seed = std::stoull(value());
      else if (a == "--methods") {
        o.methods.clear();
        std::stringstream list(value());
        for (std::string m; std::getline(list, m, ',');) o.methods.push_back(parse_shape_method(m));
      } else {
        throw Error("unknown option '" + a +
                    "' (use --in-model N, --out-of-model N, --videos N, --no-texture, --fill-tone-sigma S, --no-view-alignment, --plain-fill, --face-tile-render, --default-eyes, --texture-size N, "
                    "--methods LIST, --stills DIR, --quiet; --help for all)");
      }
    }
    const FaceModel model = FaceModel::load_default();
    const HeadDatabase db = load_or_build_database(model, default_database_path(), true);
    const auto detector = make_landmark_detector(o.landmarker);
    // The test heads take their skin from photos, placed by dlib's points whatever
    // landmarker is judged, so that every landmarker sees the same images.
    const auto scene_detector =
        o.landmarker == Landmarker::kDlib ? nullptr : make_landmark_detector(Landmarker::kDlib);
    LandmarkDetector& scenes = scene_detector ? *scene_detector : *detector;
    std::printf("# headcast evaluation: %d in-model + %d out-of-model subjects, default method %s, landmarker %s\n\n", in_model,
                out_of_model, shape_method_name(kDefaultShapeMethod), landmarker_name(o.landmarker));
    if (in_model > 0) {
      auto subjects = eval::in_model_subjects(model, scenes, in_model, in_model_seed);
      if (smile)
        for (eval::EvalSubject& s : subjects) {
          s.novel_vertices_cm = s.mesh.vertices_cm;  // the avatar is neutral: judged against the neutral head
          eval::add_open_smile(model, s.mesh.vertices_cm);
        }
      const eval::SetReport r = eval::evaluate_set("in-model", subjects, model, db, *detector, o);
      std::printf("%s\n", eval::markdown_table(r).c_str());
      if (landmark_stats) print_landmark_stats(r);
      std::fflush(stdout);
    }
    if (out_of_model > 0) {
      const eval::SurreyModel sfm = eval::SurreyModel::load_fixture();
      const auto subjects = eval::out_of_model_subjects(sfm, scenes, out_of_model, out_of_model_seed);
      const eval::SetReport r = eval::evaluate_set("out-of-model", subjects, model, db, *detector, o);
      std::printf("%s\n", eval::markdown_table(r).c_str());
      if (landmark_stats) print_landmark_stats(r);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "method_eval: %s\n", e.what());
    return 1;
  }
}
