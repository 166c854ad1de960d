// Paper 003's localisation-quality prediction (eqs. 1–10): the analytic Jacobians against central finite
// differences of the forward model, hand-worked projections and covariances, the exact share of an ellipse inside
// a rectangle against Monte Carlo and against closed forms, the 90 % constant, and the visible-point count.
#include "planners/mpc_exploration/localisation_prediction.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace vantage::planners {
namespace {

constexpr double kPi = std::numbers::pi;

// A camera with fx ≠ fy and an off-centre principal point, so that no term of Π or Π⁻¹ can hide.
StereoIntrinsics test_camera() {
  StereoIntrinsics k;
  k.fx = 520;
  k.fy = 480;
  k.cx = 318.7;
  k.cy = 241.3;
  k.baseline = 0.12;
  k.width = 640;
  k.height = 480;
  return k;
}

// The hand-worked camera: fx = fy = 500, centre (320, 240), b = 0.2 m.
StereoIntrinsics hand_camera() {
  StereoIntrinsics k;
  k.fx = k.fy = 500;
  k.cx = 320;
  k.cy = 240;
  k.baseline = 0.2;
  k.width = 640;
  k.height = 480;
  return k;
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle == 0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Eigen::Isometry3d displacement(const Eigen::Vector3d& t, const Eigen::Vector3d& w) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = exp_so3(w);
  p.translation() = t;
  return p;
}

// The forward model written out on its own: Y = (b/d)·(u − cx, (v − cy)·fx/fy, fx), Y′ = Exp(δω)·(R·Y + t) + δt,
// p′ = (fx·x′/z′ + cx, fy·y′/z′ + cy). theta = (δt, δω).
Eigen::Vector2d forward(const StereoIntrinsics& k, const Eigen::Matrix<double, 6, 1>& theta, const Eigen::Vector3d& uvd,
                        const Eigen::Isometry3d& p) {
  const double s = k.baseline / uvd.z();
  const Eigen::Vector3d y(s * (uvd.x() - k.cx), s * (uvd.y() - k.cy) * k.fx / k.fy, s * k.fx);
  const Eigen::Vector3d yp = exp_so3(theta.tail<3>()) * (p.linear() * y + p.translation()) + theta.head<3>();
  return {k.fx * yp.x() / yp.z() + k.cx, k.fy * yp.y() / yp.z() + k.cy};
}

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

// --- 1. The Jacobians against central finite differences ---

TEST(LocalisationPrediction, AnalyticJacobiansMatchCentralFiniteDifferences) {
  const StereoIntrinsics k = test_camera();
  std::mt19937_64 rng(20240603);
  int checked = 0;
  double worst_theta = 0, worst_uvd = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const TrackedPoint pt{uniform(rng, 0, 640), uniform(rng, 0, 480), uniform(rng, 1, 80)};
    const Eigen::Isometry3d p =
        displacement(uniform(rng, 0, 0.4) * random_unit(rng), uniform(rng, 0, 0.6) * random_unit(rng));
    const Eigen::Vector3d uvd(pt.u, pt.v, pt.d);
    const Eigen::Vector3d yp = p * back_project(k, pt);
    if (yp.z() < 0.3) continue;  // near or behind the camera: Π is not the point of this test
    ++checked;
    const PredictionJacobians j = prediction_jacobians(k, pt, p);

    // Central differences err by ~h²·p‴/6 (truncation) plus ~ε·|p′|/h (rounding, |p′| up to ~10³ px). The steps
    // keep both well under 1e-6 of the entries: 1e-5 m and 1e-5 rad for Θ (Y′ is ≥ 0.3 m away); 0.01 px for u
    // and v (1.5e-5 of the image, the scale of u − cx and v − cy: a step relative to u itself would be far too
    // small at u ≈ 0); 1e-4·d for d.
    Eigen::Matrix<double, 2, 6> fd_theta;
    for (int i = 0; i < 6; ++i) {
      Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
      step(i) = 1e-5;
      fd_theta.col(i) = (forward(k, step, uvd, p) - forward(k, -step, uvd, p)) / 2e-5;
    }
    Eigen::Matrix<double, 2, 3> fd_uvd;
    for (int i = 0; i < 3; ++i) {
      const double h = i < 2 ? 0.01 : 1e-4 * uvd(i);
      Eigen::Vector3d step = Eigen::Vector3d::Zero();
      step(i) = h;
      const Eigen::Matrix<double, 6, 1> zero = Eigen::Matrix<double, 6, 1>::Zero();
      fd_uvd.col(i) = (forward(k, zero, uvd + step, p) - forward(k, zero, uvd - step, p)) / (2 * h);
    }
    // Relative to each entry, floored at 1e-3 of the row's largest entry (an entry that vanishes by accident has no
    // scale of its own).
    for (int r = 0; r < 2; ++r) {
      const double scale_t = 1e-3 * fd_theta.row(r).cwiseAbs().maxCoeff();
      const double scale_u = 1e-3 * fd_uvd.row(r).cwiseAbs().maxCoeff();
      for (int c = 0; c < 6; ++c) {
        const double rel = std::abs(j.theta(r, c) - fd_theta(r, c)) / std::max(std::abs(fd_theta(r, c)), scale_t);
        worst_theta = std::max(worst_theta, rel);
        EXPECT_LT(rel, 1e-6) << "trial " << trial << " ∂p′" << r << "/∂Θ" << c << ": analytic " << j.theta(r, c)
                             << ", finite differences " << fd_theta(r, c);
      }
      for (int c = 0; c < 3; ++c) {
        const double rel = std::abs(j.uvd(r, c) - fd_uvd(r, c)) / std::max(std::abs(fd_uvd(r, c)), scale_u);
        worst_uvd = std::max(worst_uvd, rel);
        EXPECT_LT(rel, 1e-6) << "trial " << trial << " ∂p′" << r << "/∂uvd" << c << ": analytic " << j.uvd(r, c)
                             << ", finite differences " << fd_uvd(r, c);
      }
    }
  }
  EXPECT_GT(checked, 800);
  char worst[96];
  std::snprintf(worst, sizeof worst, "%.2e (Θ), %.2e (u, v, d)", worst_theta, worst_uvd);
  RecordProperty("worst_relative_error", worst);
}

