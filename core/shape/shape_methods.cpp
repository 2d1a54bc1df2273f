#include "core/shape/shape_methods.h"

#include <chrono>

#include "core/common/error.h"
#include "core/database/head_database.h"

namespace headcast {
namespace {

struct NamedMethod {
  ShapeMethod method;
  const char* name;
};
constexpr NamedMethod kMethods[] = {{ShapeMethod::kMean, "mean"},
                                    {ShapeMethod::kRegions, "regions"},
                                    {ShapeMethod::kFit, "fit"},
                                    {ShapeMethod::kRegionsFit, "regions-fit"}};

std::vector<FitView> fit_views(const std::vector<ShapeView>& views) {
  std::vector<FitView> out;
  for (const ShapeView& v : views) out.push_back({v.landmarks, v.intrinsics});
  return out;
}

}  // namespace

const char* shape_method_name(ShapeMethod method) {
  for (const auto& m : kMethods)
    if (m.method == method) return m.name;
  return "?";
}

std::vector<std::string> shape_method_names() {
  std::vector<std::string> names;
  for (const auto& m : kMethods) names.push_back(m.name);
  return names;
}

ShapeMethod parse_shape_method(const std::string& name) {
  for (const auto& m : kMethods)
    if (name == m.name) return m.method;
  throw Error("unknown shape method '" + name + "' (use mean, regions, fit or regions-fit)");
}

ShapeMethods::ShapeMethods(const ShapeReconstructor& regions, const LandmarkFitter& fitter, LandmarkFitParams fit)
    : regions_(regions), fitter_(fitter), fit_params_(fit) {}

MethodShape ShapeMethods::reconstruct(ShapeMethod method, const std::vector<ShapeView>& views) const {
  if (views.empty()) throw Error("shape reconstruction: no views");
  const auto t0 = std::chrono::steady_clock::now();
  MethodShape out;
  const ShapeView& frontal = views.front();
  switch (method) {
    case ShapeMethod::kMean:
      out.vertices = regions_.database().mean_head();
      break;
    case ShapeMethod::kRegions:
      out.regions = regions_.reconstruct(frontal.image, frontal.landmarks, frontal.intrinsics);
      out.vertices = out.regions->vertices;
      break;
    case ShapeMethod::kFit:
      out.fit = fitter_.fit(fit_views(views), fit_params_);
      out.vertices = fitter_.shape(out.fit->coeffs);
      break;
    case ShapeMethod::kRegionsFit: {
      out.regions = regions_.reconstruct(frontal.image, frontal.landmarks, frontal.intrinsics);
      // The regions' head seen through the identity basis is the prior mean; only the
      // fit's change of coefficients is added, so the detail outside the basis stays.
      const Eigen::VectorXd c_regions = fitter_.project_shape(out.regions->vertices);
      out.fit = fitter_.fit(fit_views(views), fit_params_, c_regions);
      out.vertices = fitter_.add_identity(out.regions->vertices, out.fit->coeffs - c_regions);
      break;
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace headcast
