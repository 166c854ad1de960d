#include "engine/backends/backends.h"
#include "engine/error.h"

#include <algorithm>
#include <array>

namespace vantage {
namespace {

using Factory = std::unique_ptr<Evaluator> (*)(const World&, const BackendOptions&);

struct Backend {
  std::string_view name;
  Factory factory;
  bool traces_distorted_cameras;  // each pixel's own ray; the raster backend projects and rasterises as a pinhole
  bool renders_through_gl;        // an EGL context current on the thread that made the evaluator
};

// Every backend, in the order `vantage info` lists them: make_evaluator and backend_names both read this table.
constexpr std::array kBackends = {
    Backend{"embree", make_embree_evaluator, true, false},
    Backend{"egl", make_egl_raster_evaluator, false, true},
    Backend{"egl-compute", make_egl_compute_evaluator, true, true},
    Backend{"reference", make_reference_evaluator, true, false},
};

void validate(const BackendOptions& options) {
  if (options.threads < 0)
    throw InputError("", 0, "threads", std::to_string(options.threads), "0 (every core) or a positive count");
  if (options.egl_device && *options.egl_device < 0)
    throw InputError("", 0, "egl_device", std::to_string(*options.egl_device), "an EGL device number >= 0 (or none)");
}

}  // namespace

GuardedEvaluator::GuardedEvaluator(std::unique_ptr<Evaluator> backend) : backend_(std::move(backend)) {}

std::string GuardedEvaluator::description() const {
  return guard_backend_call(name(), "describing itself", [&] { return backend_->description(); });
}

std::vector<ViewCounts> GuardedEvaluator::evaluate(const Camera& camera, std::span<const Pose> poses,
                                                   const EvaluateOptions& options) {
  return guard_backend_call(name(), "evaluating " + std::to_string(poses.size()) + " poses",
                            [&] { return backend_->evaluate(camera, poses, options); });
}

LabelImage GuardedEvaluator::render(const Camera& camera, const Pose& pose) {
  return guard_backend_call(name(), "rendering a view", [&] { return backend_->render(camera, pose); });
}

std::vector<PointVisibility> GuardedEvaluator::point_visibility(const Camera& camera, std::span<const Pose> poses,
                                                                std::span<const Eigen::Vector3d> points) {
  return guard_backend_call(name(), "testing the visibility of " + std::to_string(points.size()) + " points",
                            [&] { return backend_->point_visibility(camera, poses, points); });
}

std::vector<std::string> backend_names() {
  std::vector<std::string> names;
  for (const Backend& backend : kBackends) names.emplace_back(backend.name);
  return names;
}

std::vector<std::string> backends_for_distorted_cameras() {
  std::vector<std::string> names;
  for (const Backend& backend : kBackends)
    if (backend.traces_distorted_cameras) names.emplace_back(backend.name);
  return names;
}

bool backend_renders_through_gl(std::string_view name) {
  return std::any_of(kBackends.begin(), kBackends.end(),
                     [&](const Backend& backend) { return backend.name == name && backend.renders_through_gl; });
}

void require_backend_for_camera(std::string_view backend, const Camera& camera, const std::string& camera_file) {
  if (!camera.distorted()) return;
  const std::vector<std::string> takers = backends_for_distorted_cameras();
  if (std::find(takers.begin(), takers.end(), backend) != takers.end()) return;
  std::string names;
  for (std::size_t k = 0; k < takers.size(); ++k)
    names.append(k == 0 ? "" : k + 1 == takers.size() ? " or " : ", ").append(takers[k]);
  throw InputError(camera_file, 0, "distortion_model", distortion_model_name(camera.distortion.model()),
                   "a pinhole camera for the " + std::string(backend) +
                       " backend, which renders as a pinhole does: a distorted camera's pixel rays are traced by the " +
                       names + " backend (or render the rectified image: vantage: {image: rectified})");
}

std::unique_ptr<Evaluator> make_evaluator(std::string_view name, const World& world, const BackendOptions& options) {
  for (const Backend& backend : kBackends)
    if (backend.name == name) {
      validate(options);
      return std::make_unique<GuardedEvaluator>(guard_backend_call(
          std::string(backend.name), "starting", [&] { return backend.factory(world, options); }));
    }
  std::string names;
  for (const Backend& backend : kBackends) names.append(names.empty() ? "" : ", ").append(backend.name);
  throw InputError("", 0, "backend", std::string(name), "one of: " + names);
}

}  // namespace vantage
