#include "planners/active_classification/observation_model.h"

#include "engine/error.h"
#include "engine/evaluator.h"
#include "planners/active_classification/view_sphere.h"

#include <nlohmann/json.hpp>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <numbers>

namespace vantage::planners::active_classification {
namespace {

constexpr double pi = std::numbers::pi;

// The index of a class in the model's tables (the object of interest first, then the distractors).
int shape_index(const ObjectSet& objects, TabletopShape shape) {
  const std::vector<TabletopShape> shapes = objects.all();
  return static_cast<int>(std::find(shapes.begin(), shapes.end(), shape) - shapes.begin());
}

// The observation a template stands for.
int template_observation(const Template& t, TabletopShape interest, const std::vector<Eigen::Vector3d>& nominal) {
  if (t.shape != interest) return observation_other;
  const double azimuth = std::atan2(nominal[t.viewpoint].y(), nominal[t.viewpoint].x());
  const long bin = std::lround(azimuth / (pi / 3));
  return static_cast<int>(((bin % yaw_hypotheses) + yaw_hypotheses) % yaw_hypotheses);
}

int cloud_observation(const ClassifierModel& model, const ObjectCloud& cloud) {
  if (static_cast<int>(cloud.points.size()) < model.options.min_points) return -1;
  const Eigen::Vector2d centre(model.camera.cx, model.camera.cy);
  const TemplateMatcher::Match match = model.matcher.match(
      fpfh_features(cloud, model.options.features), spatial_cells(cloud, model.matcher.cells(), centre));
  if (match.template_index < 0) return -1;
  return template_observation(model.matcher.templates()[match.template_index], model.options.objects.interest,
                              model.nominal_viewpoints);
}

// Renders of one class alone in the middle of the table from every nominal viewpoint, one evaluator per thread,
// each handed to `use(viewpoint, image)`.
void render_nominal(const TrainingOptions& options, TabletopShape shape, const Camera& camera,
                    const std::vector<Eigen::Vector3d>& nominal,
                    const std::function<void(int, const LabelImage&)>& use) {
  TabletopScene scene;
  scene.items.push_back({shape, {0, 0}, 0});
  const World world = tabletop_world(scene);
  BackendOptions backend;
  backend.threads = 1;
  tbb::enumerable_thread_specific<std::unique_ptr<Evaluator>> evaluators(
      [&] { return make_evaluator(options.backend, world, backend); });
  with_backend_threads(options.backend, [&] {
    tbb::parallel_for(0, static_cast<int>(nominal.size()), [&](int v) {
      use(v, evaluators.local()->render(camera, view_pose(nominal[v], options.radius)));
    });
  });
}

}  // namespace

void with_backend_threads(const std::string& backend, const std::function<void()>& work) {
  if (backend_renders_through_gl(backend)) {
    tbb::task_arena calling_thread_only(1);
    calling_thread_only.execute(work);
  } else {
    work();
  }
}

std::vector<std::string> observation_names() {
  std::vector<std::string> names;
  for (int k = 0; k < yaw_hypotheses; ++k) names.push_back("reads_" + std::to_string(60 * k));
  names.push_back("reads_other");
  return names;
}

Camera classification_camera() {
  Camera camera;
  camera.width = 320;
  camera.height = 240;
  camera.fx = camera.fy = 262.5;
  camera.cx = 159.5;
  camera.cy = 119.5;
  camera.near = 0.3;
  camera.far = 4.0;
  return camera;
}

Pose view_pose(const Eigen::Vector3d& direction, double radius) {
  return pose_looking_at(view_sphere_centre() + radius * direction, view_sphere_centre());
}

Measurement ClassifierModel::detect(const LabelImage& image, std::mt19937_64& rng,
                                    const DepthNoise* noise_override) const {
  const ObjectCloud cloud = object_cloud(image, camera, 1, noise_override ? *noise_override : options.noise, rng);
  const Eigen::Vector2d centre(camera.cx, camera.cy);
  return {cloud_observation(*this, cloud), occlusion_state(cloud, centre, options.occlusion_ratio)};
}

Eigen::VectorXd observation_likelihood(const ClassifierModel& model, const Eigen::Vector3d& direction, int hypothesis,
                                       int occlusion) {
  const int N = static_cast<int>(model.nominal_viewpoints.size()), Z = yaw_hypotheses + 1, O = occlusion_state_count;
  const auto smoothed = [&](TabletopShape shape, const Eigen::Vector3d& object_frame_direction) {
    const int v = nearest_direction(model.nominal_viewpoints, object_frame_direction);
    const std::size_t at =
        ((static_cast<std::size_t>(shape_index(model.options.objects, shape)) * N + v) * O + occlusion) * Z;
    Eigen::VectorXd row(Z);
    for (int z = 0; z < Z; ++z) row[z] = model.nominal_counts[at + z] + model.options.pseudo_count;
    return Eigen::VectorXd(row / row.sum());
  };
  if (hypothesis < yaw_hypotheses)
    return smoothed(model.options.objects.interest, turned_about_z(direction, -hypothesis_yaw(hypothesis)));
  constexpr int absent_yaws = 12;  // a distractor's yaw is unknown
  Eigen::VectorXd row = Eigen::VectorXd::Zero(Z);
  for (const TabletopShape d : model.options.objects.distractors)
    for (int k = 0; k < absent_yaws; ++k) row += smoothed(d, turned_about_z(direction, -2 * pi * k / absent_yaws));
  return row / row.sum();
}

ClassifierModel train_classifier(const TrainingOptions& options,
                                 const std::function<void(const TrainingProgress&)>& progress) {
  ClassifierModel model;
  model.options = options;
  model.camera = classification_camera();
  model.nominal_viewpoints = hemisphere_directions(options.nominal_viewpoints, options.nominal_min_elevation);
  const std::vector<TabletopShape> shapes = options.objects.all();
  const int S = static_cast<int>(shapes.size()), N = options.nominal_viewpoints, Z = yaw_hypotheses + 1,
            O = occlusion_state_count;
  std::atomic<int> done{0};
  std::mutex report;
  const auto tick = [&](const char* stage, int total) {
    const int now = ++done;
    if (progress && (now % 16 == 0 || now == total)) {
      const std::lock_guard lock(report);
      progress({stage, now, total});
    }
  };

  // The templates: exact renders of every class from every nominal viewpoint.
  std::vector<Template> templates;
  std::vector<Eigen::MatrixXf> template_features(static_cast<std::size_t>(S * N));
  std::vector<std::vector<int>> template_cells(static_cast<std::size_t>(S * N));
  const Eigen::Vector2d image_centre(model.camera.cx, model.camera.cy);
  for (int s = 0; s < S; ++s) {
    for (int v = 0; v < N; ++v) templates.push_back({shapes[s], v});
    render_nominal(options, shapes[s], model.camera, model.nominal_viewpoints, [&](int v, const LabelImage& image) {
      std::mt19937_64 unused(0);
      const ObjectCloud cloud = object_cloud(image, model.camera, 1, DepthNoise{0.0}, unused);
      template_features[s * N + v] = fpfh_features(cloud, options.features);
      template_cells[s * N + v] = spatial_cells(cloud, options.features.spatial_cells, image_centre);
      tick("templates", 2 * S * N);
    });
  }

  // The vocabulary tree, from an even subsample of all the templates' features.
  std::size_t total_features = 0;
  for (const auto& f : template_features) total_features += static_cast<std::size_t>(f.cols());
  const std::size_t stride = std::max<std::size_t>(1, total_features / options.tree_training_features);
  std::vector<Eigen::VectorXf> picked;
  std::size_t counter = 0;
  for (const auto& f : template_features)
    for (int k = 0; k < f.cols(); ++k)
      if (counter++ % stride == 0) picked.push_back(f.col(k));
  Eigen::MatrixXf sample(33, static_cast<Eigen::Index>(picked.size()));
  for (std::size_t k = 0; k < picked.size(); ++k) sample.col(static_cast<Eigen::Index>(k)) = picked[k];
  if (progress) progress({"tree", 0, 1});
  VocabularyTree tree(sample, options.tree_branching, options.tree_depth, options.seed);
  std::vector<Eigen::VectorXf> counts(template_features.size());
  tbb::parallel_for(std::size_t{0}, template_features.size(),
                    [&](std::size_t t) {
                      counts[t] = tree.node_counts(template_features[t], &template_cells[t],
                                                   options.features.spatial_cells);
                    });
  model.matcher = TemplateMatcher(std::move(tree), options.features.spatial_cells, templates, counts);
  if (progress) progress({"tree", 1, 1});

  // The nominal model: what the detector says about noisy renders, whole and cut (progress counts on from the
  // templates').
  model.nominal_counts.assign(static_cast<std::size_t>(S * N * O * Z), 0.0);
  const Eigen::Vector2d centre(model.camera.cx, model.camera.cy);
  for (int s = 0; s < S; ++s)
    render_nominal(options, shapes[s], model.camera, model.nominal_viewpoints, [&](int v, const LabelImage& image) {
      for (int r = 0; r < options.renders_per_viewpoint; ++r) {
        std::mt19937_64 rng(options.seed * 1000003u + static_cast<std::uint64_t>((s * N + v) * 1000 + r));
        const ObjectCloud cloud = object_cloud(image, model.camera, 1, options.noise, rng);
        // The cloud whole and cut on each side; each counts in the state the online check reads off it (a
        // pyramid's clean cloud, narrow above its middle, reads as cut at the top), so that training and use agree.
        for (int cut = 0; cut < O; ++cut) {
          const ObjectCloud measured = cut == occlusion_none ? cloud : cut_cloud(cloud, cut, centre);
          const int z = cloud_observation(model, measured);
          const int o = occlusion_state(measured, centre, options.occlusion_ratio);
          if (z >= 0) model.nominal_counts[((static_cast<std::size_t>(s) * N + v) * O + o) * Z + z] += 1;
        }
      }
      tick("histograms", 2 * S * N);
    });

  // The planning model, by the paper's lookup.
  ClassificationModel& planning = model.planning;
  planning.hypotheses = hypothesis_names();
  planning.observations = observation_names();
  planning.occlusion_states = occlusion_names();
  planning.viewpoints = hemisphere_directions(options.planning_viewpoints, options.planning_min_elevation);
  planning.radius = options.radius;
  planning.measurement_cost = options.measurement_cost;
  planning.wrong_decision_cost = options.wrong_decision_cost;
  const int X = planning.viewpoint_count(), M = planning.hypothesis_count();
  planning.likelihood.assign(static_cast<std::size_t>(O * X * M * Z), 0.0);
  for (int o = 0; o < O; ++o)
    for (int x = 0; x < X; ++x)
      for (int m = 0; m < M; ++m) {
        const Eigen::VectorXd row = observation_likelihood(model, planning.viewpoints[x], m, o);
        for (int z = 0; z < Z; ++z)
          planning.likelihood[((static_cast<std::size_t>(o) * X + x) * M + m) * Z + z] = row[z];
      }
  planning.check();
  return model;
}

nlohmann::json to_json(const ClassifierModel& model) {
  const TrainingOptions& o = model.options;
  nlohmann::json nominal = nlohmann::json::array();
  for (const Eigen::Vector3d& v : model.nominal_viewpoints) nominal.push_back({v.x(), v.y(), v.z()});
  return {{"format", "vantage classify model 1"},
          {"options",
           {{"objects", [&] {
              std::vector<std::string> names;
              for (const TabletopShape shape : o.objects.all()) names.push_back(to_string(shape));
              return names;
            }()},
            {"nominal_viewpoints", o.nominal_viewpoints},
            {"nominal_min_elevation_deg", o.nominal_min_elevation * 180 / pi},
            {"planning_viewpoints", o.planning_viewpoints},
            {"planning_min_elevation_deg", o.planning_min_elevation * 180 / pi},
            {"renders_per_viewpoint", o.renders_per_viewpoint},
            {"radius_m", o.radius},
            {"depth_noise_scale", o.noise.scale},
            {"normal_radius_m", o.features.normal_radius},
            {"feature_radius_m", o.features.feature_radius},
            {"max_neighbours", o.features.max_neighbours},
            {"spatial_cells", o.features.spatial_cells},
            {"tree_branching", o.tree_branching},
            {"tree_depth", o.tree_depth},
            {"tree_training_features", o.tree_training_features},
            {"min_points", o.min_points},
            {"occlusion_ratio", o.occlusion_ratio},
            {"pseudo_count", o.pseudo_count},
            {"seed", o.seed},
            {"backend", o.backend}}},
          {"matcher", model.matcher.to_json()},
          {"nominal_viewpoints", nominal},
          {"nominal_counts", model.nominal_counts},
          {"planning", to_json(model.planning)}};
}

ClassifierModel classifier_from_json(const nlohmann::json& json, const std::string& source) {
  const auto format = json.is_object() && json.contains("format") ? json.at("format") : nlohmann::json();
  if (!format.is_string() || format.get<std::string>() != "vantage classify model 1")
    throw InputError(source, 0, "format", format.is_null() ? "(missing)" : format.dump(),
                     "\"vantage classify model 1\" (a model written by `vantage classify train`)");
  ClassifierModel model;
  try {
    const auto& o = json.at("options");
    TrainingOptions& t = model.options;
    const auto objects = o.at("objects").get<std::vector<std::string>>();
    if (objects.size() < 2) throw InputError(source, 0, "options.objects", o.at("objects").dump(), "an object and a distractor");
    t.objects.interest = shape_from_string(objects[0]);
    t.objects.distractors.clear();
    for (std::size_t i = 1; i < objects.size(); ++i) t.objects.distractors.push_back(shape_from_string(objects[i]));
    t.nominal_viewpoints = o.at("nominal_viewpoints").get<int>();
    t.nominal_min_elevation = o.at("nominal_min_elevation_deg").get<double>() * pi / 180;
    t.planning_viewpoints = o.at("planning_viewpoints").get<int>();
    t.planning_min_elevation = o.at("planning_min_elevation_deg").get<double>() * pi / 180;
    t.renders_per_viewpoint = o.at("renders_per_viewpoint").get<int>();
    t.radius = o.at("radius_m").get<double>();
    t.noise.scale = o.at("depth_noise_scale").get<double>();
    t.features.normal_radius = o.at("normal_radius_m").get<double>();
    t.features.feature_radius = o.at("feature_radius_m").get<double>();
    t.features.max_neighbours = o.at("max_neighbours").get<int>();
    t.features.spatial_cells = o.at("spatial_cells").get<int>();
    t.tree_branching = o.at("tree_branching").get<int>();
    t.tree_depth = o.at("tree_depth").get<int>();
    t.tree_training_features = o.at("tree_training_features").get<int>();
    t.min_points = o.at("min_points").get<int>();
    t.occlusion_ratio = o.at("occlusion_ratio").get<double>();
    t.pseudo_count = o.at("pseudo_count").get<double>();
    t.seed = o.at("seed").get<std::uint64_t>();
    t.backend = o.at("backend").get<std::string>();
    model.camera = classification_camera();
    model.matcher = TemplateMatcher::from_json(json.at("matcher"));
    for (const auto& v : json.at("nominal_viewpoints")) {
      const auto xyz = v.get<std::vector<double>>();
      if (xyz.size() != 3) throw InputError(source, 0, "nominal_viewpoints", v.dump(), "three numbers each");
      model.nominal_viewpoints.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
    model.nominal_counts = json.at("nominal_counts").get<std::vector<double>>();
  } catch (const nlohmann::json::exception& error) {
    throw InputError(source, 0, "model", error.what(), "a model as `vantage classify train` writes it");
  } catch (const std::invalid_argument& error) {
    throw InputError(source, 0, "matcher", error.what(), "a detector as `vantage classify train` writes it");
  }
  const std::size_t expected_counts = model.options.objects.all().size() * model.nominal_viewpoints.size() *
                                      occlusion_state_count * (yaw_hypotheses + 1);
  if (model.nominal_counts.size() != expected_counts)
    throw InputError(source, 0, "nominal_counts", std::to_string(model.nominal_counts.size()) + " entries",
                     std::to_string(expected_counts) + " (classes × nominal viewpoints × occlusion states × outputs)");
  for (const Template& t : model.matcher.templates())
    if (t.viewpoint < 0 || t.viewpoint >= static_cast<int>(model.nominal_viewpoints.size()))
      throw InputError(source, 0, "matcher.templates.viewpoint", std::to_string(t.viewpoint),
                       "one of the nominal viewpoints");
  if (!json.contains("planning")) throw InputError(source, 0, "planning", "(missing)", "the planning model");
  model.planning = model_from_json(json.at("planning"), source);
  // The detector's outputs index the planning model: its names must be the ones the detector gives.
  const auto require = [&](const std::vector<std::string>& names, const std::vector<std::string>& expected,
                           const char* field) {
    if (names != expected) {
      std::string list;
      for (const auto& name : names) list += (list.empty() ? "" : ",") + name;
      throw InputError(source, 0, field, list, "the names `vantage classify train` writes");
    }
  };
  require(model.planning.hypotheses, hypothesis_names(), "planning.hypotheses");
  require(model.planning.observations, observation_names(), "planning.observations");
  require(model.planning.occlusion_states, occlusion_names(), "planning.occlusion_states");
  return model;
}

}  // namespace vantage::planners::active_classification
