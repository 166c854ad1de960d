// Paper 004's active classification, the perception half: tabletop scenes, the depth noise, the object's cloud
// against the geometry of what was rendered, occlusion states, the vocabulary tree on data of known clusters, the
// template matcher, the observation model's lookup, and the `vantage classify` commands end to end with their
// errors for bad input.
#include "engine/camera.h"
#include "engine/evaluator.h"
#include "planners/active_classification/classification_run.h"
#include "planners/active_classification/depth_detector.h"
#include "planners/active_classification/observation_model.h"
#include "planners/active_classification/tabletop_scenes.h"
#include "planners/active_classification/view_sphere.h"
#include "tests/backend_test_support.h"
#include "tests/test_folder.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

namespace vantage::planners::active_classification {
namespace {

constexpr double pi = std::numbers::pi;

TEST(TabletopScenes, PutTheHypothesisInTheMiddleAndKeepTheClutterApart) {
  for (int hypothesis = 0; hypothesis <= absent_hypothesis; ++hypothesis)
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const TabletopScene scene = generate_tabletop_scene(hypothesis, seed);
      ASSERT_GE(scene.items.size(), 3u);
      ASSERT_LE(scene.items.size(), 5u);
      const TabletopItem& middle = scene.items.front();
      EXPECT_EQ(middle.position.norm(), 0.0);
      if (hypothesis < yaw_hypotheses) {
        EXPECT_EQ(middle.shape, TabletopShape::mug);
        EXPECT_NEAR(middle.yaw, hypothesis * pi / 3, 1e-12);
      } else {
        EXPECT_NE(middle.shape, TabletopShape::mug);
      }
      for (std::size_t i = 1; i < scene.items.size(); ++i) {
        EXPECT_NE(scene.items[i].shape, TabletopShape::mug) << "the clutter holds no object of interest";
        EXPECT_GE(scene.items[i].position.norm(), 0.12 - 1e-12);
        EXPECT_LE(scene.items[i].position.norm(), 0.30 + 1e-12);
        for (std::size_t j = 0; j < i; ++j) EXPECT_GT((scene.items[i].position - scene.items[j].position).norm(), 0.07);
      }
      // The same seed gives the same scene.
      EXPECT_EQ(tabletop_yaml(scene), tabletop_yaml(generate_tabletop_scene(hypothesis, seed)));
    }
}

// A box of known size alone in the middle, seen from 45° elevation: every exact point lies on the box's surface
// (within a voxel: the world is 5 mm voxels), and the noise has the spread the model gives.
TEST(DepthDetector, TheObjectCloudLiesOnTheRenderedObjectAndItsNoiseHasTheModelledSpread) {
  TabletopScene scene;
  scene.items.push_back({TabletopShape::box, {0, 0}, 0});
  const World world = tabletop_world(scene);
  const auto evaluator = make_evaluator("reference", world);
  const Camera camera = classification_camera();
  const Eigen::Vector3d direction = Eigen::Vector3d(1, 0.3, 1).normalized();
  const Pose pose = view_pose(direction, 1.0);
  const LabelImage image = evaluator->render(camera, pose);
  std::mt19937_64 rng(3);
  const ObjectCloud exact = object_cloud(image, camera, 1, DepthNoise{0.0}, rng);
  ASSERT_GT(exact.points.size(), 500u);  // a 6 × 8 × 11 cm box at 1 m, 262.5 px focal length: about 1500 px
  const double slack = 0.0026;           // half a voxel and a little
  for (const Eigen::Vector3d& p : exact.points) {
    const Eigen::Vector3d w = pose * p;
    const Eigen::Vector3d local(w.x(), w.y(), w.z() - table_top_height);
    EXPECT_LE(std::abs(local.x()), 0.03 + slack);
    EXPECT_LE(std::abs(local.y()), 0.04 + slack);
    EXPECT_GE(local.z(), -slack);
    EXPECT_LE(local.z(), 0.11 + slack);
    // On the surface: next to one of the faces the camera sees (+x, +y, top).
    const double to_face = std::min({std::abs(local.x() - 0.03), std::abs(local.y() - 0.04), std::abs(local.z() - 0.11)});
    EXPECT_LE(to_face, slack);
  }
  rng.seed(4);
  const DepthNoise noise{1.0};
  const ObjectCloud noisy = object_cloud(image, camera, 1, noise, rng);
  ASSERT_EQ(noisy.points.size(), exact.points.size());
  double sum_squares = 0;
  for (std::size_t k = 0; k < exact.points.size(); ++k) {
    const double residual = noisy.points[k].norm() - exact.points[k].norm();
    sum_squares += std::pow(residual / noise.sigma(exact.points[k].z()), 2);
    EXPECT_NEAR((noisy.points[k].normalized() - exact.points[k].normalized()).norm(), 0.0, 1e-12) << "along the ray";
  }
  EXPECT_NEAR(std::sqrt(sum_squares / exact.points.size()), 1.0, 0.1);
  // σ(z) = 1.2 mm + 1.9 mm/m² · (z − 0.4)², Nguyen et al.'s Kinect fit.
  EXPECT_NEAR(noise.sigma(0.4), 0.0012, 1e-15);
  EXPECT_NEAR(noise.sigma(1.4), 0.0031, 1e-15);
}

TEST(DepthDetector, CutsAndRecognisesOcclusionStatesAboutTheCentre) {
  ObjectCloud square;
  for (int i = -10; i <= 10; ++i)
    for (int j = -10; j <= 10; ++j) {
      square.points.emplace_back(i * 0.001, j * 0.001, 1.0);
      square.pixels.emplace_back(100 + i, 80 + j);
    }
  const Eigen::Vector2d centre(100, 80);
  EXPECT_EQ(occlusion_state(square, centre), occlusion_none);
  for (int side = occlusion_left; side < occlusion_state_count; ++side) {
    const ObjectCloud cut = cut_cloud(square, side, centre);
    EXPECT_EQ(cut.points.size(), 21u * 11u) << "a cut removes the 10 columns or rows beyond the centre";
    EXPECT_EQ(occlusion_state(cut, centre), side) << occlusion_names()[side];
  }
  // A side with 40 % of the opposite side's points is not cut at the default ratio 0.3.
  ObjectCloud lopsided;
  for (int i = -5; i <= 5; ++i)
    for (int j = 0; j < (i < 0 ? 4 : 10); ++j) lopsided.pixels.emplace_back(100 + i, 80 + j - 5), lopsided.points.emplace_back(0, 0, 1);
  EXPECT_EQ(occlusion_state(lopsided, centre), occlusion_none);
}

// Eight tight clusters far apart in the 33-d feature space: the first level of the tree must give each its node.
TEST(DepthDetector, TheVocabularyTreeSeparatesWellSeparatedClustersAtItsFirstLevel) {
  std::mt19937_64 rng(1);
  std::normal_distribution<float> spread(0.0f, 0.5f);
  Eigen::MatrixXf features(33, 8 * 50);
  for (int c = 0; c < 8; ++c)
    for (int k = 0; k < 50; ++k)
      for (int d = 0; d < 33; ++d) features(d, c * 50 + k) = (d == c * 4 ? 100.0f : 0.0f) + spread(rng);
  const VocabularyTree tree(features, 8, 2, 7);
  std::vector<int> node_of_cluster(8, -1);
  for (int c = 0; c < 8; ++c)
    for (int k = 0; k < 50; ++k) {
      const std::vector<int> path = tree.path(features.col(c * 50 + k));
      ASSERT_EQ(path.size(), 2u);
      if (k == 0) node_of_cluster[c] = path[0];
      EXPECT_EQ(path[0], node_of_cluster[c]) << "cluster " << c;
    }
  std::sort(node_of_cluster.begin(), node_of_cluster.end());
  EXPECT_EQ(std::adjacent_find(node_of_cluster.begin(), node_of_cluster.end()), node_of_cluster.end());
  // Weights: a node every template passes teaches nothing (ln 1 = 0); a template's own features find it.
  std::vector<Template> templates;
  std::vector<Eigen::VectorXf> counts;
  for (int c = 0; c < 8; ++c) {
    templates.push_back({TabletopShape::box, c});
    counts.push_back(tree.node_counts(features.middleCols(c * 50, 50)));
  }
  const TemplateMatcher matcher(tree, 1, templates, counts);
  const std::vector<int> one_cell(50, 0);
  for (int c = 0; c < 8; ++c) {
    const auto match = matcher.match(features.middleCols(c * 50, 50), one_cell);
    EXPECT_EQ(match.template_index, c);
    EXPECT_NEAR(match.score, 0.0, 1e-5);
  }
  const TemplateMatcher again = TemplateMatcher::from_json(matcher.to_json());
  EXPECT_EQ(again.match(features.middleCols(3 * 50, 10), one_cell).template_index, 3);
  // With two cells the same words on the other side make another template: a template of cluster 0's words on
  // the left and cluster 1's on the right is told from its mirror image.
  Eigen::MatrixXf pair(33, 100);
  pair << features.middleCols(0, 50), features.middleCols(50, 50);
  std::vector<int> left_right(100, 0), right_left(100, 1);
  for (int k = 50; k < 100; ++k) left_right[k] = 1, right_left[k] = 0;
  const TemplateMatcher sided(tree, 2, {{TabletopShape::mug, 0}, {TabletopShape::mug, 1}},
                              {tree.node_counts(pair, &left_right, 2), tree.node_counts(pair, &right_left, 2)});
  EXPECT_EQ(sided.match(pair, left_right).template_index, 0);
  EXPECT_EQ(sided.match(pair, right_left).template_index, 1);
}

TEST(DepthDetector, FpfhDescribesAPlaneAndASphereDifferently) {
  ObjectCloud plane, sphere;
  for (int i = -15; i <= 15; ++i)
    for (int j = -15; j <= 15; ++j) {
      plane.points.emplace_back(i * 0.003, j * 0.003, 1.0);
      const double a = i * 0.1, b = j * 0.1;
      sphere.points.emplace_back(0.05 * std::sin(a) * std::cos(b), 0.05 * std::sin(b), 1.0 - 0.05 * std::cos(a) * std::cos(b));
    }
  const Eigen::MatrixXf p = fpfh_features(plane), s = fpfh_features(sphere);
  ASSERT_EQ(p.rows(), 33);
  ASSERT_EQ(p.cols(), static_cast<Eigen::Index>(plane.points.size()));
  const Eigen::VectorXf mean_p = p.rowwise().mean(), mean_s = s.rowwise().mean();
  // Within a shape the middle points agree; across shapes they differ by more.
  const Eigen::Index middle = 15 * 31 + 15;
  EXPECT_LT((p.col(middle) - mean_p).norm(), (mean_p - mean_s).norm());
  EXPECT_GT((mean_p - mean_s).norm(), 10.0f);
}

// A small model (few viewpoints, one render each) keeps the test short; the properties hold at any size.
const ClassifierModel& small_model() {
  static const ClassifierModel model = [] {
    TrainingOptions options;
    options.nominal_viewpoints = 32;
    options.planning_viewpoints = 8;
    options.renders_per_viewpoint = 2;
    return train_classifier(options);
  }();
  return model;
}

TEST(ObservationModel, TheLookupTurnsWithTheHypothesisAndRowsAreDistributions) {
  const ClassifierModel& model = small_model();
  const Eigen::Vector3d x = Eigen::Vector3d(0.6, 0.2, 0.5).normalized();
  // The mug at yaw 60°·k seen from x turned by 60°·k is the mug at yaw 0 seen from x.
  for (int k = 1; k < yaw_hypotheses; ++k)
    for (int o = 0; o < occlusion_state_count; ++o)
      EXPECT_NEAR((observation_likelihood(model, turned_about_z(x, k * pi / 3), k, o) -
                   observation_likelihood(model, x, 0, o))
                      .norm(),
                  0.0, 1e-12);
  // "absent" does not depend on where the sensor stands around the table (it averages over yaws 30° apart).
  EXPECT_NEAR((observation_likelihood(model, turned_about_z(x, pi / 6), absent_hypothesis, 0) -
               observation_likelihood(model, x, absent_hypothesis, 0))
                  .norm(),
              0.0, 1e-12);
  EXPECT_NO_THROW(model.planning.check());
  EXPECT_EQ(model.planning.hypothesis_count(), 7);
  EXPECT_EQ(model.planning.occlusion_count(), 5);
  // Every class and nominal viewpoint holds one detection per render and cut (5 clouds a render, 2 renders) at
  // most, spread over the occlusion states; a cloud too small to detect counts nowhere, but most are not.
  double total = 0;
  for (std::size_t at = 0; at < model.nominal_counts.size(); at += 7 * 5) {
    double sum = 0;
    for (int k = 0; k < 7 * 5; ++k) sum += model.nominal_counts[at + k];
    EXPECT_LE(sum, 10.0);
    total += sum;
  }
  EXPECT_GE(total, 0.7 * 10.0 * static_cast<double>(model.nominal_counts.size() / 35));
  const ClassifierModel read = classifier_from_json(to_json(model), "model.json");
  EXPECT_EQ(read.planning.digest(), model.planning.digest());
}

// The scene's yaw and the hypotheses' agree: the mug of hypothesis k has its handle (its voxels beyond the body's
// 4.5 cm radius) towards azimuth 60°·k, which is what the lookup's turn by −60°·k assumes.
TEST(TabletopScenes, TheMugsHandlePointsAlongTheHypothesisYaw) {
  for (int k = 0; k < yaw_hypotheses; ++k) {
    TabletopScene scene = generate_tabletop_scene(k, 3);
    scene.items.resize(1);
    const World world = tabletop_world(scene);
    Eigen::Vector2d handle = Eigen::Vector2d::Zero();
    int voxels = 0;
    for (double x = -0.09; x <= 0.09; x += world.resolution())
      for (double y = -0.09; y <= 0.09; y += world.resolution())
        for (double z = table_top_height + 0.01; z < table_top_height + 0.1; z += world.resolution()) {
          const auto voxel = world.voxel_at({x, y, z});
          if (!voxel || world.at(*voxel) != Cell::landmark(1) || std::hypot(x, y) < 0.055) continue;
          handle += Eigen::Vector2d(x, y);
          ++voxels;
        }
    ASSERT_GT(voxels, 5) << "yaw " << 60 * k;
    const double azimuth = std::atan2(handle.y(), handle.x());
    EXPECT_NEAR(std::remainder(azimuth - hypothesis_yaw(k), 2 * pi), 0.0, 0.1) << "yaw " << 60 * k;
  }
}

// A distractor alone, exactly rendered from a template viewpoint, is detected as a distractor ("reads_other");
// the mug seen from its handle side is read at that side's yaw bin.
TEST(ObservationModel, TheDetectorFindsItsOwnTemplates) {
  const ClassifierModel& model = small_model();
  for (const TabletopShape shape : {TabletopShape::mug, TabletopShape::box, TabletopShape::pyramid}) {
    TabletopScene scene;
    scene.items.push_back({shape, {0, 0}, 0});
    const World world = tabletop_world(scene);
    const auto evaluator = make_evaluator("embree", world);
    for (const int v : {2, 9, 17}) {
      const LabelImage image = evaluator->render(model.camera, view_pose(model.nominal_viewpoints[v], 1.0));
      std::mt19937_64 rng(1);
      const DepthNoise exact{0.0};
      const Measurement measured = model.detect(image, rng, &exact);
      if (shape != TabletopShape::mug) {
        EXPECT_EQ(measured.observation, observation_other) << to_string(shape) << " from " << v;
      } else {
        const Eigen::Vector3d& d = model.nominal_viewpoints[v];
        const int bin = static_cast<int>(((std::lround(std::atan2(d.y(), d.x()) / (pi / 3)) % 6) + 6) % 6);
        EXPECT_EQ(measured.observation, bin) << "mug from " << v;
      }
    }
  }
}

void expect_one_line_error(const CliRun& run, const std::string& needle) {
  EXPECT_EQ(run.status, 2) << run.err;
  ASSERT_EQ(run.err_lines().size(), 1u) << run.err;
  EXPECT_EQ(run.err.rfind("vantage: error: ", 0), 0u) << run.err;
  EXPECT_NE(run.err.find(needle), std::string::npos) << needle << " in " << run.err;
}

// train → solve → run on a small model, the outputs checked against each other and against the rules of the costs;
// then every kind of bad input, each one line and exit 2 with no output written.
TEST(ClassifyCli, TrainsSolvesAndRunsThenRefusesBadInputWithOneLineAndExit2) {
  TestFolder folder;
  const std::vector<std::string> small = {"--renders", "1", "--nominal-viewpoints", "24", "--planning-viewpoints", "6",
                                          "--validation-scenes", "7"};
  std::vector<std::string> train = {"classify", "train", "--out", folder.file("model")};
  train.insert(train.end(), small.begin(), small.end());
  const CliRun trained = folder.run(train);
  ASSERT_EQ(trained.status, 0) << trained.err;
  for (const char* file : {"model.json", "confusion.png", "accuracy_vs_noise.png"})
    EXPECT_TRUE(std::filesystem::exists(folder / "model" / file)) << file;
  const CliRun solved = folder.run({"classify", "solve", "--model", folder.file("model"), "--out",
                                    folder.file("policy.json"), "--beliefs", "40", "--pomdpx", folder.file("m.pomdpx")});
  ASSERT_EQ(solved.status, 0) << solved.err;
  EXPECT_NE(read_text(folder / "m.pomdpx").find("</pomdpx>"), std::string::npos);
  const CliRun ran = folder.run({"classify", "run", "--model", folder.file("model"), "--policy", folder.file("policy.json"),
                                 "--scenes", "7", "--starts", "1", "--out", folder.file("run")});
  ASSERT_EQ(ran.status, 0) << ran.err;
  std::ifstream csv(folder / "run" / "episodes.csv");
  std::string line;
  std::getline(csv, line);
  int episodes = 0;
  const double K = nlohmann::json::parse(read_text(folder / "model" / "model.json"))["planning"]["wrong_decision_cost"];
  while (std::getline(csv, line)) {
    ++episodes;
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) f.push_back(field);
    ASSERT_GE(f.size(), 12u) << line;
    EXPECT_EQ(f[7] == "1", f[2] == f[6]) << "correct means the decision is the truth: " << line;
    // total = Σ g + K·[wrong]; Σ g = movement + g0 per measurement (g0 = 1).
    EXPECT_NEAR(std::stod(f[11]), std::stod(f[10]) + (f[7] == "1" ? 0 : K), 1e-3) << line;
    EXPECT_NEAR(std::stod(f[10]), std::stod(f[9]) + std::stoi(f[8]), 1e-3) << line;
    if (f[5] == "static") {
      EXPECT_EQ(f[8], "1");
    }
  }
  EXPECT_EQ(episodes, 7 * 4);
  for (const char* file : {"summary.csv", "run.json", "confusion_nvp.png", "confusion_static.png", "belief_episode.png"})
    EXPECT_TRUE(std::filesystem::exists(folder / "run" / file)) << file;

