// Paper 003's prediction of the quality of visual localisation (eqs. 1–10): how many of the points that stereo
// visual odometry tracks now will still be in the image after a predicted displacement of the camera.
//
// A tracked point is (u, v, d): its pixel in the left image and its disparity. Back-projected (eq. 1),
//   Y = Π⁻¹(u, v, d) = (b/d)·(u − cx, (v − cy)·fx/fy, fx)  (the paper's single focal length α split into fx, fy),
// moved by the displacement P = [R t; 0 1] of the camera (eq. 2: Y′ = R·Y + t, P maps the current camera frame
// to the future one), and projected (eq. 3): p′ = Π(Y′) = (fx·x′/z′ + cx, fy·y′/z′ + cy).
//
// Uncertainty (eq. 7): Σ_p′ = J_Θ Σ_Θ J_Θᵀ + J_uvd Σ_uvd J_uvdᵀ. Θ is a small perturbation of the predicted
// displacement, P(Θ) = Exp(Θ)·P with Θ = (δt, δω) (translation, then rotation vector; Exp(Θ)·Y = Exp(δω)·Y + δt),
// so J_Θ = ∂Π/∂Y′ · [I | −[Y′]×] at Θ = 0; J_uvd = ∂Π/∂Y′ · R · ∂Π⁻¹/∂(u, v, d). Both are analytic.
//
// The 90 % ellipse (x − p′)ᵀ Σ_p′⁻¹ (x − p′) ≤ s, s = 4.605 (χ², two degrees of freedom; eq. 10). A point counts
// when the share of the ellipse's area inside the image rectangle [−½, W − ½] × [−½, H − ½] is above s_proba.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <span>

namespace vantage::planners {

struct StereoIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // px
  double baseline = 0;                     // m
  int width = 0, height = 0;               // px
};

struct TrackedPoint {
  double u = 0, v = 0, d = 0;  // px; d > 0
};

// Paper 003's defaults: σ_x,y,z = 0.005 m, σ_θ = 0.001 rad, σ_u = σ_v = 0.2 px, σ_d = 0.4 px, s = 4.605,
// s_proba = 0.5.
struct PredictionNoise {
  Eigen::Matrix<double, 6, 6> sigma_theta = Eigen::Matrix<double, 6, 1>(
      0.005 * 0.005, 0.005 * 0.005, 0.005 * 0.005, 0.001 * 0.001, 0.001 * 0.001, 0.001 * 0.001).asDiagonal();
  Eigen::Matrix3d sigma_uvd = Eigen::Vector3d(0.2 * 0.2, 0.2 * 0.2, 0.4 * 0.4).asDiagonal();
};
inline constexpr double kEllipse90 = 4.605;  // χ²₂ at 0.90
inline constexpr double kDefaultShareThreshold = 0.5;

Eigen::Vector3d back_project(const StereoIntrinsics& k, const TrackedPoint& p);  // eq. 1
Eigen::Vector2d project(const StereoIntrinsics& k, const Eigen::Vector3d& y);    // eq. 3 (y.z() > 0)

struct PredictedPixel {
  Eigen::Vector2d mean;   // p′
  Eigen::Matrix2d sigma;  // Σ_p′
  bool in_front = false;  // z′ > 0; mean and sigma are meaningless otherwise
};

// p′ and Σ_p′ of one point under the displacement `camera_displacement` (current camera frame → future one).
PredictedPixel predict_pixel(const StereoIntrinsics& k, const TrackedPoint& p, const Eigen::Isometry3d& camera_displacement,
                             const PredictionNoise& noise);

// The analytic Jacobians at Θ = 0: ∂p′/∂Θ (2×6, Θ = (δt, δω)) and ∂p′/∂(u, v, d) (2×3). Exposed for the tests.
struct PredictionJacobians {
  Eigen::Matrix<double, 2, 6> theta;
  Eigen::Matrix<double, 2, 3> uvd;
};
PredictionJacobians prediction_jacobians(const StereoIntrinsics& k, const TrackedPoint& p,
                                         const Eigen::Isometry3d& camera_displacement);

// The share of the ellipse (x − mean)ᵀ sigma⁻¹ (x − mean) ≤ s inside the rectangle [x_min, x_max] × [y_min, y_max],
// exact (the unit disc intersected with the rectangle's affine image, a convex polygon). sigma must be positive
// definite.
double ellipse_share_in_rectangle(const Eigen::Vector2d& mean, const Eigen::Matrix2d& sigma, double s, double x_min,
                                  double x_max, double y_min, double y_max);

// N of eq. 10: the points whose predicted 90 % ellipse lies more than `share_threshold` inside the image.
// `counted` (optional, size points.size()) receives 1 per counted point.
int predicted_visible_count(const StereoIntrinsics& k, std::span<const TrackedPoint> points,
                            const Eigen::Isometry3d& camera_displacement, const PredictionNoise& noise,
                            double share_threshold = kDefaultShareThreshold, std::span<std::uint8_t> counted = {});

}  // namespace vantage::planners
