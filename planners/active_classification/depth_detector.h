// The static detector of paper 004 (section IV): the object's points from a noisy depth image, their Fast Point
// Feature Histograms, and a vocabulary tree over the FPFH of templates (an object seen from a viewpoint of the
// view sphere) that ranks templates by the distance of tf-idf weighted, normalised node-count vectors. The best
// template's class and viewpoint are the detection.
//
// - Depth noise (a Kinect-like sensor): Gaussian along each pixel's ray, σ(z) = scale · (1.2 mm + 1.9 mm/m² ·
//   (z − 0.4 m)²), the axial noise Nguyen, Izadi and Lovell (3DIMPVT 2012) measured on a Kinect; scale 0 renders
//   exact depth.
// - Segmentation by the object's label id (the paper's own simplification: its tabletop segmentation).
// - FPFH: Open3D's ComputeFPFHFeature (33 bins) over normals estimated from the neighbours and turned towards
//   the camera.
// - The vocabulary tree: hierarchical k-means (OpenCV's cv::kmeans, k-means++ seeding) of the templates'
//   features, `branching` children per node, `depth` levels; node i weighs w_i = ln(|T| / |T_i|), |T_i| the
//   templates with at least one feature through it; a cloud's vector holds n_i·w_i, normalised (L2).
#pragma once

#include "engine/camera.h"
#include "engine/evaluator.h"
#include "planners/active_classification/tabletop_scenes.h"

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace vantage::planners::active_classification {

struct DepthNoise {
  double scale = 1.0;
  double sigma(double depth) const { return scale * (0.0012 + 0.0019 * (depth - 0.4) * (depth - 0.4)); }
};

// The object's points in the camera frame, and the image point each came from.
struct ObjectCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
};

// The points of pixels showing landmark `id`, each moved along its ray by the depth noise.
ObjectCloud object_cloud(const LabelImage& image, const Camera& camera, std::uint16_t id, const DepthNoise& noise,
                         std::mt19937_64& rng);

// Occlusion states of a cloud (paper 004, section V): cut from one side. The sides are taken about the image point
// of the view sphere's centre (where the object stands), `centre`.
enum Occlusion { occlusion_none = 0, occlusion_left, occlusion_right, occlusion_top, occlusion_bottom };
constexpr int occlusion_state_count = 5;
std::vector<std::string> occlusion_names();  // "none", "left", "right", "top", "bottom"
// The cloud less its points on the given side of the centre: what an occluder there leaves.
ObjectCloud cut_cloud(const ObjectCloud& cloud, int occlusion, const Eigen::Vector2d& centre);
// The state a measured cloud is in: a side holding fewer than `ratio` times the points of the opposite side is cut
// (the most cut side when several are); otherwise none.
int occlusion_state(const ObjectCloud& cloud, const Eigen::Vector2d& centre, double ratio = 0.3);

struct FeatureOptions {
  double normal_radius = 0.015;  // m, neighbours for the normals
  double feature_radius = 0.03;  // m, neighbours for the histograms
  int max_neighbours = 60;
  // Image cells the words are counted in (1: one bag of words, the paper's; 2: left and right of the object's
  // middle; 4: its quadrants). Local features alone hardly tell a handle on the left from one on the right (FPFH
  // of mirror images are alike), which is what tells the mug's yaw: counting per cell keeps where the words are.
  // On the validation scenes (seeds 1-35, 4 renders per viewpoint) single-view accuracy was 28.6 % with 1 cell,
  // 41.4 % with 2 and 48.1 % with 4.
  int spatial_cells = 4;
};
// The cell of each point (0 .. cells − 1) about the image point `centre`.
std::vector<int> spatial_cells(const ObjectCloud& cloud, int cells, const Eigen::Vector2d& centre);
// One FPFH per point: 33 × N.
Eigen::MatrixXf fpfh_features(const ObjectCloud& cloud, const FeatureOptions& options = {});

class VocabularyTree {
 public:
  VocabularyTree() = default;
  // Trains on features (33 × N, columns) drawn from every template; N may be subsampled by the caller.
  VocabularyTree(const Eigen::MatrixXf& features, int branching, int depth, std::uint64_t seed);
  // The nodes a feature passes (one per level, below the root), as indices into [0, node_count()).
  std::vector<int> path(const Eigen::VectorXf& feature) const;
  int node_count() const { return static_cast<int>(centres_.size()); }
  // n_i per node of a set of features, per cell: [cell · node_count() + node] (every feature in cell 0 without
  // `cells_of`).
  Eigen::VectorXf node_counts(const Eigen::MatrixXf& features, const std::vector<int>* cells_of = nullptr,
                              int cells = 1) const;

  nlohmann::json to_json() const;
  static VocabularyTree from_json(const nlohmann::json& json);

 private:
  int branching_ = 0, depth_ = 0;
  std::vector<Eigen::VectorXf> centres_;   // per node
  std::vector<std::vector<int>> children_;  // per node, and the root's at the back
};

// A template: a class seen from one viewpoint of the nominal view sphere (object frame).
struct Template {
  TabletopShape shape = TabletopShape::mug;
  int viewpoint = 0;
};

// The "VP-Tree": templates and their weighted vectors over a vocabulary tree.
class TemplateMatcher {
 public:
  TemplateMatcher() = default;
  // template_counts: node_counts of each template in `cells` cells.
  TemplateMatcher(VocabularyTree tree, int cells, std::vector<Template> templates,
                  const std::vector<Eigen::VectorXf>& template_counts);
  struct Match {
    int template_index = -1;
    double score = 0;  // ‖q/‖q‖ − d/‖d‖‖, lower is better
  };
  // The best template for a cloud's features and their cells (template_index −1 for no features).
  Match match(const Eigen::MatrixXf& features, const std::vector<int>& cells_of) const;
  int cells() const { return cells_; }
  const std::vector<Template>& templates() const { return templates_; }
  const VocabularyTree& tree() const { return tree_; }

  nlohmann::json to_json() const;
  static TemplateMatcher from_json(const nlohmann::json& json);

 private:
  VocabularyTree tree_;
  int cells_ = 1;
  std::vector<Template> templates_;
  Eigen::VectorXf weights_;                // w_i
  std::vector<Eigen::VectorXf> vectors_;  // normalised d per template
};

}  // namespace vantage::planners::active_classification
