#include "planners/active_classification/depth_detector.h"

#include <nlohmann/json.hpp>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Feature.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vantage::planners::active_classification {

ObjectCloud object_cloud(const LabelImage& image, const Camera& camera, std::uint16_t id, const DepthNoise& noise,
                         std::mt19937_64& rng) {
  ObjectCloud cloud;
  std::normal_distribution<double> gaussian(0.0, 1.0);
  for (int j = 0; j < image.height; ++j)
    for (int i = 0; i < image.width; ++i) {
      const std::size_t at = static_cast<std::size_t>(j) * image.width + i;
      if (image.classes[at] != PixelClass::landmark || image.landmark_ids[at] != id) continue;
      const Eigen::Vector3d ray = camera.ray_direction(i, j).normalized();
      const double depth = image.depths[at];
      const double range = image.ranges[at] + noise.sigma(depth) * gaussian(rng);
      cloud.points.push_back(ray * range);
      cloud.pixels.emplace_back(i, j);
    }
  return cloud;
}

std::vector<std::string> occlusion_names() { return {"none", "left", "right", "top", "bottom"}; }

namespace {

// Whether an image point lies on the given side of the centre (image y grows downwards: top is y < centre).
bool on_side(const Eigen::Vector2d& pixel, int occlusion, const Eigen::Vector2d& centre) {
  switch (occlusion) {
    case occlusion_left: return pixel.x() < centre.x();
    case occlusion_right: return pixel.x() > centre.x();
    case occlusion_top: return pixel.y() < centre.y();
    case occlusion_bottom: return pixel.y() > centre.y();
    default: return false;
  }
}

}  // namespace

std::vector<int> spatial_cells(const ObjectCloud& cloud, int cells, const Eigen::Vector2d& centre) {
  std::vector<int> cell(cloud.pixels.size(), 0);
  for (std::size_t k = 0; k < cloud.pixels.size(); ++k) {
    const bool right = cloud.pixels[k].x() >= centre.x(), below = cloud.pixels[k].y() >= centre.y();
    if (cells == 2) cell[k] = right;
    if (cells == 4) cell[k] = right + 2 * below;
  }
  return cell;
}

ObjectCloud cut_cloud(const ObjectCloud& cloud, int occlusion, const Eigen::Vector2d& centre) {
  ObjectCloud kept;
  for (std::size_t k = 0; k < cloud.points.size(); ++k)
    if (!on_side(cloud.pixels[k], occlusion, centre)) {
      kept.points.push_back(cloud.points[k]);
      kept.pixels.push_back(cloud.pixels[k]);
    }
  return kept;
}

int occlusion_state(const ObjectCloud& cloud, const Eigen::Vector2d& centre, double ratio) {
  int count[occlusion_state_count] = {0, 0, 0, 0, 0};
  for (const Eigen::Vector2d& pixel : cloud.pixels)
    for (int side = occlusion_left; side < occlusion_state_count; ++side) count[side] += on_side(pixel, side, centre);
  const auto opposite = [](int side) { return side % 2 == 1 ? side + 1 : side - 1; };
  int state = occlusion_none;
  double least = ratio;
  for (int side = occlusion_left; side < occlusion_state_count; ++side) {
    const int other = count[opposite(side)];
    if (other == 0) continue;
    const double fraction = static_cast<double>(count[side]) / other;
    if (fraction < least) least = fraction, state = side;
  }
  return state;
}

Eigen::MatrixXf fpfh_features(const ObjectCloud& cloud, const FeatureOptions& options) {
  if (cloud.points.size() < 3) return Eigen::MatrixXf(33, 0);
  open3d::geometry::PointCloud points(cloud.points);
  points.EstimateNormals(open3d::geometry::KDTreeSearchParamHybrid(options.normal_radius, options.max_neighbours));
  points.OrientNormalsTowardsCameraLocation(Eigen::Vector3d::Zero());  // the cloud is in the camera frame
  const auto feature = open3d::pipelines::registration::ComputeFPFHFeature(
      points, open3d::geometry::KDTreeSearchParamHybrid(options.feature_radius, options.max_neighbours));
  return feature->data_.cast<float>();
}

