#include "planners/nbv_modelling/objective.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vantage::planners::nbv_modelling {

Pose pose_from_vector(const PoseVector& v) { return pose_from_pan_tilt({v[0], v[1], v[2]}, v[3], v[4], v[5]); }

PoseVector vector_looking_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target) {
  const Eigen::Vector3d d = target - position;
  return {position.x(), position.y(), position.z(), std::atan2(d.y(), d.x()), std::atan2(-d.z(), d.head<2>().norm()), 0.0};
}

double interval_penalty(double v, const Interval& interval, int p) {
  const double alpha = 2 / (interval.hi - interval.lo);
  const double mu = (interval.hi + interval.lo) / (interval.hi - interval.lo);
  return std::pow(alpha * v - mu, p);
}

double distance_penalty(double distance_to_centre, const ObjectiveParameters& q) {
  const double x = q.gamma * (q.d_min - distance_to_centre);
  if (q.distance_form == DistancePenaltyForm::power_of_exp) return std::pow(std::exp(x), q.r);
  // r is an odd integer (checked on loading), so pow keeps the sign of x: ≈ 0 well beyond d_min, 1 at d_min.
  return std::exp(std::pow(x, q.r));
}

double landmark_penalty(int n_l, double distance_to_cp, const ObjectiveParameters& q) {
  const double shortfall = double(q.n_l_min) - double(n_l);
  if (n_l >= q.n_l_min) return q.beta * shortfall;
  return std::exp(q.delta * shortfall) + q.delta * distance_to_cp;
}

ObjectiveTerms objective_terms(const PoseVector& v, const ViewCounts& counts, std::int64_t pixel_count,
                               const Eigen::Vector3d& grid_centre, const std::vector<Eigen::Vector3d>& detected_from,
                               const ObjectiveParameters& q) {
  ObjectiveTerms t;
  const Eigen::Vector3d c(v[0], v[1], v[2]);
  t.valid = counts.status == PoseStatus::ok;
  if (t.valid) {
    t.n_up_px = counts.unknown_px;
    t.n_up = double(counts.unknown_px) / double(pixel_count);
    t.n_l = int(counts.distinct_landmarks);
  }
  t.k_cz = interval_penalty(v[2], q.camera_z, q.p);
  t.k_tilt = interval_penalty(v[4], q.tilt, q.p);
  t.k_roll = interval_penalty(v[5], q.roll, q.p);
  t.k_d = distance_penalty((c - grid_centre).norm(), q);
  double d_cp = 0;
  if (!detected_from.empty()) {
    d_cp = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : detected_from) d_cp = std::min(d_cp, (c - p).norm());
  }
  t.k_l = landmark_penalty(t.n_l, d_cp, q);
  t.f_e = q.lambda_z * t.k_cz + q.lambda_x * t.k_tilt + q.lambda_y * t.k_roll + q.lambda_d * t.k_d +
          q.lambda_l * t.k_l - q.lambda_n * t.n_up;
  if (!t.valid) t.f_e += q.invalid_pose_penalty;
  return t;
}

}  // namespace vantage::planners::nbv_modelling
