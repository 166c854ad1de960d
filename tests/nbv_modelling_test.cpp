// Paper 001's modelling loop end to end on a small object, the baselines' geometry, and `vantage model`'s bad
// input contract (exit 2, one line naming the field, no output files).
#include "engine/scene.h"
#include "planners/nbv_modelling/simulated_modelling.h"
#include "robots/robot_description.h"
#include "tests/backend_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace vantage::planners::nbv_modelling {
namespace {

namespace fs = std::filesystem;

// Every view's record, as the episode hands them over.
std::vector<ModellingView> views_of(SimulatedModelling& simulation, EpisodeResult* result = nullptr) {
  std::vector<ModellingView> views;
  const EpisodeResult r = simulation.run(
      [&](const EpisodeStep&, const robots::StereoFrame&) { views.push_back(simulation.planner().record()); });
  if (result) *result = r;
  return views;
}

class NbvModelling : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vantage_nbv_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                                        "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A 0.24 × 0.24 × 0.40 m block with a 0.08 m notch cut into its top, on the floor of a 2.4 × 2.4 × 1.6 m room
    // at 4 cm (faces on multiples of 4 cm).
    scene_ = (dir_ / "block.yaml").string();
    std::ofstream(scene_) << "resolution: 0.04\nbounds: {min: [-1.2, -1.2, 0], max: [1.2, 1.2, 1.6]}\ndefault: free\n"
                             "objects:\n"
                             "  - {name: floor, box: {size: [2.4, 2.4, 0.04]}, pose: {position: [0, 0, 0.02]}, label: occupied}\n"
                             "  - {name: block, box: {size: [0.24, 0.24, 0.40]}, pose: {position: [0, 0, 0.24]}, label: occupied}\n"
                             "  - {name: notch, box: {size: [0.08, 0.24, 0.08]}, pose: {position: [0, 0, 0.40]}, label: free}\n";
    parameters_.grid = Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -0.2, 0.04), Eigen::Vector3d(0.2, 0.2, 0.56));
    parameters_.start_position = {1.0, 0.0, 1.2};
    parameters_.newuoa.start_offsets = {{0, 0.4, 0}, {0, -0.4, 0}, {0, 0, -0.2}};
    parameters_.newuoa.max_evaluations = 150;
    parameters_.objective.d_min = 0.7;
    parameters_.rating_width = 48;
    parameters_.rating_height = 36;
    parameters_.landscape_cells = 4;
    parameters_.max_views = 20;
    parameters_.circle_rings = {{1.0, 1.2, 0.3}};
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  std::string scene_;
  ModellingParameters parameters_;
  robots::RobotDescription robot_ = robots::load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/hrp2.yaml");
};