VocabularyTree::VocabularyTree(const Eigen::MatrixXf& features, int branching, int depth, std::uint64_t seed)
    : branching_(branching), depth_(depth) {
  if (branching < 2 || depth < 1) throw std::invalid_argument("a vocabulary tree needs branching >= 2, depth >= 1");
  cv::setRNGSeed(static_cast<int>(seed % 2147483647u));
  // Each node splits the features that reach it into `branching` clusters (fewer when it holds fewer features).
  struct Pending {
    int parent;  // -1: the root
    std::vector<int> members;
    int level;
  };
  std::vector<Pending> queue;
  std::vector<int> all(static_cast<std::size_t>(features.cols()));
  for (int k = 0; k < features.cols(); ++k) all[k] = k;
  queue.push_back({-1, all, 0});
  std::vector<int> root_children;
  for (std::size_t next = 0; next < queue.size(); ++next) {
    const Pending node = queue[next];
    if (node.level == depth || static_cast<int>(node.members.size()) < 2) continue;
    const int k = std::min<int>(branching, static_cast<int>(node.members.size()));
    cv::Mat samples(static_cast<int>(node.members.size()), static_cast<int>(features.rows()), CV_32F);
    for (std::size_t r = 0; r < node.members.size(); ++r)
      for (int c = 0; c < features.rows(); ++c) samples.at<float>(static_cast<int>(r), c) = features(c, node.members[r]);
    cv::Mat labels, centres;
    cv::kmeans(samples, k, labels, cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 20, 1e-4), 1,
               cv::KMEANS_PP_CENTERS, centres);
    std::vector<std::vector<int>> members(static_cast<std::size_t>(k));
    for (std::size_t r = 0; r < node.members.size(); ++r) members[labels.at<int>(static_cast<int>(r))].push_back(node.members[r]);
    for (int child = 0; child < k; ++child) {
      const int index = static_cast<int>(centres_.size());
      Eigen::VectorXf centre(features.rows());
      for (int c = 0; c < features.rows(); ++c) centre[c] = centres.at<float>(child, c);
      centres_.push_back(centre);
      children_.emplace_back();
      (node.parent < 0 ? root_children : children_[node.parent]).push_back(index);
      queue.push_back({index, std::move(members[child]), node.level + 1});
    }
  }
  children_.push_back(root_children);
}

std::vector<int> VocabularyTree::path(const Eigen::VectorXf& feature) const {
  std::vector<int> nodes;
  const std::vector<int>* children = &children_.back();
  while (!children->empty()) {
    int best = children->front();
    float best_distance = std::numeric_limits<float>::infinity();
    for (const int child : *children) {
      const float distance = (centres_[child] - feature).squaredNorm();
      if (distance < best_distance) best_distance = distance, best = child;
    }
    nodes.push_back(best);
    children = &children_[best];
  }
  return nodes;
}

Eigen::VectorXf VocabularyTree::node_counts(const Eigen::MatrixXf& features, const std::vector<int>* cells_of,
                                            int cells) const {
  Eigen::VectorXf counts = Eigen::VectorXf::Zero(static_cast<Eigen::Index>(cells) * node_count());
  for (int k = 0; k < features.cols(); ++k) {
    const int offset = (cells_of ? (*cells_of)[k] : 0) * node_count();
    for (const int node : path(features.col(k))) counts[offset + node] += 1;
  }
  return counts;
}

nlohmann::json VocabularyTree::to_json() const {
  nlohmann::json centres = nlohmann::json::array();
  for (const auto& centre : centres_) centres.push_back(std::vector<float>(centre.data(), centre.data() + centre.size()));
  return {{"branching", branching_}, {"depth", depth_}, {"centres", centres}, {"children", children_}};
}

VocabularyTree VocabularyTree::from_json(const nlohmann::json& json) {
  VocabularyTree tree;
  tree.branching_ = json.at("branching").get<int>();
  tree.depth_ = json.at("depth").get<int>();
  for (const auto& centre : json.at("centres")) {
    const auto values = centre.get<std::vector<float>>();
    if (values.size() != 33) throw std::invalid_argument("vocabulary tree: a centre of other than 33 values");
    tree.centres_.emplace_back(Eigen::Map<const Eigen::VectorXf>(values.data(), static_cast<Eigen::Index>(values.size())));
  }
  tree.children_ = json.at("children").get<std::vector<std::vector<int>>>();
  if (tree.children_.size() != tree.centres_.size() + 1) throw std::invalid_argument("vocabulary tree: inconsistent");
  // Built breadth first, a node's children come after it (the root's list is the last): no cycle can be read.
  for (std::size_t node = 0; node < tree.children_.size(); ++node)
    for (const int child : tree.children_[node])
      if (child < 0 || child >= tree.node_count() ||
          (node + 1 < tree.children_.size() && child <= static_cast<int>(node)))
        throw std::invalid_argument("vocabulary tree: a child out of range or before its parent");
  return tree;
}

