// Paper 003's MPC exploration: the control library, the unicycle, f_obs, the 2-D maps (line of sight, the sensor
// sector, the distance map) against hand geometry; the parameters' rules; and a short simulated run in vo_room
// where the odometry must follow the truth.
#include "engine/error.h"
#include "engine/scene.h"
#include "planners/mpc_exploration/exploration_grid.h"
#include "planners/mpc_exploration/mpc_explorer.h"
#include "planners/mpc_exploration/simulated_exploration.h"
#include "tests/backend_test_support.h"
#include "tests/test_folder.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>

#include <cmath>
#include <memory>
#include <numbers>

namespace vantage::planners::mpc_exploration {
namespace {

PlanarGrid empty_grid(int nx, int ny, double cell) {
  PlanarGrid grid;
  grid.cell = cell;
  grid.nx = nx;
  grid.ny = ny;
  return grid;
}

std::size_t at(const PlanarGrid& g, int i, int j) { return std::size_t(j) * std::size_t(g.nx) + std::size_t(i); }

TEST(MpcControlLibrary, HoldsEveryPairOfControlsWithinTheLimitsSwitchingAtHalfTheControlHorizon) {
  ExplorationParameters p;  // 3 speeds × 5 turn rates, H_p 20, H_c 8
  const std::vector<ControlSequence> library = control_library(p);
  ASSERT_EQ(library.size(), 210u);  // (3·5)² pairs less the 15 that stand still first
  for (const ControlSequence& s : library) {
    ASSERT_EQ(s.controls.size(), 20u);
    EXPECT_FALSE(s.controls.front().v == 0 && s.controls.front().omega == 0);
    for (int k = 0; k < 20; ++k) {
      const Control& u = s.controls[std::size_t(k)];
      EXPECT_GE(u.v, 0.0);
      EXPECT_LE(u.v, p.v_max + 1e-12);
      EXPECT_LE(std::abs(u.omega), p.omega_max + 1e-12);
      const Control& expected = s.controls[k < 4 ? 0 : 4];  // u_a for steps 0..3, u_b from step 4 on
      EXPECT_EQ(u.v, expected.v);
      EXPECT_EQ(u.omega, expected.omega);
    }
  }
  // Without the sequences that turn one way, then the other: less the 72 more (the two left turn rates against
  // the two right ones, in either order: 8 pairs of turn rates, each with 3² pairs of speeds).
  p.turn_back_sequences = false;
  const std::vector<ControlSequence> forward_turns = control_library(p);
  EXPECT_EQ(forward_turns.size(), 210u - 72u);
  for (const ControlSequence& s : forward_turns) EXPECT_GE(s.controls.front().omega * s.controls.back().omega, 0.0);
  p.turn_back_sequences = true;
  p.hc = 1;  // one control, held over the whole horizon
  EXPECT_EQ(control_library(p).size(), 14u);
}

TEST(MpcUnicycle, StepsAlongTheHeadingAndTurnsByOmegaTimesTe) {
  PlanarPose x{1, 2, std::numbers::pi / 2};
  for (int k = 0; k < 4; ++k) x = unicycle_step(x, {0.25, 0}, 0.25);
  EXPECT_NEAR(x.x, 1.0, 1e-12);
  EXPECT_NEAR(x.y, 2.25, 1e-12);  // 4 × 0.25 s × 0.25 m/s
  x = unicycle_step(x, {0, 0.4}, 0.25);
  EXPECT_NEAR(x.heading, std::numbers::pi / 2 + 0.1, 1e-12);
}

TEST(MpcObstacleCost, IsAStepWhenTheDistancesAreEqualAndACosineBetweenThem) {
  EXPECT_EQ(obstacle_penalty(0.49, 0.5, 0.5), 1.0);
  EXPECT_EQ(obstacle_penalty(0.5, 0.5, 0.5), 0.0);
  EXPECT_NEAR(obstacle_penalty(0.75, 0.5, 1.0), 0.5, 1e-12);
  EXPECT_EQ(obstacle_penalty(1.0, 0.5, 1.0), 0.0);
}

TEST(ExplorationGrid, LineOfSightStopsAtObstacleCellsBetweenTheEndsOnly) {
  const PlanarGrid g = empty_grid(10, 10, 0.2);
  std::vector<std::uint8_t> obstacles(g.size(), 0);
  for (int j = 0; j < 10; ++j) obstacles[at(g, 5, j)] = 1;  // a wall along column 5
  EXPECT_TRUE(line_of_sight(g, obstacles, at(g, 1, 1), at(g, 4, 8)));
  EXPECT_FALSE(line_of_sight(g, obstacles, at(g, 1, 1), at(g, 8, 1)));
  EXPECT_TRUE(line_of_sight(g, obstacles, at(g, 1, 1), at(g, 5, 1)));  // the wall itself is seen
  // Diagonal through the corner between (2, 2) and (3, 3): a block at (3, 2) closes the gap.
  std::vector<std::uint8_t> corner(g.size(), 0);
  EXPECT_TRUE(line_of_sight(g, corner, at(g, 2, 2), at(g, 4, 4)));
  corner[at(g, 3, 2)] = 1;
  EXPECT_FALSE(line_of_sight(g, corner, at(g, 2, 2), at(g, 4, 4)));
}

TEST(ExplorationGrid, TheSensorSweepsTheCellsOfItsSectorInSight) {
  const PlanarGrid g = empty_grid(40, 40, 0.1);
  std::vector<std::uint8_t> none(g.size(), 0);
  // Sensor in cell (20, 20) a little off its centre (so that no cell centre lies on the sector's edge), facing
  // +x, 1 m range, 90° opening: the cells whose centre is within 1 m and 45° of +x, counted here over every cell.
  const PlanarPose pose{2.0537, 2.0412, 0};
  std::vector<std::uint8_t> swept(g.size(), 0);
  for_each_swept_cell(g, none, pose, 1.0, std::numbers::pi / 2, [&](std::size_t c) { swept[c] = 1; });
  std::size_t expected = 0, got = 0;
  for (int j = 0; j < 40; ++j)
    for (int i = 0; i < 40; ++i) {
      const double dx = (i + 0.5) * 0.1 - pose.x, dy = (j + 0.5) * 0.1 - pose.y, r = std::hypot(dx, dy);
      const bool inside = r <= 1.0 && dx >= std::abs(dy);
      expected += inside;
      got += swept[at(g, i, j)];
      EXPECT_EQ(bool(swept[at(g, i, j)]), inside) << i << ", " << j;
    }
  EXPECT_EQ(got, expected);
  // About a quarter disc of 1 m: π/4 m² = 78.5 cells of 0.01 m².
  EXPECT_NEAR(double(expected), 78.5, 10);
  // A wall across x = 2.55 (column 25) hides the cells behind it.
  std::vector<std::uint8_t> wall(g.size(), 0);
  for (int j = 0; j < 40; ++j) wall[at(g, 25, j)] = 1;
  bool behind = false;
  for_each_swept_cell(g, wall, pose, 1.0, std::numbers::pi / 2, [&](std::size_t c) {
    if (int(c % 40) > 25) behind = true;
  });
  EXPECT_FALSE(behind);
}

TEST(ExplorationGrid, DistanceMapIsEuclideanToTheNearestObstacleCentre) {
  const PlanarGrid g = empty_grid(20, 20, 0.1);
  std::vector<std::uint8_t> obstacles(g.size(), 0);
  obstacles[at(g, 5, 5)] = 1;
  const std::vector<float> d = obstacle_distance(g, obstacles);
  EXPECT_NEAR(d[at(g, 8, 9)], 0.5, 1e-4);  // a 3-4-5 triangle of cells
  EXPECT_NEAR(d[at(g, 5, 15)], 1.0, 1e-4);
  EXPECT_EQ(d[at(g, 5, 5)], 0.0f);
  EXPECT_TRUE(std::isinf(obstacle_distance(g, std::vector<std::uint8_t>(g.size(), 0))[0]));
}

TEST(MpcParameters, RulesBetweenParametersAreOneErrorEach) {
  const auto fails = [](auto change, const std::string& field) {
    ExplorationParameters p;
    ParameterSet declared = declare_parameters(p);
    try {
      change(declared);  // a rule between parameters is checked as soon as one changes
      declared.check();
      ADD_FAILURE() << "accepted " << field;
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find(field), std::string::npos) << error.what();
    }
  };
  fails([](ParameterSet& s) { s.set_text("hc", "30", "--hc"); }, "hc");
  fails([](ParameterSet& s) { s.set_text("d_des", "0.2", "--d-des"); }, "d_des");
  fails([](ParameterSet& s) {
    s.set_text("w_loc", "0", "--w-loc");
    s.set_text("w_expl", "0", "--w-expl");
    s.set_text("w_obs", "0", "--w-obs");
  }, "w_obs");
  ExplorationParameters p;
  ParameterSet declared = declare_parameters(p);
  EXPECT_THROW(declared.set_text("hp", "-3", "--hp"), InputError);
  EXPECT_THROW(declared.set_text("w_loc", "-0.1", "--w-loc"), InputError);
  EXPECT_THROW(declared.set_text("predict", "psychic", "--predict"), InputError);
}

// The planner's J_expl: a sequence that drives into cells already explored gains less than one into new ones.
// The rover at (3, 3) with `heading` in an unknown 6 × 6 m map, no points tracked, its first frame observed.
struct RoverInAnUnknownMap {
  robots::RobotDescription rover = robots::load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/rover.yaml");
  ExplorationParameters p;
  robots::BeliefMap map{World(Eigen::Vector3d::Zero(), 0.05, {120, 120, 20}, Cell::unknown()),
                        robots::SensorModel::hard, 6.0};
  robots::RobotState state;
  std::unique_ptr<MpcExplorer> explorer;
  std::unique_ptr<Evaluator> evaluator = make_evaluator("reference", map.world());

