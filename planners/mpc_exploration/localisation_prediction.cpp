#include "planners/mpc_exploration/localisation_prediction.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vantage::planners {

namespace {

constexpr double kPi = std::numbers::pi;

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The signed area of the unit-radius sector from direction a to direction b (½·r²·angle, r = 1).
double sector(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return 0.5 * std::atan2(cross(a, b), a.dot(b)); }

// The signed area of disc ∩ triangle(0, a, b) (positive when a → b turns counter-clockwise about the origin).
// The edge's line is written t·τ + h·ν (τ its unit direction, ν = τ turned clockwise, so h = a × τ is the signed
// distance of the line from the origin); the chord of the disc on it is t ∈ [−w, w], w = √(1 − h²). The part of
// [t_a, t_b] inside the chord gives the triangle ½·h·(hi − lo); the parts before and after it give sectors. The
// distance h is taken from the endpoint nearer the origin (rounding grows with the endpoint's norm), and a sector
// from an endpoint inside the disc is skipped rather than computed from two nearly equal points.
double disc_triangle_signed_area(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double len = e.norm();
  if (!(len > 0)) return 0;
  const Eigen::Vector2d tau = e / len;
  const Eigen::Vector2d& nearer = a.squaredNorm() <= b.squaredNorm() ? a : b;
  const double h = cross(nearer, tau);
  if (!(std::abs(h) < 1)) return sector(a, b);  // the line misses the disc or touches it
  const double w = std::sqrt((1 - h) * (1 + h));
  const double ta = a.dot(tau), tb = b.dot(tau);
  const double lo = std::max(ta, -w), hi = std::min(tb, w);
  if (!(lo < hi)) return sector(a, b);  // the segment lies outside the chord
  const Eigen::Vector2d nu(tau.y(), -tau.x());
  double area = 0.5 * h * (hi - lo);
  if (lo > ta) area += sector(a, h * nu + lo * tau);
  if (hi < tb) area += sector(h * nu + hi * tau, b);
  return area;
}

// The share of the unit disc on the inner side of a line at normalised distance h from its centre (h < 0: the
// centre is outside): 1 − (acos h − h·√(1 − h²))/π, h ∈ (−1, 1).
double disc_share_inside_line(double h) {
  h = std::clamp(h, -1.0, 1.0);  // rounding may leave |h| an ulp past 1
  return 1 - (std::acos(h) - h * std::sqrt((1 - h) * (1 + h))) / kPi;
}

bool in_closed_rectangle(const Eigen::Vector2d& x, double x_min, double x_max, double y_min, double y_max) {
  return x.x() >= x_min && x.x() <= x_max && x.y() >= y_min && x.y() <= y_max;
}

using Matrix29 = Eigen::Matrix<double, 2, 9>;

// Y = Π⁻¹(u, v, d) rotated (ry = R·Y) and displaced (yp = Y′ = R·Y + t), with 1/d and 1/z′ (the hot path divides
// once each).
struct MovedPoint {
  Eigen::Vector3d ry, yp;
  double inv_d = 0, inv_z = 0;
};

MovedPoint move_point(const StereoIntrinsics& k, const TrackedPoint& p, const Eigen::Matrix3d& r,
                      const Eigen::Vector3d& t) {
  MovedPoint m;
  m.inv_d = 1 / p.d;
  const double scale = k.baseline * m.inv_d;
  const Eigen::Vector3d y(scale * (p.u - k.cx), scale * (p.v - k.cy) * k.fx / k.fy, scale * k.fx);
  m.ry = r * y;
  m.yp = m.ry + t;
  m.inv_z = 1 / m.yp.z();
  return m;
}

// ∂Π/∂Y′ = (1/z′)·diag(fx, fy)·G with G = [1 0 −x′/z′; 0 1 −y′/z′]. The rows returned are G·[I | −[Y′]× | A]:
// ∂Y′/∂Θ = [I | −[Y′]×] (Exp(Θ)·Y′ ≈ Y′ + δt + δω × Y′ = Y′ + δt − [Y′]×·δω) and A = ∂Y′/∂(u, v, d) =
// R·∂Π⁻¹/∂(u, v, d), whose columns are (b/d)·R·e_x, (b/d)·(fx/fy)·R·e_y and −R·Y/d. So ∂p′/∂(Θ, u, v, d) =
// (1/z′)·diag(fx, fy)·rows. Written out (−[Y′]× = [0 z′ −y′; −z′ 0 x′; y′ −x′ 0]) to spare the zero products.
Matrix29 jacobian_rows(const StereoIntrinsics& k, const Eigen::Matrix3d& r, const MovedPoint& m) {
  const double x = m.yp.x(), y = m.yp.y(), z = m.yp.z();
  const double a = x * m.inv_z, b = y * m.inv_z;
  const double scale = k.baseline * m.inv_d, scale_v = scale * k.fx / k.fy;
  const Eigen::Vector3d cu = scale * r.col(0), cv = scale_v * r.col(1), cd = -m.inv_d * m.ry;
  Matrix29 g;
  g << 1, 0, -a, -a * y, z + a * x, -y, cu.x() - a * cu.z(), cv.x() - a * cv.z(), cd.x() - a * cd.z(),  //
      0, 1, -b, -z - b * y, b * x, x, cu.y() - b * cu.z(), cv.y() - b * cv.z(), cd.y() - b * cd.z();
  return g;
}

// The noise of (Θ, u, v, d), with the common diagonal case (paper 003's: independent components) spotted once.
struct NoiseModel {
  const PredictionNoise& noise;
  bool diagonal = true;
  std::array<double, 9> variance{};