namespace {

Eigen::VectorXf normalised(Eigen::VectorXf vector) {
  const float norm = vector.norm();
  if (norm > 0) vector /= norm;
  return vector;
}

}  // namespace

TemplateMatcher::TemplateMatcher(VocabularyTree tree, int cells, std::vector<Template> templates,
                                 const std::vector<Eigen::VectorXf>& template_counts)
    : tree_(std::move(tree)), cells_(cells), templates_(std::move(templates)) {
  if (template_counts.size() != templates_.size()) throw std::invalid_argument("one count vector per template");
  if (cells != 1 && cells != 2 && cells != 4) throw std::invalid_argument("spatial cells must be 1, 2 or 4");
  // w_i = ln(|T| / |T_i|): a node every template passes weighs nothing; one node that no template passes cannot
  // be reached by a query either, and weighs 0 too.
  const int size = cells_ * tree_.node_count();
  Eigen::VectorXf passing = Eigen::VectorXf::Zero(size);
  for (const auto& counts : template_counts) {
    if (counts.size() != size) throw std::invalid_argument("template counts of another tree or cell count");
    passing += (counts.array() > 0).cast<float>().matrix();
  }
  weights_ = Eigen::VectorXf::Zero(size);
  for (int i = 0; i < size; ++i)
    if (passing[i] > 0) weights_[i] = std::log(static_cast<float>(templates_.size()) / passing[i]);
  for (const auto& counts : template_counts) vectors_.push_back(normalised(counts.cwiseProduct(weights_)));
}

TemplateMatcher::Match TemplateMatcher::match(const Eigen::MatrixXf& features, const std::vector<int>& cells_of) const {
  Match best;
  if (features.cols() == 0) return best;
  const Eigen::VectorXf query = normalised(tree_.node_counts(features, &cells_of, cells_).cwiseProduct(weights_));
  best.score = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < vectors_.size(); ++t) {
    const double score = (query - vectors_[t]).norm();
    if (score < best.score) best.score = score, best.template_index = static_cast<int>(t);
  }
  return best;
}

nlohmann::json TemplateMatcher::to_json() const {
  nlohmann::json templates = nlohmann::json::array();
  for (std::size_t t = 0; t < templates_.size(); ++t)
    templates.push_back({{"shape", to_string(templates_[t].shape)},
                         {"viewpoint", templates_[t].viewpoint},
                         {"vector", std::vector<float>(vectors_[t].data(), vectors_[t].data() + vectors_[t].size())}});
  return {{"tree", tree_.to_json()},
          {"cells", cells_},
          {"weights", std::vector<float>(weights_.data(), weights_.data() + weights_.size())},
          {"templates", templates}};
}

TemplateMatcher TemplateMatcher::from_json(const nlohmann::json& json) {
  TemplateMatcher matcher;
  matcher.tree_ = VocabularyTree::from_json(json.at("tree"));
  matcher.cells_ = json.at("cells").get<int>();
  if (matcher.cells_ != 1 && matcher.cells_ != 2 && matcher.cells_ != 4)
    throw std::invalid_argument("template matcher: spatial cells must be 1, 2 or 4");
  const auto weights = json.at("weights").get<std::vector<float>>();
  if (static_cast<int>(weights.size()) != matcher.cells_ * matcher.tree_.node_count())
    throw std::invalid_argument("template matcher: one weight per node");
  matcher.weights_ = Eigen::Map<const Eigen::VectorXf>(weights.data(), static_cast<Eigen::Index>(weights.size()));
  for (const auto& entry : json.at("templates")) {
    Template t;
    t.shape = shape_from_string(entry.at("shape").get<std::string>());
    t.viewpoint = entry.at("viewpoint").get<int>();
    const auto vector = entry.at("vector").get<std::vector<float>>();
    if (vector.size() != weights.size()) throw std::invalid_argument("template matcher: one value per node");
    matcher.templates_.push_back(t);
    matcher.vectors_.emplace_back(Eigen::Map<const Eigen::VectorXf>(vector.data(), static_cast<Eigen::Index>(vector.size())));
  }
  return matcher;
}

}  // namespace vantage::planners::active_classification