// A noise with every correlation present (the count spots the diagonal case and takes a shorter path).
PredictionNoise correlated_noise() {
  PredictionNoise noise;
  std::mt19937_64 rng(11);
  Eigen::Matrix<double, 6, 6> a;
  for (int i = 0; i < 36; ++i) a(i / 6, i % 6) = uniform(rng, -1, 1);
  const Eigen::Matrix<double, 6, 1> scale(0.005, 0.005, 0.005, 0.001, 0.001, 0.001);
  noise.sigma_theta = scale.asDiagonal() * (a * a.transpose() / 6) * scale.asDiagonal();
  Eigen::Matrix3d b;
  for (int i = 0; i < 9; ++i) b(i / 3, i % 3) = uniform(rng, -1, 1);
  noise.sigma_uvd = 0.1 * b * b.transpose() + 0.01 * Eigen::Matrix3d::Identity();
  return noise;
}

TEST(LocalisationPrediction, PredictPixelCovarianceIsTheSumOfBothPropagatedTerms) {
  const StereoIntrinsics k = test_camera();
  const TrackedPoint pt{100.25, 400.5, 12};
  const Eigen::Isometry3d p = displacement({0.05, -0.02, 0.04}, {0.03, -0.08, 0.01});
  for (const PredictionNoise& noise : {PredictionNoise{}, correlated_noise()}) {
    const PredictedPixel px = predict_pixel(k, pt, p, noise);
    ASSERT_TRUE(px.in_front);
    const PredictionJacobians j = prediction_jacobians(k, pt, p);
    const Eigen::Matrix2d expected =
        j.theta * noise.sigma_theta * j.theta.transpose() + j.uvd * noise.sigma_uvd * j.uvd.transpose();
    EXPECT_LT((px.sigma - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.norm()) << px.sigma << "\n" << expected;
    EXPECT_EQ(px.sigma(0, 1), px.sigma(1, 0));
    EXPECT_LT((px.mean - forward(k, Eigen::Matrix<double, 6, 1>::Zero(), {pt.u, pt.v, pt.d}, p)).norm(), 1e-9);
  }
}

// --- 2. Projection by hand ---

TEST(LocalisationPrediction, IdentityDisplacementProjectsBackToThePixel) {
  const StereoIntrinsics k = test_camera();
  std::mt19937_64 rng(7);
  for (int i = 0; i < 200; ++i) {
    const TrackedPoint pt{uniform(rng, -0.5, 639.5), uniform(rng, -0.5, 479.5), uniform(rng, 0.5, 100)};
    const Eigen::Vector2d back = project(k, back_project(k, pt));
    EXPECT_NEAR(back.x(), pt.u, 1e-9);
    EXPECT_NEAR(back.y(), pt.v, 1e-9);
    const PredictedPixel px = predict_pixel(k, pt, Eigen::Isometry3d::Identity(), PredictionNoise{});
    ASSERT_TRUE(px.in_front);
    EXPECT_NEAR(px.mean.x(), pt.u, 1e-9);
    EXPECT_NEAR(px.mean.y(), pt.v, 1e-9);
  }
}

TEST(LocalisationPrediction, HandWorkedPointAtTheImageCentre) {
  const StereoIntrinsics k = hand_camera();
  const TrackedPoint pt{320, 240, 50};
  // Y = (b/d)·(0, 0, fx) = (0.2/50)·(0, 0, 500) = (0, 0, 2).
  const Eigen::Vector3d y = back_project(k, pt);
  EXPECT_NEAR((y - Eigen::Vector3d(0, 0, 2)).norm(), 0, 1e-12);

  // The camera moves 1 m forward: its future centre is (0, 0, 1) in the current frame, so P maps a current
  // point Y to Y − (0, 0, 1): R = I, t = (0, 0, −1), Y′ = (0, 0, 1), still on the optical axis.
  const PredictionNoise noise;
  PredictedPixel px = predict_pixel(k, pt, displacement({0, 0, -1}, Eigen::Vector3d::Zero()), noise);
  ASSERT_TRUE(px.in_front);
  EXPECT_NEAR(px.mean.x(), 320, 1e-9);
  EXPECT_NEAR(px.mean.y(), 240, 1e-9);

  // The camera moves 0.1 m to its right (+x: image x to the right, y down, z forward): t = (−0.1, 0, 0),
  // Y′ = (−0.1, 0, 2), u′ = 500·(−0.1)/2 + 320 = 295. The point slides 25 px to the left, v unchanged.
  px = predict_pixel(k, pt, displacement({-0.1, 0, 0}, Eigen::Vector3d::Zero()), noise);
  ASSERT_TRUE(px.in_front);
  EXPECT_NEAR(px.mean.x(), 295, 1e-9);
  EXPECT_NEAR(px.mean.y(), 240, 1e-9);
  // And 0.1 m down (+y): Y′ = (0, −0.1, 2), v′ = 240 − 25 = 215.
  px = predict_pixel(k, pt, displacement({0, -0.1, 0}, Eigen::Vector3d::Zero()), noise);
  EXPECT_NEAR(px.mean.x(), 320, 1e-9);
  EXPECT_NEAR(px.mean.y(), 215, 1e-9);

  // The Jacobians under the identity, at Y′ = (0, 0, 2): ∂Π/∂Y′ = [250 0 0; 0 250 0].
  // −[Y′]× = [0 2 0; −2 0 0; 0 0 0], so ∂p′/∂δω = [0 500 0; −500 0 0] (a turn about +y moves the point to +x:
  // Exp(ε ŷ)·(0, 0, 2) = (2ε, 0, 2); about +x to −y: (0, −2ε, 2)).
  // ∂Π⁻¹/∂u = (0.004, 0, 0) → ∂u′/∂u = 1; likewise ∂v′/∂v = 1; ∂Π⁻¹/∂d = −Y/d lies along the ray → 0.
  const PredictionJacobians j = prediction_jacobians(k, pt, Eigen::Isometry3d::Identity());
  Eigen::Matrix<double, 2, 6> theta;
  theta << 250, 0, 0, 0, 500, 0, 0, 250, 0, -500, 0, 0;
  Eigen::Matrix<double, 2, 3> uvd;
  uvd << 1, 0, 0, 0, 1, 0;
  EXPECT_LT((j.theta - theta).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((j.uvd - uvd).cwiseAbs().maxCoeff(), 1e-12);
  // Σ_p′ = 250²·0.005² + 500²·0.001² + 0.2² = 1.5625 + 0.25 + 0.04 = 1.8525 on the diagonal, 0 off it.
  px = predict_pixel(k, pt, Eigen::Isometry3d::Identity(), noise);
  EXPECT_NEAR(px.sigma(0, 0), 1.8525, 1e-9);
  EXPECT_NEAR(px.sigma(1, 1), 1.8525, 1e-9);
  EXPECT_NEAR(px.sigma(0, 1), 0, 1e-12);
}

TEST(LocalisationPrediction, PointsBehindTheCameraAreNotInFront) {
  const StereoIntrinsics k = hand_camera();
  const PredictionNoise noise;
  // Y = (0, 0, 2); moving the camera 3 m forward leaves it 1 m behind.
  EXPECT_FALSE(predict_pixel(k, {320, 240, 50}, displacement({0, 0, -3}, Eigen::Vector3d::Zero()), noise).in_front);
  EXPECT_FALSE(predict_pixel(k, {320, 240, 0}, Eigen::Isometry3d::Identity(), noise).in_front);
  EXPECT_FALSE(predict_pixel(k, {320, 240, -4}, Eigen::Isometry3d::Identity(), noise).in_front);
}

// --- 3. The share of the ellipse inside the rectangle ---

// The segment of the unit disc beyond a chord at distance h from the centre: acos h − h·√(1 − h²).
double segment_area(double h) { return std::acos(h) - h * std::sqrt(1 - h * h); }

double polygon_area(std::vector<Eigen::Vector2d> polygon, bool reversed = false) {
  if (reversed) std::reverse(polygon.begin(), polygon.end());
  return unit_disc_polygon_area(polygon);
}

TEST(EllipseShare, DiscPolygonAreaClosedForms) {
  // Vertices exactly on the circle: the inscribed square (area 2) and hexagon (3√3/2).
  EXPECT_NEAR(polygon_area({{1, 0}, {0, 1}, {-1, 0}, {0, -1}}), 2, 1e-12);
  std::vector<Eigen::Vector2d> hexagon;
  for (int i = 0; i < 6; ++i) hexagon.emplace_back(std::cos(i * kPi / 3), std::sin(i * kPi / 3));
  EXPECT_NEAR(polygon_area(hexagon), 3 * std::sqrt(3.0) / 2, 1e-12);
  EXPECT_NEAR(polygon_area(hexagon, true), 3 * std::sqrt(3.0) / 2, 1e-12);
  // Inside, tangent on four sides, containing, disjoint.
  EXPECT_NEAR(polygon_area({{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}}), 1, 1e-12);
  EXPECT_NEAR(polygon_area({{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}), kPi, 1e-12);
  EXPECT_NEAR(polygon_area({{-7, -9}, {30, -2}, {3, 40}}), kPi, 1e-12);
  EXPECT_NEAR(polygon_area({{2, 2}, {5, 2}, {3, 7}}), 0, 1e-12);
  // The origin a vertex: a right angle gives a quarter disc; the origin outside, vertices on the circle: the
  // triangle (1, 0), (2, 2), (0, 1) meets the disc in the segment beyond the chord (1, 0)–(0, 1), π/4 − ½.
  EXPECT_NEAR(polygon_area({{0, 0}, {5, 0}, {5, 5}, {0, 5}}), kPi / 4, 1e-12);
  EXPECT_NEAR(polygon_area({{1, 0}, {2, 2}, {0, 1}}), kPi / 4 - 0.5, 1e-12);
  EXPECT_NEAR(polygon_area({{1, 0}, {2, 2}, {0, 1}}, true), kPi / 4 - 0.5, 1e-12);
  // A half-plane x ≥ h (a big square with one edge on x = h), the origin inside for h < 0, outside for h > 0,
  // through near-tangency.
  for (const double h : {-0.999999999, -0.9, -0.3, 0.0, 0.4, 0.99, 1 - 1e-9, 1 - 1e-12}) {
    const std::vector<Eigen::Vector2d> half = {{h, -50}, {60, -50}, {60, 50}, {h, 50}};
    EXPECT_NEAR(polygon_area(half), segment_area(h), 1e-12) << h;
    EXPECT_NEAR(polygon_area(half, true), segment_area(h), 1e-12) << h;
  }
  EXPECT_EQ(polygon_area({{1, -50}, {60, -50}, {60, 50}, {1, 50}}), 0);
  EXPECT_EQ(polygon_area({{1 + 1e-12, -50}, {60, -50}, {60, 50}, {1 + 1e-12, 50}}), 0);
  // A strip |y| ≤ ½ through the centre, long edges crossing the circle: 2·(π/2·... ) = π − 2·segment(½).
  EXPECT_NEAR(polygon_area({{-3, -0.5}, {3, -0.5}, {3, 0.5}, {-3, 0.5}}), kPi - 2 * segment_area(0.5), 1e-12);
  // Degenerate input.
  EXPECT_EQ(polygon_area({{0, 0}, {1, 1}}), 0);
  EXPECT_NEAR(polygon_area({{0.1, 0.1}, {0.1, 0.1}, {0.1, 0.1}}), 0, 1e-15);
}

TEST(EllipseShare, DiscPolygonAreaAgainstMonteCarloForRandomTriangles) {
  // Random triangles around the disc (many with the origin outside, some with vertices on the circle),
  // against 4·10⁵ points uniform in the disc each: ±0.01·π is over 10 standard errors.
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector2d> tri;
    for (int i = 0; i < 3; ++i) {
      const double phi = uniform(rng, 0, 2 * kPi);
      const double r = i == 0 && trial % 2 == 0 ? 1.0 : uniform(rng, 0.2, 2.5);
      tri.emplace_back(r * std::cos(phi), r * std::sin(phi));
    }
    const double exact = polygon_area(tri);
    std::mt19937_64 mc(1000 + trial);
    std::uniform_real_distribution<double> unit(0, 1);
    int inside = 0;
    const int n = 400000;
    for (int i = 0; i < n; ++i) {
      const double r = std::sqrt(unit(mc)), phi = 2 * kPi * unit(mc);
      const Eigen::Vector2d q(r * std::cos(phi), r * std::sin(phi));
      bool in = true;
      double orient = 0;
      for (int e = 0; e < 3; ++e) {
        const Eigen::Vector2d a = tri[e], b = tri[(e + 1) % 3];
        const double c = (b - a).x() * (q - a).y() - (b - a).y() * (q - a).x();
        if (orient == 0) orient = c;
        if (c * orient < 0) in = false;
      }
      inside += in ? 1 : 0;
    }
    EXPECT_NEAR(exact / kPi, static_cast<double>(inside) / n, 0.01) << "trial " << trial;
  }
}

TEST(EllipseShare, HandCases) {
  const double x_min = -0.5, x_max = 639.5, y_min = -0.5, y_max = 479.5;
  const auto share = [&](const Eigen::Vector2d& m, const Eigen::Matrix2d& s) {
    return ellipse_share_in_rectangle(m, s, kEllipse90, x_min, x_max, y_min, y_max);
  };
  Eigen::Matrix2d rotated;
  rotated << 9, 4, 4, 3;  // positive definite, correlated
  const Eigen::Matrix2d axis = Eigen::Vector2d(4, 1).asDiagonal();
  // Far inside, far outside (beyond one edge, and beyond a corner only: the box test per edge still says 0).
  EXPECT_EQ(share({320, 240}, rotated), 1.0);
  EXPECT_EQ(share({320, 240}, axis), 1.0);
  EXPECT_EQ(share({-200, 240}, rotated), 0.0);
  EXPECT_EQ(share({900, 900}, axis), 0.0);
  EXPECT_EQ(share({320, -40}, axis), 0.0);
  // Centred exactly on an edge, much smaller than the rectangle: ½ — any line through the centre halves an
  // ellipse, so the correlated one too.
  for (const Eigen::Vector2d& m :
       std::array<Eigen::Vector2d, 4>{Eigen::Vector2d(x_min, 200), Eigen::Vector2d(x_max, 31),
                                      Eigen::Vector2d(400, y_min), Eigen::Vector2d(17, y_max)}) {
    EXPECT_NEAR(share(m, axis), 0.5, 1e-9) << m.transpose();
    EXPECT_NEAR(share(m, rotated), 0.5, 1e-9) << m.transpose();
  }
  // Centred exactly on a corner, axis-aligned: ¼ (this takes the polygon path: two edges cross the ellipse).
  for (const Eigen::Vector2d& m :
       std::array<Eigen::Vector2d, 4>{Eigen::Vector2d(x_min, y_min), Eigen::Vector2d(x_max, y_min),
                                      Eigen::Vector2d(x_max, y_max), Eigen::Vector2d(x_min, y_max)}) {
    EXPECT_NEAR(share(m, axis), 0.25, 1e-9) << m.transpose();
    EXPECT_NEAR(share(m, Eigen::Matrix2d::Identity() * 30), 0.25, 1e-9) << m.transpose();
  }
  // One edge crossed at a known depth: circle of radius √(s·4) = 2·√s about (x_min + √s, 200): h = ½.
  EXPECT_NEAR(share({x_min + std::sqrt(kEllipse90), 200}, Eigen::Matrix2d::Identity() * 4), 1 - segment_area(0.5) / kPi,
              1e-12);
  // A circle centred in a square that it overhangs on all four sides: edges at h = 0.8, corners at 0.8·√2 > 1
  // outside the disc, so the four segments beyond the edges are disjoint: share 1 − 4·segment(0.8)/π.
  const double r = std::sqrt(kEllipse90);
  EXPECT_NEAR(
      ellipse_share_in_rectangle({0, 0}, Eigen::Matrix2d::Identity(), kEllipse90, -0.8 * r, 0.8 * r, -0.8 * r, 0.8 * r),
      1 - 4 * segment_area(0.8) / kPi, 1e-12);
  // Degenerate arguments.
  EXPECT_EQ(ellipse_share_in_rectangle({0, 0}, axis, kEllipse90, 1, 1, 0, 5), 0.0);
  EXPECT_EQ(ellipse_share_in_rectangle({0, 0}, Eigen::Matrix2d::Zero(), kEllipse90, -1, 1, -1, 1), 1.0);
  EXPECT_NEAR(ellipse_share_in_rectangle({1, 0}, Eigen::Matrix2d::Zero(), kEllipse90, -1, 1, -1, 1), 0.5, 1e-9);
  Eigen::Matrix2d indefinite;
  indefinite << 1, 3, 3, 1;
  EXPECT_EQ(share({320, 0}, indefinite), 0.0);
  EXPECT_EQ(share({std::nan(""), 0}, axis), 0.0);
  EXPECT_EQ(share({320, 240}, Eigen::Matrix2d::Identity() * HUGE_VAL), 0.0);
  // Infinite bounds: a quadrant and a half-plane.
  const double inf = HUGE_VAL;
  EXPECT_NEAR(ellipse_share_in_rectangle({10, 10}, axis, kEllipse90, -inf, 10, -inf, 10), 0.25, 1e-9);
  EXPECT_NEAR(ellipse_share_in_rectangle({0, 3}, rotated, kEllipse90, 0, inf, -inf, inf), 0.5, 1e-9);
  EXPECT_EQ(ellipse_share_in_rectangle({0, 3}, rotated, kEllipse90, -inf, inf, -inf, inf), 1.0);
  // A tiny, correlated ellipse (ρ = 0.9) centred on a corner, the rectangle's far corners ~10⁶ ellipse radii out.
  // The share of an elliptically symmetric set in a quadrant at its centre is ¼ + asin(ρ)/(2π) (map the ellipse to
  // the disc: the quadrant becomes a wedge of angle π/2 + asin ρ), and the mirrored quadrant makes up the half.
  Eigen::Matrix2d tiny;
  tiny << 1e-8, 0.9e-8, 0.9e-8, 1e-8;
  const double q1 = share({x_min, y_min}, tiny);
  const double q2 = ellipse_share_in_rectangle({x_min, y_min}, tiny, kEllipse90, x_min, x_max, y_min - 1000, y_min);
  EXPECT_NEAR(q1, 0.25 + std::asin(0.9) / (2 * kPi), 1e-9);
  EXPECT_NEAR(q1 + q2, 0.5, 1e-9);
}

TEST(EllipseShare, AgreesWithMonteCarloForEllipsesStraddlingEdgesAndCorners) {
  const double x_min = -0.5, x_max = 639.5, y_min = -0.5, y_max = 479.5;
  const std::array<Eigen::Vector2d, 4> corners = {Eigen::Vector2d(x_min, y_min), Eigen::Vector2d(x_max, y_min),
                                                  Eigen::Vector2d(x_max, y_max), Eigen::Vector2d(x_min, y_max)};
  std::mt19937_64 rng(314159);
  int non_trivial = 0;
  const int cases = 36;
  for (int trial = 0; trial < cases; ++trial) {
    // Axis standard deviations σ1 ≥ σ2 (elongation up to 50:1), any orientation.
    const int kind = trial % 3;
    const double s1 = kind == 2 ? uniform(rng, 150, 500) : std::exp(uniform(rng, std::log(0.5), std::log(80.0)));
    const double s2 = s1 * std::exp(uniform(rng, std::log(0.02), 0.0));
    const double angle = uniform(rng, 0, kPi);
    const Eigen::Matrix2d rot = Eigen::Rotation2Dd(angle).toRotationMatrix();
    const Eigen::Matrix2d sigma = rot * Eigen::Vector2d(s1 * s1, s2 * s2).asDiagonal() * rot.transpose();
    const double hx = std::sqrt(kEllipse90 * sigma(0, 0)), hy = std::sqrt(kEllipse90 * sigma(1, 1));
    Eigen::Vector2d mean;
    if (kind == 0) {  // about a corner
      mean = corners[trial % 4] + Eigen::Vector2d(uniform(rng, -1, 1) * hx, uniform(rng, -1, 1) * hy);
    } else if (kind == 1) {  // about an edge
      const int edge = (trial / 3) % 4;
      mean = edge < 2 ? Eigen::Vector2d(edge == 0 ? x_min : x_max, uniform(rng, y_min, y_max))
                      : Eigen::Vector2d(uniform(rng, x_min, x_max), edge == 2 ? y_min : y_max);
      mean += Eigen::Vector2d(uniform(rng, -1, 1) * hx, uniform(rng, -1, 1) * hy);
    } else {  // large: several edges at once
      mean = Eigen::Vector2d(uniform(rng, -200, 840), uniform(rng, -200, 680));
    }
    const double exact = ellipse_share_in_rectangle(mean, sigma, kEllipse90, x_min, x_max, y_min, y_max);

    // 10⁶ points uniform in the ellipse: uniform in the unit disc, mapped by mean + √s·rot·diag(σ1, σ2).
    std::mt19937_64 mc(777 + trial);
    std::uniform_real_distribution<double> unit(0, 1);
    const Eigen::Matrix2d map = std::sqrt(kEllipse90) * rot * Eigen::Vector2d(s1, s2).asDiagonal();
    const int n = 1000000;
    int inside = 0;
    for (int i = 0; i < n; ++i) {
      const double r = std::sqrt(unit(mc)), phi = 2 * kPi * unit(mc);
      const Eigen::Vector2d x = mean + map * Eigen::Vector2d(r * std::cos(phi), r * std::sin(phi));
      inside += x.x() >= x_min && x.x() <= x_max && x.y() >= y_min && x.y() <= y_max ? 1 : 0;
    }
    const double mc_share = static_cast<double>(inside) / n;
    EXPECT_NEAR(exact, mc_share, 0.005) << "trial " << trial << " mean " << mean.transpose() << " σ " << s1 << ", "
                                        << s2 << " angle " << angle;
    if (mc_share > 0.02 && mc_share < 0.98) ++non_trivial;
  }
  EXPECT_GE(non_trivial, cases * 2 / 3);
}

// --- 4. The 90 % constant ---

TEST(EllipseShare, NinetyPercentOfGaussianSamplesFallInsideTheS4605Ellipse) {
  std::mt19937_64 rng(4605);
  std::vector<Eigen::Matrix2d> sigmas;
  // Two predicted covariances and two arbitrary ones.
  const StereoIntrinsics k = test_camera();
  sigmas.push_back(predict_pixel(k, {50, 400, 6}, displacement({0.06, 0, 0.02}, {0, 0.1, 0}), PredictionNoise{}).sigma);
  sigmas.push_back(
      predict_pixel(k, {600, 30, 40}, displacement({0, -0.05, 0.03}, {0.07, 0, 0.05}), PredictionNoise{}).sigma);
  Eigen::Matrix2d a;
  a << 25, -12, -12, 7;
  sigmas.push_back(a);
  a << 0.01, 0.002, 0.002, 3;
  sigmas.push_back(a);
  std::normal_distribution<double> normal;
  for (const Eigen::Matrix2d& sigma : sigmas) {
    const Eigen::Matrix2d l = sigma.llt().matrixL();
    const Eigen::Matrix2d inv = sigma.inverse();
    const int n = 400000;
    int inside = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d x = l * Eigen::Vector2d(normal(rng), normal(rng));
      inside += x.dot(inv * x) <= kEllipse90 ? 1 : 0;
    }
    EXPECT_NEAR(static_cast<double>(inside) / n, 0.90, 0.003) << sigma;
  }
}

// --- 5. The visible-point count ---

TEST(LocalisationPrediction, VisibleCountIsPredictPixelAndShareAppliedPerPoint) {
  const StereoIntrinsics k = test_camera();
  std::mt19937_64 rng(2718);
  std::vector<TrackedPoint> points;
  for (int i = 0; i < 300; ++i)
    points.push_back({uniform(rng, -0.5, 639.5), uniform(rng, -0.5, 479.5), uniform(rng, 0.5, 60)});
  int straddling = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d p =
        displacement(uniform(rng, 0, 0.5) * random_unit(rng), uniform(rng, 0, 0.6) * random_unit(rng));
    for (const PredictionNoise& noise : {PredictionNoise{}, correlated_noise()}) {
      std::vector<std::uint8_t> counted(points.size());
      const int n = predicted_visible_count(k, points, p, noise, kDefaultShareThreshold, counted);
      int expected = 0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const PredictedPixel px = predict_pixel(k, points[i], p, noise);
        const double share =
            px.in_front ? ellipse_share_in_rectangle(px.mean, px.sigma, kEllipse90, -0.5, 639.5, -0.5, 479.5) : 0;
        const bool visible = px.in_front && share > kDefaultShareThreshold;
        EXPECT_EQ(counted[i], visible ? 1 : 0) << "trial " << trial << " point " << i;
        expected += visible ? 1 : 0;
        if (share > 0 && share < 1) ++straddling;
      }
      EXPECT_EQ(n, expected);
    }
  }
  EXPECT_GT(straddling, 20);
}