TEST_F(NbvModelling, NewuoaModelsASmallBlock) {
  const World truth = load_scene(scene_);
  parameters_.seed = 2;
  SimulatedModelling simulation(truth, robot_, parameters_, backend_factory("embree"));
  ObjectModelling& modelling = simulation.planner();
  // Before any view the unknown surface is the grid box's boundary minus its floor face: 10 × 10 × 13 voxels,
  // of which the 8 × 8 × 12 not on a wall or the top face are enclosed.
  EXPECT_EQ(modelling.initial_unknown_surface(), 10 * 10 * 13 - 8 * 8 * 12);
  EpisodeResult result;
  const auto views = views_of(simulation, &result);
  ASSERT_FALSE(views.empty());
  EXPECT_TRUE(modelling.modelled()) << to_string(result.end);
  EXPECT_EQ(result.end, EpisodeEnd::done);
  // The stop counts the unknown surface a feasible view could still see, a part of the whole unknown surface.
  EXPECT_LE(modelling.outcome().at("visible_unknown_surface").get<double>(),
            parameters_.stop_fraction * double(modelling.initial_unknown_surface()));
  EXPECT_LT(views.size(), 20u);
  EXPECT_EQ(modelling.first_landscape().size(), 16u);
  for (std::size_t i = 1; i < views.size(); ++i) {
    EXPECT_GT(views[i].evaluations, 1);  // each later view comes out of an optimisation
    EXPECT_LE(views[i].widest_batch, views[i].starts);
    EXPECT_TRUE(check_feasibility(robot_, parameters_.feasibility, parameters_.grid, simulation.map().world(),
                                  pose_from_vector(views[i].vector)).feasible());
  }
  // Checked against the truth, not the belief's own count: the block's exposed voxels (a free 6-neighbour in
  // the truth; the layer on the floor left out) are mostly known, and none was carved free.
  int exposed = 0, unknown = 0, freed = 0;
  for (int z = 2; z < truth.dims().z(); ++z)
    for (int y = 0; y < truth.dims().y(); ++y)
      for (int x = 0; x < truth.dims().x(); ++x) {
        const Eigen::Vector3i v{x, y, z};
        if (!truth.at(v).is_solid()) continue;
        bool open = false;
        for (int a = 0; a < 3; ++a)
          for (int s : {-1, 1}) {
            Eigen::Vector3i n = v;
            n[a] += s;
            open = open || (truth.contains(n) && truth.at(n).is_free());
          }
        if (!open) continue;
        ++exposed;
        unknown += simulation.map().world().at(v).label == Label::unknown;
        freed += simulation.map().world().at(v).is_free();
      }
  // 6 × 6 × 10 voxels less the 2 × 6 × 2 notch. Above the bottom layer: layers 2–8 expose their 20-voxel ring
  // (140), layer 8 also the 8 voxels under the notch not on the ring, and in layers 9–10 every voxel of the two
  // 2 × 6 slabs either side of the notch is exposed (48): 196.
  EXPECT_EQ(exposed, 196);
  // The stop rule bounds the belief's visible unknown surface (1 % of the grid box's), not the truth's, so the
  // check against the truth is looser: at least 90 % of the object's surface is held as solid. (With log-odds a
  // surface voxel that noisy rays pass through can be freed, which the hard rule never did.)
  EXPECT_GE(exposed - unknown - freed, exposed * 9 / 10) << unknown << " unknown, " << freed << " freed";
  // The episode's scorer counts the same surface from the grid box's lowest layer on (z = 1, the block's bottom
  // layer, whose 20-voxel ring is exposed too): 216; it observed at least what the loop above found known and
  // not carved free.
  EXPECT_EQ(result.truth.at("true_surface_voxels").get<int>(), 216) << result.truth.dump();
  EXPECT_GE(result.truth.at("observed_true_surface").get<double>(), double(exposed - unknown - freed) / 216);
}

TEST_F(NbvModelling, CircleBaselineTakesEveryRingViewOnceLookingAtTheRingsAimPoint) {
  // Two rings at 90° steps (4 views each): ring 0 at radius 1.0, camera 1.2 m, looking at z = 1.5 on the grid's
  // axis; ring 1 at radius 0.9, camera 1.1 m, looking at z = 1.5, turned by 45°. Both look up, over the block
  // (the lowest ray of the 25° high field of view still rises), so that after the start nothing more of it is
  // seen and the run goes on (no stop on an unchanged map) until the rings are used up. The start (1.0, 0, 1.2)
  // is at ring 0's first view, so the baseline takes the other 7 and then has none left.
  const World truth = load_scene(scene_);
  parameters_.circle_rings = {{1.0, 1.2, 1.5}, {0.9, 1.1, 1.5}};
  parameters_.circle_step = std::numbers::pi / 2;
  parameters_.stop_min_change = 0;
  parameters_.strategy = ViewStrategy::circle;
  SimulatedModelling simulation(truth, robot_, parameters_, backend_factory("embree"));
  EpisodeResult result;
  const auto views = views_of(simulation, &result);
  ASSERT_EQ(views.size(), 8u);
  EXPECT_EQ(result.end, EpisodeEnd::no_reachable_view);
  const Eigen::Vector3d g = parameters_.grid_centre();
  for (std::size_t i = 1; i < views.size(); ++i) {
    const int ring = i < 4 ? 0 : 1;
    const double radius = ring == 0 ? 1.0 : 0.9, height = ring == 0 ? 1.2 : 1.1, aim = 1.5;
    const double bearing = ring == 0 ? double(i) * std::numbers::pi / 2 : double(i - 4) * std::numbers::pi / 2 + std::numbers::pi / 4;
    const Eigen::Vector3d c(views[i].vector[0], views[i].vector[1], views[i].vector[2]);
    EXPECT_NEAR((c - g).head<2>().norm(), radius, 1e-9) << "view " << i + 1;
    EXPECT_NEAR(c.z(), height, 1e-9) << "view " << i + 1;
    EXPECT_NEAR(std::remainder(std::atan2(c.y() - g.y(), c.x() - g.x()) - bearing, 2 * std::numbers::pi), 0, 1e-9)
        << "view " << i + 1;
    const Eigen::Vector3d axis = pose_from_vector(views[i].vector).linear().col(2);
    EXPECT_TRUE(axis.isApprox((Eigen::Vector3d(g.x(), g.y(), aim) - c).normalized(), 1e-9)) << "view " << i + 1;
  }
}