  // Bad input.
  std::vector<std::string> bad_k = {"classify", "train", "--out", folder.file("bad"), "--wrong-decision-cost", "0"};
  expect_one_line_error(folder.run(bad_k), "wrong-decision-cost");
  expect_one_line_error(folder.run({"classify", "train", "--out", folder.file("bad"), "--objects", "mug,teapot"}),
                        "teapot");
  EXPECT_FALSE(std::filesystem::exists(folder / "bad" / "model.json"));
  expect_one_line_error(folder.run({"classify", "solve", "--model", folder.file("nothing"), "--out", folder.file("p2.json")}),
                        "nothing");
  expect_one_line_error(folder.run({"classify", "run", "--model", folder.file("model"), "--policy",
                                    folder.file("policy.json"), "--strategy", "nvp,greedy", "--out", folder.file("bad")}),
                        "greedy");
  expect_one_line_error(folder.run({"classify", "run", "--model", folder.file("model"), "--policy",
                                    folder.file("policy.json"), "--strategy", "nvp,random,random", "--out",
                                    folder.file("bad")}),
                        "each strategy once");
  expect_one_line_error(folder.run({"classify", "run", "--model", folder.file("model"), "--policy",
                                    folder.file("policy.json"), "--backend", "vulkan", "--out", folder.file("bad")}),
                        "vulkan");
  EXPECT_FALSE(std::filesystem::exists(folder / "bad"));
  // A policy solved for other hypotheses, and one solved for another model (another K).
  nlohmann::json policy = nlohmann::json::parse(read_text(folder / "policy.json"));
  policy["hypotheses"][0] = "yaw_5";
  folder.write("renamed.json", policy.dump());
  expect_one_line_error(folder.run({"classify", "run", "--model", folder.file("model"), "--policy",
                                    folder.file("renamed.json"), "--out", folder.file("bad")}),
                        "hypotheses");
  nlohmann::json broken = nlohmann::json::parse(read_text(folder / "model" / "model.json"));
  broken["format"] = 3;
  std::filesystem::create_directories(folder / "broken");
  folder.write("broken/model.json", broken.dump());
  expect_one_line_error(folder.run({"classify", "solve", "--model", folder.file("broken"), "--out", folder.file("p3.json")}),
                        "format");
  nlohmann::json other = nlohmann::json::parse(read_text(folder / "model" / "model.json"));
  other["planning"]["wrong_decision_cost"] = 50;
  std::filesystem::create_directories(folder / "other");
  folder.write("other/model.json", other.dump());
  expect_one_line_error(folder.run({"classify", "run", "--model", folder.file("other"), "--policy",
                                    folder.file("policy.json"), "--out", folder.file("bad")}),
                        "another model");
  EXPECT_FALSE(std::filesystem::exists(folder / "bad" / "episodes.csv"));
}