TEST(LocalisationPrediction, VisibleCountNearTheCentreUnderIdentityAndAfterTurningAway) {
  const StereoIntrinsics k = test_camera();
  std::mt19937_64 rng(5);
  std::vector<TrackedPoint> points;
  for (int i = 0; i < 40; ++i)
    points.push_back(
        {k.cx + uniform(rng, 10, 60) * (i % 2 ? 1 : -1), k.cy + uniform(rng, -60, 60), uniform(rng, 4, 40)});
  const PredictionNoise noise;
  std::vector<std::uint8_t> counted(points.size(), 7);
  EXPECT_EQ(predicted_visible_count(k, points, Eigen::Isometry3d::Identity(), noise, kDefaultShareThreshold, counted),
            40);
  EXPECT_TRUE(std::all_of(counted.begin(), counted.end(), [](std::uint8_t c) { return c == 1; }));
  // A small motion keeps them all.
  EXPECT_EQ(predicted_visible_count(k, points, displacement({0.03, 0.01, -0.05}, {0.0, 0.05, 0.02}), noise), 40);
  // The camera turns 90° about its y axis: R_y(90°)·(x, y, z) = (z, y, −x). Half the points (x > 0) go behind;
  // the others sit at z′ = −x, |x| ≤ 60·b/d, and project to |u′ − cx| = fx·z/|x| ≥ 520²/60 ≈ 4500 px.
  EXPECT_EQ(predicted_visible_count(k, points, displacement(Eigen::Vector3d::Zero(), {0, kPi / 2, 0}), noise,
                                    kDefaultShareThreshold, counted),
            0);
  EXPECT_TRUE(std::all_of(counted.begin(), counted.end(), [](std::uint8_t c) { return c == 0; }));
  EXPECT_EQ(predicted_visible_count(k, points, displacement(Eigen::Vector3d::Zero(), {0, -kPi / 2, 0}), noise), 0);
  // Turning right round puts every point behind the camera.
  EXPECT_EQ(predicted_visible_count(k, points, displacement(Eigen::Vector3d::Zero(), {0, kPi, 0}), noise), 0);
  for (const TrackedPoint& p : points)
    EXPECT_FALSE(predict_pixel(k, p, displacement(Eigen::Vector3d::Zero(), {0, kPi, 0}), noise).in_front);
  // An empty set, and a `counted` of the wrong size.
  EXPECT_EQ(predicted_visible_count(k, {}, Eigen::Isometry3d::Identity(), noise), 0);
  std::vector<std::uint8_t> short_counted(3);
  EXPECT_THROW(predicted_visible_count(k, points, Eigen::Isometry3d::Identity(), noise, 0.5, short_counted),
               std::invalid_argument);
}

