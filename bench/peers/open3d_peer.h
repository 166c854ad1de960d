// The Open3D peer: Open3D's RaycastingScene (Embree inside) on the world's visible face mesh — the greedy-merged
// quads of vantage::mesh_world(world, FaceSet::visible) as two triangles each, every triangle carrying its quad's
// cell — one ray per pixel, the hit triangle's cell giving the pixel class.
#pragma once

#include "engine/evaluator.h"

#include <memory>
#include <string>

namespace vantage::peers {

class Open3dPeer {
 public:
  explicit Open3dPeer(const World& world);
  ~Open3dPeer();
  std::size_t triangle_count() const;
  // Casts two rays at a unit quad one metre away: "" when Open3D hits it at t = 1, otherwise what went wrong
  // (Debian 12's libOpen3D 0.16.1 with its system Embree 3.13 reports no hit at all on the machine measured).
  static std::string self_test();
  // threads = 0: Open3D's automatic choice (all cores).
  ViewCounts counts(const Camera& camera, const Pose& pose, int threads) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage::peers