TEST_F(NbvModelling, ARaisedPlateIsModelledThoughNoViewSeesItsUnderside) {
  // A 0.40 × 0.40 × 0.08 m plate at z 0.40–0.48 m on a 0.08 m post, at 4 cm. The head (0.85–1.4 m) looks down on
  // it: the unknown voxels under the plate are hidden behind it from every feasible pose, so the planner must not
  // wait for them. It declares the plate modelled with them still unknown, and by then has observed most of what
  // a head can see of the true surface.
  const std::string scene = (dir_ / "plate.yaml").string();
  std::ofstream(scene) << "resolution: 0.04\nbounds: {min: [-1.2, -1.2, 0], max: [1.2, 1.2, 1.6]}\ndefault: free\n"
                          "objects:\n"
                          "  - {name: floor, box: {size: [2.4, 2.4, 0.04]}, pose: {position: [0, 0, 0.02]}, label: occupied}\n"
                          "  - {name: post, box: {size: [0.08, 0.08, 0.36]}, pose: {position: [0, 0, 0.22]}, label: occupied}\n"
                          "  - {name: plate, box: {size: [0.40, 0.40, 0.08]}, pose: {position: [0, 0, 0.44]}, label: occupied}\n";
  const World truth = load_scene(scene);
  parameters_.grid = Eigen::AlignedBox3d(Eigen::Vector3d(-0.24, -0.24, 0.04), Eigen::Vector3d(0.24, 0.24, 0.56));
  parameters_.stop_min_change = 0;
  SimulatedModelling simulation(truth, robot_, parameters_, backend_factory("embree"));
  EpisodeResult result;
  const auto views = views_of(simulation, &result);
  EXPECT_EQ(result.end, EpisodeEnd::done);
  EXPECT_TRUE(simulation.planner().modelled());
  // The voxel layer right under the plate (z 0.36–0.40, voxel 9), away from the post and the rim: still unknown.
  const World& belief = simulation.map().world();
  int under = 0, unknown_under = 0;
  for (int y = 27; y < 33; ++y)
    for (int x = 27; x < 33; ++x) {
      if (x >= 29 && x < 31 && y >= 29 && y < 31) continue;  // the post
      ++under;
      unknown_under += belief.at({x, y, 9}).label == Label::unknown;
    }
  EXPECT_EQ(under, 32);
  EXPECT_GT(unknown_under, under / 2);
  EXPECT_GE(result.truth.at("observed_observable_surface").get<double>(), 0.9) << result.truth.dump();
  EXPECT_LT(result.truth.at("observable_surface_voxels").get<int>(), result.truth.at("true_surface_voxels").get<int>());
}

TEST_F(NbvModelling, AnEvaluationBudgetEndsPlanningWithTimeoutInEitherNewuoaMode) {
  // The first NEWUOA round alone asks for one evaluation per start (4 here) and each run needs at least 2n + 2
  // = 14: a budget of 20 evaluations per plan ends the first plan, concurrent or not.
  const World truth = load_scene(scene_);
  for (const bool concurrent : {true, false}) {
    parameters_.newuoa.concurrent = concurrent;
    SimulatedModelling simulation(truth, robot_, parameters_, backend_factory("embree"));
    Episode episode(simulation.planner(), simulation.robot(), simulation.map(), simulation.evaluator(),
                    EpisodeSettings{.max_views = 5, .max_replans_per_view = 0, .per_plan = Termination(1e9, 20)});
    const EpisodeResult result = episode.run();
    EXPECT_EQ(result.end, EpisodeEnd::timeout) << "concurrent " << concurrent;
    EXPECT_EQ(result.steps.size(), 1u) << "concurrent " << concurrent;
  }
}