// No displacement noise and σ_u = σ_v = σ_d = σ.
PredictionNoise pixel_noise_only(double sigma) {
  PredictionNoise noise;
  noise.sigma_theta.setZero();
  noise.sigma_uvd = Eigen::Matrix3d::Identity() * sigma * sigma;
  return noise;
}

TEST(LocalisationPrediction, VisibleCountAtTheImageBorder) {
  const StereoIntrinsics k = test_camera();
  // No displacement noise and σ_u = σ_v = σ_d = σ: under the identity, ∂p′/∂(u, v) = I and ∂p′/∂d = 0 (d moves Y
  // along its ray), so Σ_p′ = σ²·I: the 90 % ellipse is a circle of radius √s·σ ≈ 2.15·σ about (u, v).
  const double sigma = 0.3;
  const PredictionNoise noise = pixel_noise_only(sigma);
  const double left = -0.5, right = k.width - 0.5, top = -0.5, bottom = k.height - 0.5;
  const double d = 20;
  // 3σ inside an edge: the whole circle is inside (share 1); 3σ outside: none of it.
  const std::vector<TrackedPoint> inside = {
      {left + 3 * sigma, 200, d}, {right - 3 * sigma, 100, d}, {300, top + 3 * sigma, d}, {20, bottom - 3 * sigma, d}};
  const std::vector<TrackedPoint> outside = {
      {left - 3 * sigma, 200, d}, {right + 3 * sigma, 100, d}, {300, top - 3 * sigma, d}, {20, bottom + 3 * sigma, d}};
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
  EXPECT_EQ(predicted_visible_count(k, inside, identity, noise), 4);
  EXPECT_EQ(predicted_visible_count(k, outside, identity, noise), 0);
  // 1σ inside: h = 1/√s ≈ 0.466, share 1 − (acos h − h√(1 − h²))/π ≈ 0.785: counted at 0.5, not at 0.9.
  // 1σ outside: ≈ 0.215, not counted.
  const TrackedPoint one_in{left + sigma, 240, d}, one_out{left - sigma, 240, d};
  const double h = 1 / std::sqrt(kEllipse90);
  const double expected = 1 - segment_area(h) / kPi;
  const PredictedPixel px = predict_pixel(k, one_in, identity, noise);
  EXPECT_NEAR(px.sigma(0, 0), sigma * sigma, 1e-12);
  EXPECT_NEAR(px.sigma(0, 1), 0, 1e-12);
  EXPECT_NEAR(ellipse_share_in_rectangle(px.mean, px.sigma, kEllipse90, left, right, top, bottom), expected, 1e-9);
  EXPECT_NEAR(expected, 0.785, 0.001);
  const std::vector<TrackedPoint> one_sigma = {one_in, one_out};
  std::vector<std::uint8_t> counted(2);
  EXPECT_EQ(predicted_visible_count(k, one_sigma, identity, noise, 0.5, counted), 1);
  EXPECT_EQ(counted[0], 1);
  EXPECT_EQ(counted[1], 0);
  EXPECT_EQ(predicted_visible_count(k, one_sigma, identity, noise, 0.9), 0);
  EXPECT_EQ(predicted_visible_count(k, inside, identity, noise, 0.9), 4);
  // Exactly on the border: share ½ (to rounding), so it counts for a threshold of 0.4 and not for 0.6.
  const std::vector<TrackedPoint> on_border = {{left, 240, d}, {320, bottom, d}};
  for (const TrackedPoint& p : on_border) {
    const PredictedPixel b = predict_pixel(k, p, identity, noise);
    EXPECT_NEAR(ellipse_share_in_rectangle(b.mean, b.sigma, kEllipse90, left, right, top, bottom), 0.5, 1e-9);
  }
  EXPECT_EQ(predicted_visible_count(k, on_border, identity, noise, 0.4), 2);
  EXPECT_EQ(predicted_visible_count(k, on_border, identity, noise, 0.6), 0);
}

