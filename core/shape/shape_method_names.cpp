// The shape methods' names, apart from the methods themselves, so that the daemon's config
// parser (and its fuzz target, tests/fuzz/fuzz_config.cpp) can check a name without linking
// the reconstruction.
#include "core/common/error.h"
#include "core/shape/shape_methods.h"

namespace headcast {
namespace {

struct NamedMethod {
  ShapeMethod method;
  const char* name;
};
constexpr NamedMethod kMethods[] = {{ShapeMethod::kMean, "mean"},
                                    {ShapeMethod::kRegions, "regions"},
                                    {ShapeMethod::kFit, "fit"},
                                    {ShapeMethod::kRegionsFit, "regions-fit"},
                                    {ShapeMethod::kRobustFit, "robust-fit"},
                                    {ShapeMethod::kDenseFit, "dense-fit"},
                                    {ShapeMethod::kPhotoFit, "photo-fit"}};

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
  throw Error("unknown shape method '" + name + "' (use mean, regions, fit, regions-fit, robust-fit, dense-fit or photo-fit)");
}

}  // namespace headcast
