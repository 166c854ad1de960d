// The observation model of paper 004 (section V), built offline by simulation: every class alone in the middle of
// the table, seen from each viewpoint of a fine nominal view sphere (object frame); the templates of the detector
// from exact renders, and the nominal model h°(z | v°, class, ζ) as the histogram of the detector's actual
// outputs over noisy renders of each viewpoint, in each occlusion state (the cloud whole and cut on each side, each
// counted in the state the online check reads off it). The planning
// model h(z | x, m, ζ) follows by the paper's lookup: the planning viewpoint x turned into hypothesis m's object
// frame, then the nearest nominal viewpoint; "absent" averages the distractor classes over yaws.
//
// The detector's output z (the observation): for a mug template, the yaw bin (60° wide, centred on 0°, 60°, …) of
// the template's viewpoint azimuth in the object frame, "reads_0" … "reads_300"; for a distractor template,
// "reads_other". A view with fewer than min_points object points gives no observation.
//
// The nominal sphere is the upper hemisphere (from 5° elevation): views from below the table top cannot be taken.
#pragma once

#include "engine/camera.h"
#include "planners/active_classification/classification_model.h"
#include "planners/active_classification/depth_detector.h"
#include "planners/active_classification/view_strategies.h"

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace vantage {
class Evaluator;
}

namespace vantage::planners::active_classification {

struct TrainingOptions {
  ObjectSet objects;
  int nominal_viewpoints = 128;
  double nominal_min_elevation = 5.0 * 3.14159265358979323846 / 180;
  int planning_viewpoints = 42;
  double planning_min_elevation = 10.0 * 3.14159265358979323846 / 180;
  int renders_per_viewpoint = 20;
  double radius = 1.0;     // m, of the view sphere
  DepthNoise noise;        // of the renders the histograms are made of (the templates are exact)
  FeatureOptions features;
  int tree_branching = 8, tree_depth = 3;
  int tree_training_features = 60000;  // features subsampled for the k-means
  int min_points = 30;     // object points a view needs for a detection
  double occlusion_ratio = 0.3;
  double pseudo_count = 0.5;  // added to every histogram bin: outputs never seen in training keep a small chance
  double measurement_cost = 1.0, wrong_decision_cost = 75.0;
  std::uint64_t seed = 1;
  std::string backend = "embree";
};

// Everything `vantage classify train` builds: the detector and the models.
struct ClassifierModel {
  TrainingOptions options;
  Camera camera;                                // the depth sensor (a Kinect at half resolution)
  TemplateMatcher matcher;
  std::vector<Eigen::Vector3d> nominal_viewpoints;
  // Counts of the detector's outputs: [((shape·N + v)·ζ_count + ζ)·Z + z], shapes as in shape_index.
  std::vector<double> nominal_counts;
  ClassificationModel planning;                 // h at the planning viewpoints, per hypothesis and ζ

  // The detector's output for a view rendered from `pose` of a world whose middle object is landmark 1.
  Measurement detect(const LabelImage& image, std::mt19937_64& rng, const DepthNoise* noise_override = nullptr) const;
};

// Runs `work` (which may use tbb::parallel_for) with the threads `backend` can take: the GL backends render on
// the calling thread only (a GL context made on a pool thread outlives that thread's state and breaks the
// process's exit), the CPU backends on every core.
void with_backend_threads(const std::string& backend, const std::function<void()>& work);

// The observation names: "reads_0" … "reads_300", "reads_other".
std::vector<std::string> observation_names();
constexpr int observation_other = yaw_hypotheses;

// The sensor: the Kinect-class depth camera at half resolution (320 × 240, fx = fy = 262.5 px).
Camera classification_camera();
// The pose of the sensor at view-sphere direction `direction`, looking at the sphere's centre.
Pose view_pose(const Eigen::Vector3d& direction, double radius);

struct TrainingProgress {
  std::string stage;  // "templates", "tree", "histograms"
  int done = 0, total = 0;
};

// h(· | x, m, ζ) for a sensor at view-sphere direction x (world frame): for a yaw hypothesis the nominal model of
// the object of interest at the nominal viewpoint nearest to x turned into that hypothesis' object frame; for
// "absent" the distractors' nominal models averaged over the classes and twelve yaws (30° apart). Histograms are
// smoothed by the pseudo-count.
Eigen::VectorXd observation_likelihood(const ClassifierModel& model, const Eigen::Vector3d& direction, int hypothesis,
                                       int occlusion);

ClassifierModel train_classifier(const TrainingOptions& options,
                                 const std::function<void(const TrainingProgress&)>& progress = {});

nlohmann::json to_json(const ClassifierModel& model);
// Throws InputError naming `source`.
ClassifierModel classifier_from_json(const nlohmann::json& json, const std::string& source);

}  // namespace vantage::planners::active_classification