TEST(LocalisationPrediction, VisibleCountLeavesOutTheDetectorsBorder) {
  // With a border b the image of eq. 10 is [b − ½, W − ½ − b] × [b − ½, H − ½ − b]: the same four points 3σ inside
  // and 3σ outside, now of the shrunken rectangle, and a point 10 px inside the full image that a border of 31 px
  // leaves out.
  StereoIntrinsics k = test_camera();
  k.border = 31;
  const double sigma = 0.3;
  const PredictionNoise noise = pixel_noise_only(sigma);
  const double left = k.border - 0.5, right = k.width - 0.5 - k.border, top = k.border - 0.5,
               bottom = k.height - 0.5 - k.border;
  const double d = 20;
  const std::vector<TrackedPoint> inside = {
      {left + 3 * sigma, 200, d}, {right - 3 * sigma, 100, d}, {300, top + 3 * sigma, d}, {40, bottom - 3 * sigma, d}};
  const std::vector<TrackedPoint> outside = {
      {left - 3 * sigma, 200, d}, {right + 3 * sigma, 100, d}, {300, top - 3 * sigma, d}, {40, bottom + 3 * sigma, d}};
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
  EXPECT_EQ(predicted_visible_count(k, inside, identity, noise), 4);
  EXPECT_EQ(predicted_visible_count(k, outside, identity, noise), 0);
  const std::vector<TrackedPoint> near_the_edge = {{10, 240, d}};
  EXPECT_EQ(predicted_visible_count(k, near_the_edge, identity, noise), 0);
  k.border = 0;
  EXPECT_EQ(predicted_visible_count(k, near_the_edge, identity, noise), 1);
  EXPECT_EQ(predicted_visible_count(k, outside, identity, noise), 4);
}

