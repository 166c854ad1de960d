#include "engine/camera.h"

#include "engine/error.h"
#include "engine/thread_scratch.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

namespace vantage {

namespace {

// What the ray casters can represent: pixel rays are float directions ((i − cx)/fx, (j − cy)/fy, 1). Beyond
// 1e6 px a pixel's step in direction (1e-6) nears float's resolution (6e-8) and neighbouring pixels merge; a
// slope beyond 1e4 (a half field of view past 89.99°) is no lens, and Embree refuses rays far beyond it.
constexpr double kMaxFocal = 1e6, kMaxSlope = 1e4;

}  // namespace

void Camera::validate(const std::string& source) const {
  auto need = [&](bool ok, const char* field, double value, const char* expected) {
    if (!ok) throw InputError(source, 0, field, quote_number(value), expected);
  };
  constexpr int kMaxSide = 16384;
  need(width >= 1 && width <= kMaxSide, "width", width, "an image width of 1 to 16384 pixels");
  need(height >= 1 && height <= kMaxSide, "height", height, "an image height of 1 to 16384 pixels");
  need(std::isfinite(fx) && fx > 0, "fx", fx, "a finite positive focal length in pixels");
  need(std::isfinite(fy) && fy > 0, "fy", fy, "a finite positive focal length in pixels");
  need(std::isfinite(cx), "cx", cx, "a finite principal point");
  need(std::isfinite(cy), "cy", cy, "a finite principal point");
  need(fx <= kMaxFocal, "fx", fx, "a focal length of at most 1e6 pixels");
  need(fy <= kMaxFocal, "fy", fy, "a focal length of at most 1e6 pixels");
  const double slope_x = std::max(std::abs(0 - cx), std::abs(width - 1 - cx)) / fx;
  const double slope_y = std::max(std::abs(0 - cy), std::abs(height - 1 - cy)) / fy;
  need(slope_x <= kMaxSlope, "fx", fx,
       "a focal length for which every pixel ray is within 89.99 deg of the optical axis (|i - cx| / fx <= 1e4)");
  need(slope_y <= kMaxSlope, "fy", fy,
       "a focal length for which every pixel ray is within 89.99 deg of the optical axis (|j - cy| / fy <= 1e4)");
  if (distorted()) validate_lens(source);
  need(std::isfinite(near) && near >= 0, "near", near, "a finite depth >= 0");
  need(!std::isnan(far) && far > near, "far", far, "a depth greater than near");
  need(std::isfinite(min_range) && min_range >= 0, "min_range", min_range, "a finite range >= 0");
  need(!std::isnan(max_range) && max_range > min_range, "max_range", max_range, "a range greater than min_range");
}

std::string distortion_model_name(DistortionModel model) {
  switch (model) {
    case DistortionModel::none: return "none";
    case DistortionModel::plumb_bob: return "plumb_bob";
    case DistortionModel::equidistant: return "equidistant";
  }
  return "unknown";
}

std::size_t distortion_coefficient_count(DistortionModel model) {
  switch (model) {
    case DistortionModel::none: return 0;
    case DistortionModel::plumb_bob: return 5;
    case DistortionModel::equidistant: return 4;
  }
  return 0;
}

namespace {

// plumb_bob's map and its Jacobian at (x, y).
Eigen::Vector2d plumb_bob(const std::array<double, 5>& c, const Eigen::Vector2d& n, Eigen::Matrix2d* jacobian) {
  const double k1 = c[0], k2 = c[1], p1 = c[2], p2 = c[3], k3 = c[4];
  const double x = n.x(), y = n.y(), r2 = x * x + y * y;
  const double a = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  if (jacobian) {
    const double g = k1 + r2 * (2 * k2 + 3 * k3 * r2);  // da/d(r²)
    *jacobian << a + 2 * g * x * x + 2 * p1 * y + 6 * p2 * x, 2 * g * x * y + 2 * p1 * x + 2 * p2 * y,
        2 * g * x * y + 2 * p1 * x + 2 * p2 * y, a + 2 * g * y * y + 6 * p1 * y + 2 * p2 * x;
  }
  return {a * x + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), a * y + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

// equidistant's θ' (θ) and dθ'/dθ.
double fisheye_theta(const std::array<double, 5>& c, double theta, double* derivative) {
  const double t2 = theta * theta;
  if (derivative) *derivative = 1 + t2 * (3 * c[0] + t2 * (5 * c[1] + t2 * (7 * c[2] + t2 * 9 * c[3])));
  return theta * (1 + t2 * (c[0] + t2 * (c[1] + t2 * (c[2] + t2 * c[3]))));
}

// The radial map's slope at radius r (for equidistant, at angle θ = r): the lens is one to one while it is > 0.
double radial_slope(DistortionModel model, const std::array<double, 5>& c, double r) {
  if (model == DistortionModel::equidistant) {
    double slope = 0;
    fisheye_theta(c, r, &slope);
    return slope;
  }
  const double s = r * r;
  return 1 + s * (3 * c[0] + s * (5 * c[1] + s * 7 * c[4]));
}

// The first radius (plumb_bob: of (x, y); equidistant: the angle θ) at which the radial map stops growing, found
// on a fine geometric scan and refined by bisection; `limit` when it grows all the way there.
double first_fold(DistortionModel model, const std::array<double, 5>& c, double limit) {
  double previous = 0;
  for (double r = 1e-3; previous < limit; r = std::min(limit, r * 1.01 + 1e-4)) {
    if (!(radial_slope(model, c, r) > 0)) {
      double lo = previous, hi = r;
      for (int step = 0; step < 200 && hi - lo > 1e-15 * hi; ++step) {
        const double mid = 0.5 * (lo + hi);
        (radial_slope(model, c, mid) > 0 ? lo : hi) = mid;
      }
      return lo;
    }
    previous = r;
    if (r == limit) break;
  }
  return limit;
}

constexpr double kHalfPi = 1.5707963267948966;

}  // namespace

Distortion::Distortion(DistortionModel model, const std::array<double, 5>& coefficients)
    : model_(model), coefficients_(coefficients) {
  // Beyond a slope of 1e4 (89.99°) there is no pixel ray (Camera::validate): a lens that grows that far is valid
  // everywhere.
  if (model_ == DistortionModel::plumb_bob) {
    const double fold = first_fold(model_, coefficients_, kMaxSlope);
    valid_radius_ = fold < kMaxSlope ? fold : std::numeric_limits<double>::infinity();
    valid_angle_ = std::atan(valid_radius_);
  } else if (model_ == DistortionModel::equidistant) {
    const double fold = first_fold(model_, coefficients_, std::atan(kMaxSlope));
    valid_angle_ = fold < std::atan(kMaxSlope) ? fold : kHalfPi;
    valid_radius_ = std::tan(valid_angle_);
    if (valid_angle_ == kHalfPi) valid_radius_ = std::numeric_limits<double>::infinity();
  }
}

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& n) const {
  switch (distortion.model()) {
    case DistortionModel::none: return n;
    case DistortionModel::plumb_bob: return plumb_bob(distortion.coefficients(), n, nullptr);
    case DistortionModel::equidistant: {
      const double r = n.norm();
      if (r == 0) return n;
      return n * (fisheye_theta(distortion.coefficients(), std::atan(r), nullptr) / r);
    }
  }
  return n;
}

std::optional<Eigen::Vector2d> Camera::project_through_lens(const Eigen::Vector3d& p) const {
  Eigen::Vector2d n(p.x() / p.z(), p.y() / p.z());
  // A point beyond the valid radius would fold back into the image under the formula, yet no pixel sees it.
  if (!(n.norm() < distortion.valid_radius())) return std::nullopt;
  n = distort(n);
  return Eigen::Vector2d(fx * n.x() + cx, fy * n.y() + cy);
}

Eigen::Vector3d Camera::distorted_ray_direction(double i, double j) const {
  const Eigen::Vector2d target((i - cx) / fx, (j - cy) / fy);
  // Converged when the residual is below a millionth of a millionth of a pixel, or where double's rounding of the
  // residual is larger than that (far from the principal point of a large image), within a few units of it.
  const double tolerance =
      std::max(1e-12 / std::max(fx, fy), 8 * std::numeric_limits<double>::epsilon() * std::max(1.0, target.norm()));
  if (distortion.model() == DistortionModel::equidistant) {
    // Radial only: solve θ'(θ) = |target| on [0, fold) for θ, then r = tan θ along the target's direction.
    const double r_d = target.norm();
    if (r_d == 0) return {0, 0, 1};
    const double fold = distortion.valid_angle();
    double theta = std::min(r_d, 0.5 * fold);
    for (int iteration = 0; iteration < 100; ++iteration) {
      double slope = 0;
      const double residual = fisheye_theta(distortion.coefficients(), theta, &slope) - r_d;
      if (std::abs(residual) <= tolerance) {
        const Eigen::Vector2d n = target * (std::tan(theta) / r_d);
        return {n.x(), n.y(), 1.0};
      }
      theta = std::clamp(theta - residual / slope, 0.5 * theta, 0.5 * (theta + fold));
    }
  } else {
    // Newton's method on the 2-D map from the distorted point itself; a step that would leave the valid radius
    // is halved back towards it.
    const double fold = distortion.valid_radius();
    Eigen::Vector2d n = target;
    if (n.norm() >= fold) n *= 0.5 * fold / n.norm();
    for (int iteration = 0; iteration < 100; ++iteration) {
      Eigen::Matrix2d jacobian;
      const Eigen::Vector2d residual = plumb_bob(distortion.coefficients(), n, &jacobian) - target;
      if (residual.lpNorm<Eigen::Infinity>() <= tolerance) return {n.x(), n.y(), 1.0};
      Eigen::Vector2d next = n - jacobian.inverse() * residual;
      for (int halving = 0; halving < 60 && !(next.norm() < fold); ++halving) next = 0.5 * (n + next);
      n = next;
    }
  }
  throw InputError("", 0, "distortion_coefficients", distortion_model_name(distortion.model()),
                   "a lens that can be inverted at pixel (" + quote_number(i) + ", " + quote_number(j) +
                       "): Newton's method found no ray within its valid radius");
}

NormalisedBounds normalised_image_bounds(const Camera& camera, double margin_px) {
  const double u_min = -0.5 - margin_px, u_max = camera.width - 0.5 + margin_px;
  const double v_min = -0.5 - margin_px, v_max = camera.height - 0.5 + margin_px;
  if (!camera.distorted())
    return {(u_min - camera.cx) / camera.fx, (u_max - camera.cx) / camera.fx, (v_min - camera.cy) / camera.fy,
            (v_max - camera.cy) / camera.fy};
  // Thousands of lens inversions: kept for the camera of the last call (views of a batch share one camera).
  struct LastBoundsTag;
  auto& last = thread_scratch<LastBoundsTag, std::optional<std::tuple<Camera, double, NormalisedBounds>>>();
  if (last && std::get<0>(*last) == camera && std::get<1>(*last) == margin_px) return std::get<2>(*last);
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  NormalisedBounds bounds{kInfinity, -kInfinity, kInfinity, -kInfinity};
  double largest_step = 0;  // between neighbouring samples, in normalised coordinates
  std::optional<Eigen::Vector3d> previous;
  auto include = [&](double u, double v) {
    const Eigen::Vector3d d = camera.ray_direction(u, v);
    if (previous) largest_step = std::max(largest_step, (d - *previous).norm());
    previous = d;
    bounds = {std::min(bounds.x_min, d.x()), std::max(bounds.x_max, d.x()), std::min(bounds.y_min, d.y()),
              std::max(bounds.y_max, d.y())};
  };
  constexpr double kStep = 0.125;
  // Along each side in turn, so that neighbouring samples are an eighth of a pixel apart.
  for (double u = u_min; u < u_max; u += kStep) include(u, v_min);
  for (double v = v_min; v < v_max; v += kStep) include(u_max, v);
  for (double u = u_max; u > u_min; u -= kStep) include(u, v_max);
  for (double v = v_max; v > v_min; v -= kStep) include(u_min, v);
  include(u_min, v_min);
  // The border curve between samples bends by far less than a pixel; eight samples' worth (a pixel) keeps it in.
  const double pad = 8 * largest_step;
  bounds = {bounds.x_min - pad, bounds.x_max + pad, bounds.y_min - pad, bounds.y_max + pad};
  last.emplace(camera, margin_px, bounds);
  return bounds;
}

void Camera::validate_lens(const std::string& source) const {
  const std::string model = distortion_model_name(distortion.model());
  for (std::size_t k = 0; k < distortion_coefficient_count(distortion.model()); ++k)
    if (!std::isfinite(distortion.coefficients()[k]))
      throw InputError(source, 0, "distortion_coefficients[" + std::to_string(k) + "]",
                       quote_number(distortion.coefficients()[k]), "a finite coefficient");
  // Every point of the image rectangle, [−½, W − ½] × [−½, H − ½], must be the image of exactly one ray within
  // the lens's valid radius: walk its border a pixel at a time (the lens maps the disc of valid rays one to one,
  // so the inside follows).
  auto check = [&](double u, double v) {
    Eigen::Vector3d ray;
    try {
      ray = distorted_ray_direction(u, v);
    } catch (const InputError&) {
      throw InputError(source, 0, "distortion_coefficients", model,
                       "a lens that maps the whole image one to one: no ray within its valid radius (" +
                           quote_number(distortion.valid_radius()) + ") reaches pixel (" + quote_number(u) + ", " +
                           quote_number(v) + ")");
    }
    if (!(std::max(std::abs(ray.x()), std::abs(ray.y())) <= kMaxSlope))
      throw InputError(source, 0, "distortion_coefficients", model,
                       "a lens whose pixel rays are within 89.99 deg of the optical axis (pixel (" + quote_number(u) +
                           ", " + quote_number(v) + ") is not)");
    // The valid radius holds the radial part; with tangential terms the map must also keep its orientation
    // (a positive Jacobian) where the image ends, or it folds there.
    if (distortion.model() == DistortionModel::plumb_bob) {
      Eigen::Matrix2d jacobian;
      plumb_bob(distortion.coefficients(), ray.head<2>(), &jacobian);
      if (!(jacobian.determinant() > 0))
        throw InputError(source, 0, "distortion_coefficients", model,
                         "a lens that maps the whole image one to one: it folds at pixel (" + quote_number(u) + ", " +
                             quote_number(v) + ")");
    }
  };
  const double u_last = width - 0.5, v_last = height - 0.5;
  for (double u = -0.5; u < u_last; u += 1) check(u, -0.5), check(u, v_last);
  for (double v = -0.5; v < v_last; v += 1) check(-0.5, v), check(u_last, v);
  check(u_last, v_last);
}

Pose pose_from_pan_tilt(const Eigen::Vector3d& position, double pan, double tilt, double roll) {
  const Eigen::Vector3d forward(std::cos(tilt) * std::cos(pan), std::cos(tilt) * std::sin(pan), -std::sin(tilt));
  // Image x axis horizontal (to the right of the view direction), image y completes the right-handed frame.
  const Eigen::Vector3d right(std::sin(pan), -std::cos(pan), 0.0);
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d rotation;
  rotation.col(0) = right;
  rotation.col(1) = down;
  rotation.col(2) = forward;
  Pose pose = Pose::Identity();
  pose.linear() = rotation * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = position;
  return pose;
}

Pose pose_looking_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target) {
  const Eigen::Vector3d d = target - position;
  const double pan = std::atan2(d.y(), d.x());
  const double tilt = -std::atan2(d.z(), std::hypot(d.x(), d.y()));
  return pose_from_pan_tilt(position, pan, tilt);
}

}  // namespace vantage