  RoverInAnUnknownMap(const ExplorationParameters& parameters, double heading) : p(parameters) {
    explorer = std::make_unique<MpcExplorer>(p, rover, map.world());
    state.head = {3, 3, 0.45, 0, rover.tilt_min, heading};
    state.left_camera = robots::left_camera_pose(rover, state.head);
    robots::StereoFrame frame;
    frame.left_pose = state.left_camera;
    explorer->observe(map, state, frame, {});
  }
  std::vector<StepCosts> rate() { return explorer->rate_library({3, 3, state.head.waist}, state, *evaluator); }
};

TEST(MpcExplorer, ExploredCellsGainNothingAndObstaclesCost) {
  ExplorationParameters parameters;
  parameters.w_loc = 0;
  parameters.frontier_weight = 0.1;  // ours, off by default: its share of J_expl is bounded too
  RoverInAnUnknownMap at(parameters, 0);
  const ExplorationParameters& p = at.p;
  const MpcExplorer& explorer = *at.explorer;
  const std::vector<StepCosts> costs = at.rate();
  // Straight ahead at full speed (u_a = u_b = (v_max, 0)) sweeps new cells beyond the first sector.
  const auto find = [&](double v, double omega) {
    for (std::size_t s = 0; s < explorer.library().size(); ++s) {
      const auto& c = explorer.library()[s].controls;
      if (c.front().v == v && c.front().omega == omega && c.back().v == v && c.back().omega == omega) return s;
    }
    return explorer.library().size();
  };
  const std::size_t ahead = find(p.v_max, 0);
  ASSERT_LT(ahead, costs.size());
  EXPECT_LT(costs[ahead].j_expl, 1.0);
  EXPECT_EQ(costs[ahead].j_obs, 0.0);  // no obstacle in the map
  EXPECT_EQ(costs[ahead].j_loc, 0.0);  // w_loc = 0
  // No sequence gains more than its H_p sectors' area: the paper's J_expl stays in [0, 1].
  for (const StepCosts& c : costs) {
    EXPECT_GE(c.j_expl + p.frontier_weight * c.frontier_progress, 0.0);
    EXPECT_LE(c.j_expl + p.frontier_weight * c.frontier_progress, 1.0);
  }
}

// The rest of the last plan is rated with the library: with a control horizon of one every sequence holds one
// control, so the rest of the chosen one is that same sequence again, and from the same pose and maps it must cost
// exactly what the library's copy costs.
TEST(MpcExplorer, RatesTheRestOfTheLastPlanWithTheLibrary) {
  ExplorationParameters parameters;
  parameters.w_loc = 0;
  parameters.hc = 1;
  RoverInAnUnknownMap at(parameters, 0.3);
  MpcExplorer& explorer = *at.explorer;
  const std::vector<StepCosts> before = at.rate();
  ASSERT_EQ(before.size(), explorer.library().size());
  explorer.plan(at.map, at.state, *at.evaluator, {});
  const Control chosen = explorer.history().back().control;
  const std::vector<StepCosts> after = at.rate();
  ASSERT_EQ(after.size(), explorer.library().size() + 1);
  std::size_t same = explorer.library().size();
  for (std::size_t s = 0; s < explorer.library().size(); ++s)
    if (explorer.library()[s].controls.front().v == chosen.v && explorer.library()[s].controls.front().omega == chosen.omega)
      same = s;
  ASSERT_LT(same, explorer.library().size());
  EXPECT_EQ(after.back().j_expl, after[same].j_expl);
  EXPECT_EQ(after.back().j_obs, after[same].j_obs);
  EXPECT_EQ(after.back().j, after[same].j);
  EXPECT_EQ(after[same].j, before[same].j);  // and rating it added nothing to the library's own costs
}

TEST(SimulatedExploration, ShortRunInTheVoRoomKeepsTheOdometryOnTheTruth) {
  const World truth = load_scene(std::string(VANTAGE_SOURCE_DIR) + "/assets/scenes/vo_room.yaml");
  const std::string rover_file = std::string(VANTAGE_SOURCE_DIR) + "/robots/rover.yaml";
  const robots::RobotDescription rover = robots::load_robot(rover_file);
  ExplorationParameters p = load_exploration_parameters(std::string(VANTAGE_SOURCE_DIR) + "/assets/exploration/default.yaml");
  p.max_steps = 12;
  SimulatedExploration run(truth, rover, rover_file, p, [](const World& w) { return make_evaluator("embree", w); });
  const EpisodeResult result = run.run();
  ASSERT_EQ(run.rows().size(), 12u);
  EXPECT_EQ(result.end, EpisodeEnd::max_views);
  double travelled = 0;
  for (std::size_t k = 1; k < run.rows().size(); ++k) {
    const auto& r = run.rows()[k];
    EXPECT_TRUE(r.odometry_ok) << "step " << k;
    EXPECT_GT(r.tracked_from_previous, 30) << "step " << k;
    travelled += std::hypot(r.truth.x - run.rows()[k - 1].truth.x, r.truth.y - run.rows()[k - 1].truth.y);
    // The estimate stays within a few centimetres of the truth over 12 steps of textured views.
    EXPECT_LT(std::hypot(r.planner.pose.x - r.truth.x, r.planner.pose.y - r.truth.y), 0.05) << "step " << k;
  }
  EXPECT_GT(travelled, 0.05);
  EXPECT_LT(run.max_step_error(), 0.02);
  EXPECT_GT(run.rows().back().coverage, run.rows().front().coverage);
}

TEST(ExploreCommand, BadParametersAreOneLineErrorsWithExitTwoAndNoOutput) {
  TestFolder folder;
  const std::string scene = std::string(VANTAGE_SOURCE_DIR) + "/assets/scenes/vo_room.yaml";
  const std::string rover = std::string(VANTAGE_SOURCE_DIR) + "/robots/rover.yaml";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--hp", "-3"}, "hp"},
      {{"--w-loc", "0", "--w-expl", "0", "--w-obs", "0"}, "w_obs"},
      {{"--hc", "30"}, "hc"},
      {{"--h-loc", "25"}, "h_loc"},
      {{"--predict", "psychic"}, "predict"},
      {{"--d-des", "0.1"}, "d_des"},
      {{"--occlusion-pull-voxels", "11"}, "occlusion_pull_voxels"},
  };
  for (const auto& [flags, field] : cases) {
    std::vector<std::string> arguments = {"explore", "--scene", scene, "--robot", rover, "--out", folder.file("out")};
    arguments.insert(arguments.end(), flags.begin(), flags.end());
    const CliRun run = folder.run(arguments);
    EXPECT_EQ(run.status, 2) << flags.front() << ": " << run.err;
    ASSERT_EQ(run.err_lines().size(), 1u) << run.err;
    EXPECT_NE(run.err.find(field), std::string::npos) << run.err;
    EXPECT_FALSE(std::filesystem::exists(folder / "out")) << flags.front();
  }
}

TEST(ExploreCommand, WritesStepsRunRecordAndPictures) {
  TestFolder folder;
  const CliRun run = folder.run({"explore", "--scene", std::string(VANTAGE_SOURCE_DIR) + "/assets/scenes/vo_room.yaml",
                                 "--robot", std::string(VANTAGE_SOURCE_DIR) + "/robots/rover.yaml", "--out",
                                 folder.file("out"), "--max-steps", "5", "--predict", "occlusion"});
  ASSERT_EQ(run.status, 0) << run.err;
  const std::string csv = read_text(folder / "out/steps.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 6);  // the header and five steps
  EXPECT_NE(csv.find("true_x,true_y"), std::string::npos);
  const nlohmann::json record = nlohmann::json::parse(read_text(folder / "out/run.json"));
  EXPECT_EQ(record.at("parameters").at("predict"), "occlusion");
  EXPECT_TRUE(record.at("outcome").at("truth").contains("max_step_error_m"));
  for (const char* picture : {"out/trajectory.png", "out/prediction.png"})
    EXPECT_EQ(read_text(folder / picture).substr(1, 3), "PNG") << picture;
}

}  // namespace
}  // namespace vantage::planners::mpc_exploration