// The GL backend renders on the calling thread only (observation_model.h: with_backend_threads): trained, solved and
// run on it, the command ends cleanly (before, contexts made on pool threads broke the process's exit: status 134).
TEST(ClassifyCli, TrainsAndRunsOnTheGlBackendAndExitsCleanly) {
  const World probe(Eigen::Vector3d::Zero(), 0.1, Eigen::Vector3i(4, 4, 4));
  std::string why;
  if (!evaluator_or_null("egl", probe, {}, why)) VANTAGE_SKIP_UNAVAILABLE() << why;
  TestFolder folder;
  const CliRun trained = folder.run({"classify", "train", "--out", folder.file("model"), "--backend", "egl", "--renders",
                                     "1", "--nominal-viewpoints", "16", "--planning-viewpoints", "6",
                                     "--validation-scenes", "7"});
  ASSERT_EQ(trained.status, 0) << trained.err;
  const CliRun ran = folder.run({"classify", "run", "--model", folder.file("model"), "--strategy", "random,static",
                                 "--scenes", "7", "--starts", "1", "--backend", "egl", "--out", folder.file("run")});
  ASSERT_EQ(ran.status, 0) << ran.err;
  EXPECT_TRUE(std::filesystem::exists(folder / "run" / "episodes.csv"));
}

}  // namespace
}  // namespace vantage::planners::active_classification