TEST(LocalisationPrediction, VisibleCountLeavesOutWhatTheStereoPairCannotMeasure) {
  // The hand camera (fx·b = 100 px·m): a point at the image centre 2 m ahead (d = 50 px). Driving 1 m towards it
  // doubles its disparity to 100 px (z′ = 1 m); backing 3 m off brings it to 20 px (z′ = 5 m). Either way it stays
  // at the centre of the image, so only the stereo range can drop it.
  StereoIntrinsics k = hand_camera();
  const PredictionNoise noise = pixel_noise_only(0.2);
  const std::vector<TrackedPoint> centre = {{320, 240, 50}};
  const Eigen::Isometry3d forward = displacement({0, 0, -1.0}, Eigen::Vector3d::Zero());
  const Eigen::Isometry3d backward = displacement({0, 0, 3.0}, Eigen::Vector3d::Zero());
  // The paper's eq. 10 (no stereo range): both in the image.
  EXPECT_EQ(predicted_visible_count(k, centre, forward, noise), 1);
  EXPECT_EQ(predicted_visible_count(k, centre, backward, noise), 1);
  k.max_usable_disparity = 99;
  EXPECT_EQ(predicted_visible_count(k, centre, forward, noise), 0);
  k.max_usable_disparity = 101;
  EXPECT_EQ(predicted_visible_count(k, centre, forward, noise), 1);
  k.min_usable_disparity = 21;
  EXPECT_EQ(predicted_visible_count(k, centre, backward, noise), 0);
  k.min_usable_disparity = 19;
  EXPECT_EQ(predicted_visible_count(k, centre, backward, noise), 1);
  // The right image: a point at u = 200 with d = 50, unmoved, has its right pixel at 200 − 50 = 150: a right
  // margin of 151 drops it, 149 keeps it.
  const std::vector<TrackedPoint> left_side = {{200, 240, 50}};
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
  k.right_image_margin = 151;
  EXPECT_EQ(predicted_visible_count(k, left_side, identity, noise), 0);
  k.right_image_margin = 149;
  EXPECT_EQ(predicted_visible_count(k, left_side, identity, noise), 1);
}

}  // namespace
}  // namespace vantage::planners
