// Factories of the backends, behind make_evaluator (engine/evaluator.h), which validates the options first and
// finds the factory by name in one table (engine/backends/registry.cpp). Each backend lives in its own file.
#pragma once

#include "engine/error.h"
#include "engine/evaluator.h"

#include <memory>
#include <new>
#include <string>

namespace vantage {

std::unique_ptr<Evaluator> make_reference_evaluator(const World& world, const BackendOptions& options);
std::unique_ptr<Evaluator> make_embree_evaluator(const World& world, const BackendOptions& options);
// OpenGL 4.5 through headless EGL (engine/backends/egl_*.cpp): rasterised merged faces, and compute-shader ray
// casting, on the EGL device options.egl_device (any, when unset); options.require_gpu refuses software renderers.
std::unique_ptr<Evaluator> make_egl_raster_evaluator(const World& world, const BackendOptions& options);
std::unique_ptr<Evaluator> make_egl_compute_evaluator(const World& world, const BackendOptions& options);

// The evaluator make_evaluator returns: `backend` with every call guarded, so that an error other than
// InputError and BackendUnavailable leaves as a BackendFailure that names the backend and the call ("backend
// 'embree' failed while evaluating 12 poses: out of memory") instead of escaping as whatever the library threw.
class GuardedEvaluator final : public Evaluator {
 public:
  explicit GuardedEvaluator(std::unique_ptr<Evaluator> backend);
  std::string name() const override { return backend_->name(); }
  std::string description() const override;
  std::vector<ViewCounts> evaluate(const Camera& camera, std::span<const Pose> poses,
                                   const EvaluateOptions& options = {}) override;
  LabelImage render(const Camera& camera, const Pose& pose) override;
  std::vector<PointVisibility> point_visibility(const Camera& camera, std::span<const Pose> poses,
                                                std::span<const Eigen::Vector3d> points) override;
  Evaluator& backend() { return *backend_; }

 private:
  std::unique_ptr<Evaluator> backend_;
};

// Runs `call`, turning an error other than InputError and BackendUnavailable into a BackendFailure naming
// `backend` and `doing` ("starting", "evaluating 12 poses").
template <typename Call>
auto guard_backend_call(const std::string& backend, const std::string& doing, Call call) {
  try {
    return call();
  } catch (const InputError&) {
    throw;
  } catch (const BackendUnavailable&) {
    throw;
  } catch (const BackendFailure&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw BackendFailure("backend '" + backend + "' failed while " + doing + ": out of memory");
  } catch (const std::exception& error) {
    throw BackendFailure("backend '" + backend + "' failed while " + doing + ": " + error.what());
  } catch (...) {
    throw BackendFailure("backend '" + backend + "' failed while " + doing + ": an unknown exception");
  }
}

}  // namespace vantage
