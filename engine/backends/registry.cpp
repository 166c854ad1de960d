#include "engine/backends/backends.h"
#include "engine/error.h"

namespace vantage {

std::vector<std::string> backend_names() { return {"embree", "egl", "egl-compute", "reference"}; }

std::unique_ptr<Evaluator> make_evaluator(std::string_view name, const World& world, int threads) {
  if (threads < 0) throw InputError("", 0, "threads", std::to_string(threads), "0 (all cores) or a positive count");
  if (name == "reference") return make_reference_evaluator(world, threads);
  if (name == "embree") return make_embree_evaluator(world, threads);
  if (name == "egl") return make_egl_raster_evaluator(world, threads);
  if (name == "egl-compute") return make_egl_compute_evaluator(world, threads);
  std::string names;
  for (const auto& known : backend_names()) names += (names.empty() ? "" : ", ") + known;
  throw InputError("", 0, "backend", std::string(name), "one of: " + names);
}

}  // namespace vantage