  explicit NoiseModel(const PredictionNoise& n) : noise(n) {
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        if (i != j && n.sigma_theta(i, j) != 0) diagonal = false;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (i != j && n.sigma_uvd(i, j) != 0) diagonal = false;
    for (int i = 0; i < 6; ++i) variance[i] = n.sigma_theta(i, i);
    for (int i = 0; i < 3; ++i) variance[6 + i] = n.sigma_uvd(i, i);
  }
};

// Σ_p′ = J_Θ Σ_Θ J_Θᵀ + J_uvd Σ_uvd J_uvdᵀ with [J_Θ | J_uvd] = (1/z′)·diag(fx, fy)·rows.
Eigen::Matrix2d pixel_covariance(const StereoIntrinsics& k, const Matrix29& rows, double inv_z, const NoiseModel& nm) {
  double q00 = 0, q01 = 0, q11 = 0;
  if (nm.diagonal) {
    for (int i = 0; i < 9; ++i) {
      const double g0 = rows(0, i), g1 = rows(1, i), vg0 = nm.variance[i] * g0;
      q00 += vg0 * g0;
      q01 += vg0 * g1;
      q11 += nm.variance[i] * g1 * g1;
    }
  } else {
    const auto jt = rows.leftCols<6>();
    const auto ju = rows.rightCols<3>();
    const Eigen::Matrix2d q = jt * nm.noise.sigma_theta * jt.transpose() + ju * nm.noise.sigma_uvd * ju.transpose();
    q00 = q(0, 0);
    q01 = 0.5 * (q(0, 1) + q(1, 0));
    q11 = q(1, 1);
  }
  const double sx = k.fx * inv_z, sy = k.fy * inv_z;
  Eigen::Matrix2d sigma;
  sigma << sx * sx * q00, sx * sy * q01, sx * sy * q01, sy * sy * q11;
  return sigma;
}

// predict_pixel with the displacement split into R and t and the noise classified.
PredictedPixel predict(const StereoIntrinsics& k, const TrackedPoint& p, const Eigen::Matrix3d& r,
                       const Eigen::Vector3d& t, const NoiseModel& nm) {
  PredictedPixel out;
  if (!(p.d > 0)) return out;
  const MovedPoint m = move_point(k, p, r, t);
  if (!(m.yp.z() > 0)) return out;
  out.in_front = true;
  out.depth = m.yp.z();
  out.mean = Eigen::Vector2d(k.fx * m.yp.x() * m.inv_z + k.cx, k.fy * m.yp.y() * m.inv_z + k.cy);
  out.sigma = pixel_covariance(k, jacobian_rows(k, r, m), m.inv_z, nm);
  return out;
}

// Whether the stereo pair measures a disparity for the predicted pixel (StereoIntrinsics' stereo range).
bool measurable_disparity(const StereoIntrinsics& k, const PredictedPixel& px) {
  const double disparity = k.fx * k.baseline / px.depth;
  return disparity >= k.min_usable_disparity && disparity <= k.max_usable_disparity &&
         px.mean.x() - disparity >= k.right_image_margin;
}

}  // namespace

Eigen::Vector3d back_project(const StereoIntrinsics& k, const TrackedPoint& p) {
  const double scale = k.baseline / p.d;
  return {scale * (p.u - k.cx), scale * (p.v - k.cy) * k.fx / k.fy, scale * k.fx};
}

Eigen::Vector2d project(const StereoIntrinsics& k, const Eigen::Vector3d& y) {
  return {k.fx * y.x() / y.z() + k.cx, k.fy * y.y() / y.z() + k.cy};
}

PredictionJacobians prediction_jacobians(const StereoIntrinsics& k, const TrackedPoint& p,
                                         const Eigen::Isometry3d& camera_displacement) {
  const Eigen::Matrix3d r = camera_displacement.linear();
  const MovedPoint m = move_point(k, p, r, camera_displacement.translation());
  const Matrix29 rows = jacobian_rows(k, r, m);
  const Eigen::Vector2d s(k.fx * m.inv_z, k.fy * m.inv_z);
  PredictionJacobians j;
  j.theta = s.asDiagonal() * rows.leftCols<6>();
  j.uvd = s.asDiagonal() * rows.rightCols<3>();
  return j;
}

PredictedPixel predict_pixel(const StereoIntrinsics& k, const TrackedPoint& p,
                             const Eigen::Isometry3d& camera_displacement, const PredictionNoise& noise) {
  return predict(k, p, camera_displacement.linear(), camera_displacement.translation(), NoiseModel(noise));
}

