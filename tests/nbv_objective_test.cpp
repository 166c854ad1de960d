// Paper 001's penalty terms and f_e (eq. 6–10) against values worked out by hand, the pose parameterisation
// against geometry, the simplified feasibility check, and the parameter file's errors.
#include "engine/error.h"
#include "planners/nbv_modelling/feasibility.h"
#include "planners/nbv_modelling/modelling_parameters.h"
#include "planners/nbv_modelling/objective.h"
#include "robots/robot_description.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

namespace vantage::planners::nbv_modelling {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(NbvPenalty, IntervalPenaltyIsZeroAtTheCentreOneAtTheEdgesAndSteepOutside) {
  // [1, 3]: α = 2/2 = 1, μ = 4/2 = 2, so α v − μ = v − 2.
  const Interval interval{1.0, 3.0};
  EXPECT_DOUBLE_EQ(interval_penalty(2.0, interval, 2), 0.0);
  EXPECT_DOUBLE_EQ(interval_penalty(3.0, interval, 2), 1.0);
  EXPECT_DOUBLE_EQ(interval_penalty(1.0, interval, 16), 1.0);    // (−1)^16
  EXPECT_DOUBLE_EQ(interval_penalty(4.0, interval, 2), 4.0);     // 2²
  EXPECT_DOUBLE_EQ(interval_penalty(4.0, interval, 16), 65536);  // 2^16
  EXPECT_DOUBLE_EQ(interval_penalty(2.5, interval, 4), 0.0625);  // 0.5⁴
  // [−0.5, 0.5]: α = 2, μ = 0.
  EXPECT_DOUBLE_EQ(interval_penalty(0.25, {-0.5, 0.5}, 2), 0.25);
}

TEST(NbvPenalty, DistancePenaltyInBothReadings) {
  ObjectiveParameters q;
  q.d_min = 0.8;
  q.gamma = 10;
  q.r = 2;
  q.distance_form = DistancePenaltyForm::power_of_exp;  // (e^{γ(d_min − d)})^r
  EXPECT_NEAR(distance_penalty(0.7, q), std::exp(2.0), 1e-12);  // (e^1)^2
  EXPECT_NEAR(distance_penalty(0.8, q), 1.0, 1e-12);
  EXPECT_NEAR(distance_penalty(1.0, q), std::exp(-4.0), 1e-12);  // (e^-2)^2
  q.distance_form = DistancePenaltyForm::exp_of_power;  // e^{(γ(d_min − d))^r}, r odd
  q.r = 3;
  EXPECT_NEAR(distance_penalty(0.9, q), std::exp(-1.0), 1e-12);  // (−1)^3 = −1
  EXPECT_NEAR(distance_penalty(0.7, q), std::exp(1.0), 1e-12);
  EXPECT_NEAR(distance_penalty(1.0, q), std::exp(-8.0), 1e-12);  // (−2)^3
}

TEST(NbvPenalty, LandmarkPenaltyInBothRegimes) {
  ObjectiveParameters q;
  q.n_l_min = 3;
  q.beta = 0.02;
  q.delta = 1.5;
  EXPECT_DOUBLE_EQ(landmark_penalty(5, 0.7, q), -0.04);  // β (3 − 5); the distance plays no part
  EXPECT_DOUBLE_EQ(landmark_penalty(3, 0.7, q), 0.0);
  EXPECT_NEAR(landmark_penalty(1, 0.5, q), std::exp(3.0) + 0.75, 1e-12);  // e^{1.5·2} + 1.5·0.5
  EXPECT_NEAR(landmark_penalty(0, 0.0, q), std::exp(4.5), 1e-12);
}

TEST(NbvPenalty, ObjectiveSumsTheWeightedTerms) {
  ObjectiveParameters q;
  q.lambda_z = 2;
  q.lambda_x = 3;
  q.lambda_y = 5;
  q.lambda_d = 7;
  q.lambda_l = 11;
  q.lambda_n = 13;
  q.camera_z = {1, 3};
  q.tilt = {-1, 1};
  q.roll = {-1, 1};
  q.p = 2;
  q.d_min = 2;
  q.gamma = 1;
  q.r = 1;
  q.n_l_min = 3;
  q.delta = 1;
  ViewCounts counts;
  counts.unknown_px = 1200;
  counts.distinct_landmarks = 1;
  // C = (0, 0, 2): K_Cz = 0 (centre of [1, 3]); tilt 0.5: K = 0.25; roll 0: K = 0; d(C, 0) = 2 = d_min: K_d = 1;
  // N_l = 1 < 3 with C_p = (0, 0, 1) at distance 1: K_l = e² + 1; N_up = 1200/4800 = 0.25.
  const PoseVector v{0, 0, 2, 0.3, 0.5, 0};
  const ObjectiveTerms t = objective_terms(v, counts, 4800, Eigen::Vector3d::Zero(), {{0, 0, 1}, {5, 5, 5}}, q);
  EXPECT_DOUBLE_EQ(t.k_cz, 0);
  EXPECT_DOUBLE_EQ(t.k_tilt, 0.25);
  EXPECT_DOUBLE_EQ(t.k_roll, 0);
  EXPECT_DOUBLE_EQ(t.k_d, 1);
  EXPECT_NEAR(t.k_l, std::exp(2.0) + 1, 1e-12);
  EXPECT_DOUBLE_EQ(t.n_up, 0.25);
  EXPECT_EQ(t.n_l, 1);
  EXPECT_NEAR(t.f_e, 3 * 0.25 + 7 * 1 + 11 * (std::exp(2.0) + 1) - 13 * 0.25, 1e-9);

  // A pose the engine cannot score sees nothing and pays the invalid-pose penalty on top of its constraints.
  counts.status = PoseStatus::outside_world;
  const ObjectiveTerms invalid = objective_terms(v, counts, 4800, Eigen::Vector3d::Zero(), {{0, 0, 1}}, q);
  EXPECT_FALSE(invalid.valid);
  EXPECT_EQ(invalid.n_l, 0);
  EXPECT_NEAR(invalid.f_e, 3 * 0.25 + 7 + 11 * (std::exp(3.0) + 1) + q.invalid_pose_penalty, 1e-9);
}

TEST(NbvPose, VectorLooksAtItsTarget) {
  // From (1, 0, 1) to the origin: yaw = π (towards −x), 45° down.
  const PoseVector v = vector_looking_at({1, 0, 1}, Eigen::Vector3d::Zero());
  EXPECT_NEAR(std::abs(v[3]), kPi, 1e-12);
  EXPECT_NEAR(v[4], kPi / 4, 1e-12);
  const Pose pose = pose_from_vector(v);
  const Eigen::Vector3d axis = pose.linear().col(2);
  EXPECT_TRUE(axis.isApprox(Eigen::Vector3d(-1, 0, -1).normalized(), 1e-12));
  // Roll turns the image about the optical axis: the axis stays and the image x axis turns by the roll.
  const Pose rolled = pose_from_vector({1, 0, 1, v[3], v[4], 0.3});
  EXPECT_TRUE(rolled.linear().col(2).isApprox(axis, 1e-12));
  EXPECT_NEAR(std::acos(rolled.linear().col(0).dot(pose.linear().col(0))), 0.3, 1e-12);
  EXPECT_NEAR(pose.linear().col(0).z(), 0.0, 1e-12);  // unrolled: the image x axis is horizontal
}

class NbvFeasibility : public ::testing::Test {
 protected:
  robots::RobotDescription robot = robots::load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/hrp2.yaml");
  World room{{-1.6, -1.6, 0}, 0.05, {64, 64, 32}, Cell::free()};
  Eigen::AlignedBox3d box{Eigen::Vector3d(-0.3, -0.3, 0), Eigen::Vector3d(0.3, 0.3, 1.2)};
  FeasibilityParameters p;  // squat 0.85 m, roll 10°, clearance 0.1 m
  FeasibilityCheck check(const PoseVector& v) const { return check_feasibility(robot, p, box, room, pose_from_vector(v)); }
};

TEST_F(NbvFeasibility, AcceptsAStandingViewAndNamesEachViolatedLimit) {
  const FeasibilityCheck ok = check(vector_looking_at({1.2, 0, 1.3}, {0, 0, 0.6}));
  EXPECT_TRUE(ok.feasible()) << ok.violation;
  // The head centre is half the 0.144 m baseline to the right of the left camera; looking along −x, right is +y.
  EXPECT_NEAR(ok.configuration.y, 0.072, 1e-9);
  EXPECT_NEAR(ok.configuration.tilt, std::atan2(0.7, 1.2), 1e-9);
  EXPECT_NE(check({1.2, 0, 1.5, kPi, 0.3, 0}).violation.find("height"), std::string::npos);  // above 1.4 m walking
  EXPECT_NE(check({1.2, 0, 0.8, kPi, 0.3, 0}).violation.find("height"), std::string::npos);  // below 0.85 m squat
  EXPECT_NE(check({1.2, 0, 1.2, kPi, -0.7, 0}).violation.find("tilt"), std::string::npos);   // −40° < −30°
  EXPECT_NE(check({1.2, 0, 1.2, kPi, 0.3, 0.2}).violation.find("roll"), std::string::npos);  // 11.5° > 10°
  const FeasibilityCheck rolled = check({1.2, 0, 1.2, kPi, 0.3, 0.15});
  EXPECT_TRUE(rolled.feasible()) << rolled.violation;
  EXPECT_NEAR(std::abs(rolled.roll), 0.15, 1e-9);
  // Footprint: 0.55 m from the box edge is fine, 0.3 m is inside radius 0.25 + clearance 0.1.
  EXPECT_TRUE(check({0.85, -0.072, 1.2, kPi, 0.3, 0}).feasible());
  EXPECT_NE(check({0.6, -0.072, 1.2, kPi, 0.3, 0}).violation.find("footprint"), std::string::npos);
  room.set(*room.voxel_at({1.2, 0, 1.3}), Cell::unknown());
  EXPECT_NE(check(vector_looking_at({1.2, 0, 1.3}, {0, 0, 0.6})).violation.find("unknown"), std::string::npos);
}

class NbvParameters : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    path_ = (std::filesystem::temp_directory_path() / ("vantage_nbv_parameters_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".yaml")).string();
    std::ofstream(path_) << text;
    return path_;
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::string path_;
};

TEST_F(NbvParameters, ShippedFileLoadsWithItsDegreesInRadians) {
  const ModellingParameters p = load_modelling_parameters(std::string(VANTAGE_SOURCE_DIR) + "/assets/modelling/default.yaml");
  EXPECT_NEAR(p.objective.tilt.lo, -25 * kPi / 180, 1e-12);
  EXPECT_NEAR(p.objective.roll.hi, 8 * kPi / 180, 1e-12);
  EXPECT_NEAR(p.feasibility.roll_limit, 10 * kPi / 180, 1e-12);
  EXPECT_EQ(p.newuoa.start_offsets.size(), 7u);
  EXPECT_TRUE(p.grid_centre().isApprox(Eigen::Vector3d(0, 0, 0.65), 1e-12));
}

TEST_F(NbvParameters, BadFieldsNameFileLineAndField) {
  const auto expect_error = [&](const std::string& text, const std::string& field, int line) {
    try {
      load_modelling_parameters(write(text));
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& error) {
      EXPECT_EQ(error.field(), field) << error.what();
      EXPECT_EQ(error.line(), line) << error.what();
      EXPECT_EQ(error.file(), path_);
    }
  };
  expect_error("objective:\n  p: 15\n", "objective.p", 2);
  expect_error("objective:\n  lambda_n: -1\n", "objective.lambda_n", 2);
  expect_error("objective:\n  distance_form: exp_of_power\n  r: 2\n", "objective.r", 3);
  expect_error("objective:\n  distance_form: sideways\n", "objective.distance_form", 2);
  expect_error("objective:\n  tilt_min_deg: 30\n  tilt_max_deg: 10\n", "objective.tilt_max_deg", 3);
  expect_error("newuoa:\n  rho_beg: 0.1\n  rho_end: 0.2\n", "newuoa.rho_end", 3);
  expect_error("newuoa:\n  restart_cap: 0\n", "newuoa.restart_cap", 2);
  expect_error("stop:\n  unknown_fraction: 1.5\n", "stop.unknown_fraction", 2);
  expect_error("grid: {min: [0, 0, 0], max: [1, -1, 1]}\n", "grid.max", 1);
  expect_error("objective:\n  lamda_z: 1\n", "objective.lamda_z", 2);
}

}  // namespace
}  // namespace vantage::planners::nbv_modelling