// The same modelling on every backend: embree and reference agree exactly on the labels of these maps, so every
// view matches; the GL backends rasterise within the documented GL tolerance, so their f_e may differ in the
// last pixels and NEWUOA's path with it: the first view's f_e and the first optimised view must match closely.
class ModellingOnEveryBackend : public NbvModelling, public ::testing::WithParamInterface<std::string> {};

TEST_P(ModellingOnEveryBackend, ChoosesTheViewsEmbreeChooses) {
  std::string why;
  if (!evaluator_or_null(GetParam(), World(Eigen::Vector3d::Zero(), 1.0, {1, 1, 1}), {}, why)) VANTAGE_SKIP_UNAVAILABLE() << why;
  const World truth = load_scene(scene_);
  parameters_.max_views = 3;
  SimulatedModelling oracle(truth, robot_, parameters_, backend_factory("embree"));
  SimulatedModelling other(truth, robot_, parameters_, backend_factory(GetParam()));
  const auto expected = views_of(oracle);
  const auto got = views_of(other);
  const bool exact = GetParam() == "reference";
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t v = 0; v < (exact ? expected.size() : 1); ++v) {
    for (int k = 0; k < 6; ++k) EXPECT_EQ(got[v].vector[std::size_t(k)], expected[v].vector[std::size_t(k)]) << GetParam() << " view " << v + 1;
    EXPECT_EQ(got[v].terms.n_up_px, expected[v].terms.n_up_px) << GetParam() << " view " << v + 1;
    EXPECT_EQ(got[v].unknown_surface, expected[v].unknown_surface) << GetParam() << " view " << v + 1;
  }
  if (!exact && got.size() > 1) {  // GL: the first optimised view lands close (NEWUOA's ρ_end is 5 mm)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[1].vector[std::size_t(k)], expected[1].vector[std::size_t(k)], 0.05) << GetParam();
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, ModellingOnEveryBackend, ::testing::Values("reference", "egl", "egl-compute"),
                         backend_test_name);

// --- the CLI ---

struct Run {
  int status = -1;
  std::string err;
};

Run run_cli(const std::string& arguments, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string command = std::string("'") + VANTAGE_CLI_PATH + "' model " + arguments + " > /dev/null 2> '" + err.string() + "'";
  const int raw = std::system(command.c_str());
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  fs::remove(err);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text.str()};
}

void expect_one_line_error(const Run& run, const std::string& needle) {
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_EQ(run.err.rfind("vantage: error: ", 0), 0u) << run.err;
  EXPECT_NE(run.err.find(needle), std::string::npos) << needle << " in " << run.err;
}

TEST_F(NbvModelling, CliRejectsBadInputWithExit2AndNoOutput) {
  const std::string robot = std::string(VANTAGE_SOURCE_DIR) + "/robots/hrp2.yaml";
  const fs::path out = dir_ / "out";
  const std::string common = "--scene '" + scene_ + "' --robot '" + robot + "' --out '" + out.string() + "'";
  expect_one_line_error(run_cli(common + " --strategy spiral", dir_), "field 'strategy' value 'spiral'");
  expect_one_line_error(run_cli(common + " --backend nonesuch", dir_), "field 'backend' value 'nonesuch'");
  const fs::path bad = dir_ / "bad.yaml";
  std::ofstream(bad) << "objective:\n  p: 7\n";
  expect_one_line_error(run_cli(common + " --parameters '" + bad.string() + "'", dir_), bad.string() + ":2: field 'objective.p'");
  std::ofstream(bad) << "circle:\n  rings: [[1.1, 1.4, 1.0], [0, 1.2, 0.5]]\n";
  expect_one_line_error(run_cli(common + " --parameters '" + bad.string() + "'", dir_), "field 'circle.rings'");
  std::ofstream(bad) << "map: {sensor_model: fuzzy}\n";
  expect_one_line_error(run_cli(common + " --parameters '" + bad.string() + "'", dir_),
                        bad.string() + ":1: field 'map.sensor_model' value 'fuzzy'");
  // A grid off the scene is found once the scene is known, still before any output.
  std::ofstream(bad) << "grid: {min: [-5, -5, 0], max: [5, 5, 1]}\n";
  expect_one_line_error(run_cli(common + " --parameters '" + bad.string() + "'", dir_), bad.string() + ":1: field 'grid.min'");
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace vantage::planners::nbv_modelling
