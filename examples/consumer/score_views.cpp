// Scores the sample poses of the built-in search room (or of the world given) with two backends, prints each
// pose's counts and whether the backends agree, and reads the next-best-view planner's default parameters: an
// installed Vantage used through its headers, libraries and shared data alone.
#include <vantage/vantage.h>

#include "planners/nbv_modelling/modelling_parameters.h"

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

int main(int argc, char** argv) try {
  const std::string world_file = argc > 1 ? argv[1] : vantage::asset_path("scenes/search_room.yaml").string();
  const vantage::World world = vantage::load_world(world_file);
  const vantage::Camera camera = vantage::load_camera(vantage::asset_path("cameras/default.yaml").string());
  const std::vector<vantage::Pose> poses =
      vantage::load_poses(vantage::asset_path("poses/search_room_poses.csv").string());

  const auto reference = vantage::make_evaluator("reference", world);
  const auto embree = vantage::make_evaluator("embree", world);
  const std::vector<vantage::ViewCounts> exact = reference->evaluate(camera, poses);
  const std::vector<vantage::ViewCounts> cast = embree->evaluate(camera, poses);
  int disagreements = 0;
  std::printf("pose unknown_px occupied_px landmark_px unknown_voxels (reference; embree agrees?)\n");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const bool agree = exact[i].unknown_px == cast[i].unknown_px && exact[i].occupied_px == cast[i].occupied_px &&
                       exact[i].landmark_px == cast[i].landmark_px && exact[i].unknown_voxels == cast[i].unknown_voxels;
    disagreements += !agree;
    std::printf("%4zu %10llu %11llu %11llu %14llu %s\n", i, (unsigned long long)exact[i].unknown_px,
                (unsigned long long)exact[i].occupied_px, (unsigned long long)exact[i].landmark_px,
                (unsigned long long)exact[i].unknown_voxels, agree ? "yes" : "NO");
  }

  vantage::planners::nbv_modelling::ModellingParameters modelling;
  vantage::planners::nbv_modelling::declare_parameters(modelling).read_file(
      vantage::asset_path("modelling/default.yaml").string());
  std::printf("%zu poses of %s; %d disagreements; modelling parameters read from %s\n", poses.size(),
              world_file.c_str(), disagreements, vantage::asset_path("modelling/default.yaml").c_str());
  return disagreements == 0 ? 0 : 1;
} catch (const std::exception& error) {
  std::fprintf(stderr, "score_views: %s\n", error.what());
  return 2;
}
