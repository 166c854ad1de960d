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
// when the share of the ellipse's area inside the image rectangle [−½ + b, W − ½ − b] × [−½ + b, H − ½ − b] is
// above s_proba (b: StereoIntrinsics::border, 0 for the paper's whole image).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <span>

namespace vantage::planners {

struct StereoIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // px
  double baseline = 0;                     // m
  int width = 0, height = 0;               // px
  // The band along the image's edges where the odometry cannot use a point (its corner detector's border):
  // the image of eq. 10 is the rectangle inside it.
  double border = 0;                       // px
  // Ours: the disparities the stereo odometry can still measure (the paper's eq. 10 looks at the left image alone).
  // A point whose predicted disparity fx·b/z′ (at the mean of its prediction) lies outside [min_usable_disparity,
  // max_usable_disparity], or whose right-image pixel u′ − fx·b/z′ falls below right_image_margin (the matcher's
  // window must fit), gets no disparity in that frame, so the odometry drops it as it drops one that leaves the
  // image. The defaults (0, ∞, −∞) check nothing.
  double min_usable_disparity = 0;                                       // px: fx·b / the deepest usable depth
  double max_usable_disparity = std::numeric_limits<double>::infinity();  // px: fx·b / the nearest matched depth
  double right_image_margin = -std::numeric_limits<double>::infinity();  // px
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
  bool in_front = false;  // z′ > 0; mean, sigma and depth are meaningless otherwise
  double depth = 0;       // z′
};

// p′ and Σ_p′ of one point under the displacement `camera_displacement` (current camera frame → future one).
// in_front is false (and nothing else is computed) when d ≤ 0 or z′ ≤ 0.
PredictedPixel predict_pixel(const StereoIntrinsics& k, const TrackedPoint& p, const Eigen::Isometry3d& camera_displacement,
                             const PredictionNoise& noise);

// The analytic Jacobians at Θ = 0: ∂p′/∂Θ (2×6, Θ = (δt, δω)) and ∂p′/∂(u, v, d) (2×3). Exposed for the tests.
// Meaningful only when d > 0 and z′ > 0.
struct PredictionJacobians {
  Eigen::Matrix<double, 2, 6> theta;
  Eigen::Matrix<double, 2, 3> uvd;
};
PredictionJacobians prediction_jacobians(const StereoIntrinsics& k, const TrackedPoint& p,
                                         const Eigen::Isometry3d& camera_displacement);

// The share of the ellipse (x − mean)ᵀ sigma⁻¹ (x − mean) ≤ s inside the rectangle [x_min, x_max] × [y_min, y_max],
// exact (the unit disc intersected with the rectangle's affine image, a convex polygon). sigma must be positive
// definite (its off-diagonal entries are averaged). Exact shortcuts, before the polygon: the ellipse's bounding box
// (half-widths √(s·σxx), √(s·σyy)) inside the rectangle gives 1, beyond one of its edges 0, and crossing only one
// edge the circular-segment formula. Bounds may be infinite. Edge cases: an empty rectangle (x_min ≥ x_max or
// y_min ≥ y_max), a NaN anywhere, an infinite mean, sigma or s, or an indefinite sigma give 0; a singular positive semi-definite sigma (a zero matrix included) is
// regularised by 1e-12·max(σxx, σyy) + 1e-30 on the diagonal (a point exactly on an edge then gives ½); s ≤ 0 gives
// 1 when the mean is in the closed rectangle, else 0.
double ellipse_share_in_rectangle(const Eigen::Vector2d& mean, const Eigen::Matrix2d& sigma, double s, double x_min,
                                  double x_max, double y_min, double y_max);

// The area of the unit disc (centre 0, radius 1) intersected with a simple polygon (convex for the ellipse share;
// either orientation): the sum over the edges (a, b) of the signed area of disc ∩ triangle(0, a, b), where the
// parts of the edge inside the disc contribute triangle area and those outside the sector ½·angle. Exposed for the
// tests; fewer than three vertices give 0.
double unit_disc_polygon_area(std::span<const Eigen::Vector2d> polygon);

// N of eq. 10: the points whose predicted 90 % ellipse lies more than `share_threshold` inside the image
// [−½ + b, W − ½ − b] × [−½ + b, H − ½ − b] (b = k.border; s = kEllipse90); only points in front (d > 0 and z′ > 0)
// and, at their predicted pixel and depth, within the stereo pair's disparities (StereoIntrinsics) count.
// `counted` (optional; when given, its size must be points.size(), else std::invalid_argument) receives 1 per
// counted point, 0 otherwise.
// Allocates nothing.
int predicted_visible_count(const StereoIntrinsics& k, std::span<const TrackedPoint> points,
                            const Eigen::Isometry3d& camera_displacement, const PredictionNoise& noise,
                            double share_threshold = kDefaultShareThreshold, std::span<std::uint8_t> counted = {});

}  // namespace vantage::planners
