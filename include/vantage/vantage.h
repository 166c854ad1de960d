// Vantage: render a robot's candidate camera views of a labelled 3-D world off-screen and count what each sees.
//
// The one header a program needs to score views:
//   vantage::World world = vantage::load_world("map.bt");            // OctoMap .bt/.ot or scene .yaml
//   vantage::Camera camera = vantage::load_camera("camera.yaml");    // ROS camera_info YAML
//   auto evaluator = vantage::make_evaluator("embree", world);       // or egl, egl-compute, reference
//   std::vector<vantage::Pose> poses{vantage::pose_from_pan_tilt({1.0, 2.0, 1.2}, 0.5, -0.2)};
//   std::vector<vantage::ViewCounts> counts = evaluator->evaluate(camera, poses);
// Link Vantage::engine (find_package(Vantage CONFIG REQUIRED)); errors in inputs are vantage::InputError, which
// names the file, line, field and value. Robots (Vantage::robots) and planners (Vantage::planners) have their own
// headers under robots/ and planners/.
#pragma once

#include "engine/assets.h"
#include "engine/camera.h"
#include "engine/camera_io.h"
#include "engine/error.h"
#include "engine/evaluator.h"
#include "engine/pose_io.h"
#include "engine/seen_voxels.h"
#include "engine/world.h"
#include "engine/world_io.h"