double unit_disc_polygon_area(std::span<const Eigen::Vector2d> polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return 0;
  double area = 0;
  for (std::size_t i = 0; i < n; ++i) area += disc_triangle_signed_area(polygon[i], polygon[(i + 1) % n]);
  return std::min(std::abs(area), kPi);
}

double ellipse_share_in_rectangle(const Eigen::Vector2d& mean, const Eigen::Matrix2d& sigma, double s, double x_min,
                                  double x_max, double y_min, double y_max) {
  if (!(x_min < x_max && y_min < y_max)) return 0;
  if (!(s > 0)) return s <= 0 && in_closed_rectangle(mean, x_min, x_max, y_min, y_max) ? 1 : 0;
  double a = sigma(0, 0), c = sigma(1, 1);
  const double b = 0.5 * (sigma(0, 1) + sigma(1, 0));
  if (!(std::isfinite(s) && std::isfinite(a) && std::isfinite(b) && std::isfinite(c))) return 0;
  if (!(a > 0 && c > 0 && a * c - b * b > 0)) {
    // Positive semi-definite up to rounding: regularise; otherwise (indefinite, NaN) nothing is inside.
    if (!(a >= 0 && c >= 0 && a * c - b * b >= -1e-12 * a * c)) return 0;
    const double eps = 1e-12 * std::max(a, c) + 1e-30;
    a += eps;
    c += eps;
    if (!(a * c - b * b > 0)) return 0;
  }
  // Each edge against the ellipse's support across it, √(s·nᵀΣn) (√(s·σxx) for the vertical edges, √(s·σyy) for
  // the horizontal ones), compared squared so that the common cases take no root: the distance of the mean inside
  // the edge over the support is the distance of the edge's image from the origin in the unit-disc frame.
  const double sa = s * a, sc = s * c;
  const std::array<double, 4> dist = {mean.x() - x_min, x_max - mean.x(), mean.y() - y_min, y_max - mean.y()};
  const std::array<double, 4> support2 = {sa, sa, sc, sc};
  int cut = 0, cut_edge = 0;
  for (int i = 0; i < 4; ++i) {
    const double d2 = dist[i] * dist[i];
    if (d2 >= support2[i]) {
      if (dist[i] >= 0) continue;  // the ellipse lies inside this edge
      return 0;                    // beyond it
    }
    if (!(d2 < support2[i])) return 0;  // NaN
    ++cut;
    cut_edge = i;
  }
  if (cut == 0) return 1;
  if (cut == 1) return std::clamp(disc_share_inside_line(dist[cut_edge] / std::sqrt(support2[cut_edge])), 0.0, 1.0);

  // x = mean + √s·L·y maps the unit disc onto the ellipse (L·Lᵀ = Σ, L lower triangular); the rectangle's corners,
  // counter-clockwise, map back to a counter-clockwise convex quadrilateral (det L > 0). An edge that does not cut
  // the ellipse may move further out without changing the intersection: those beyond twice the support are drawn
  // in to it, which keeps the quadrilateral's corners near the disc (and infinite bounds finite).
  std::array<double, 4> offset;
  for (int i = 0; i < 4; ++i) offset[i] = std::min(dist[i], 2 * std::sqrt(support2[i]));
  const double r = std::sqrt(s);
  const double l11 = std::sqrt(a), l21 = b / l11, l22 = std::sqrt(c - l21 * l21);
  const auto to_disc = [&](double dx, double dy) {
    const double y1 = dx / (r * l11);
    return Eigen::Vector2d(y1, (dy / r - l21 * y1) / l22);
  };
  const std::array<Eigen::Vector2d, 4> quad = {to_disc(-offset[0], -offset[2]), to_disc(offset[1], -offset[2]),
                                               to_disc(offset[1], offset[3]), to_disc(-offset[0], offset[3])};
  const double share = unit_disc_polygon_area(quad) / kPi;
  return share > 0 ? std::min(share, 1.0) : 0;  // NaN (an overflow) too
}

int predicted_visible_count(const StereoIntrinsics& k, std::span<const TrackedPoint> points,
                            const Eigen::Isometry3d& camera_displacement, const PredictionNoise& noise,
                            double share_threshold, std::span<std::uint8_t> counted) {
  if (!counted.empty() && counted.size() != points.size())
    throw std::invalid_argument("predicted_visible_count: counted has " + std::to_string(counted.size()) +
                                " entries for " + std::to_string(points.size()) + " points");
  const double x_min = k.border - 0.5, y_min = k.border - 0.5;
  const double x_max = k.width - 0.5 - k.border, y_max = k.height - 0.5 - k.border;
  const Eigen::Matrix3d r = camera_displacement.linear();
  const Eigen::Vector3d t = camera_displacement.translation();
  const NoiseModel nm(noise);
  int n = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const PredictedPixel px = predict(k, points[i], r, t, nm);
    const bool visible = px.in_front && measurable_disparity(k, px) &&
                         ellipse_share_in_rectangle(px.mean, px.sigma, kEllipse90, x_min, x_max, y_min, y_max) >
                             share_threshold;
    if (!counted.empty()) counted[i] = visible ? 1 : 0;
    n += visible ? 1 : 0;
  }
  return n;
}

}  // namespace vantage::planners
