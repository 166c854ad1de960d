#include "planners/nbv_modelling/modelling_parameters.h"

#include "engine/error.h"
#include "engine/yaml_fields.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <numbers>

namespace vantage::planners {

namespace {

constexpr double kDeg = std::numbers::pi / 180;

class ParameterReader {
 public:
  explicit ParameterReader(std::string path) : path_(std::move(path)) {}

  ModellingParameters read() {
    std::ifstream stream(path_);
    if (!stream) throw InputError(path_, 0, "file", path_, "a readable modelling parameter file");
    YAML::Node root;
    try {
      root = YAML::Load(stream);
    } catch (const YAML::Exception& error) {
      throw InputError(path_, error.mark.line >= 0 ? error.mark.line + 1 : 0, "document", error.msg, "well-formed YAML");
    }
    ModellingParameters p;
    p.source = path_;
    if (!root || root.IsNull()) return p;
    mapping(root, "", {"grid", "start", "objective", "newuoa", "feasibility", "landmarks", "stop", "rating_camera",
                       "circle", "random", "landscape", "stereo_stride"});
    if (const YAML::Node g = root["grid"]) {
      mapping(g, "grid", {"min", "max"});
      const Eigen::Vector3d lo = vector3(g, "min", "grid.", p.grid.min());
      const Eigen::Vector3d hi = vector3(g, "max", "grid.", p.grid.max());
      if (!(lo.array() < hi.array()).all())
        throw InputError(path_, yaml_line(g), "grid", yaml_text(g), "min < max on every axis");
      p.grid = Eigen::AlignedBox3d(lo, hi);
    }
    if (const YAML::Node s = root["start"]) {
      mapping(s, "start", {"position"});
      p.start_position = vector3(s, "position", "start.", p.start_position);
    }
    if (const YAML::Node o = root["objective"]) read_objective(o, p.objective);
    if (const YAML::Node n = root["newuoa"]) {
      NewuoaParameters& q = p.newuoa;
      mapping(n, "newuoa", {"rho_beg", "rho_end", "max_evaluations", "restart_cap", "start_offsets", "concurrent"});
      number(n, "rho_beg", "newuoa.", q.rho_beg, positive, "a positive radius");
      number(n, "rho_end", "newuoa.", q.rho_end, positive, "a positive radius");
      if (n["rho_end"] && !(q.rho_end < q.rho_beg))
        throw InputError(path_, yaml_line(n["rho_end"]), "newuoa.rho_end", yaml_text(n["rho_end"]), "below newuoa.rho_beg");
      integer(n, "max_evaluations", "newuoa.", q.max_evaluations, 14, "an integer >= 14 (2n + 2 for n = 6)");
      integer(n, "restart_cap", "newuoa.", q.restart_cap, 1, "an integer >= 1");
      if (const YAML::Node offsets = n["start_offsets"]) {
        if (!offsets.IsSequence())
          throw InputError(path_, yaml_line(offsets), "newuoa.start_offsets", yaml_text(offsets), "a list of [radial, tangential, vertical]");
        q.start_offsets.clear();
        for (std::size_t i = 0; i < offsets.size(); ++i)
          q.start_offsets.push_back(as_vector3(offsets[i], "newuoa.start_offsets[" + std::to_string(i) + "]"));
      }
      if (const YAML::Node c = n["concurrent"]) {
        bool value = false;
        if (!c.IsScalar() || !YAML::convert<bool>::decode(c, value))
          throw InputError(path_, yaml_line(c), "newuoa.concurrent", yaml_text(c), "true or false");
        q.concurrent = value;
      }
    }
    if (const YAML::Node f = root["feasibility"]) {
      mapping(f, "feasibility", {"squat_camera_z", "roll_limit_deg", "object_clearance"});
      number(f, "squat_camera_z", "feasibility.", p.feasibility.squat_camera_z, positive, "a positive height (m)");
      double roll_deg = p.feasibility.roll_limit / kDeg;
      number(f, "roll_limit_deg", "feasibility.", roll_deg, [](double v) { return v >= 0 && v < 90; }, "an angle in [0, 90) degrees");
      p.feasibility.roll_limit = roll_deg * kDeg;
      number(f, "object_clearance", "feasibility.", p.feasibility.object_clearance, non_negative, "a distance >= 0 (m)");
    }
    if (const YAML::Node l = root["landmarks"]) {
      mapping(l, "landmarks", {"per_view"});
      integer(l, "per_view", "landmarks.", p.landmarks_per_view, 0, "an integer >= 0");
    }
    if (const YAML::Node s = root["stop"]) {
      mapping(s, "stop", {"unknown_fraction", "max_views", "min_change_voxels"});
      integer(s, "min_change_voxels", "stop.", p.stop_min_change, 0, "an integer >= 0");
      number(s, "unknown_fraction", "stop.", p.stop_fraction, [](double v) { return v >= 0 && v < 1; }, "a fraction in [0, 1)");
      integer(s, "max_views", "stop.", p.max_views, 1, "an integer >= 1");
    }
    if (const YAML::Node c = root["rating_camera"]) {
      mapping(c, "rating_camera", {"width", "height"});
      integer(c, "width", "rating_camera.", p.rating_width, 4, "an integer >= 4 (pixels)");
      integer(c, "height", "rating_camera.", p.rating_height, 4, "an integer >= 4 (pixels)");
    }
    if (const YAML::Node c = root["circle"]) {
      mapping(c, "circle", {"radius", "camera_z", "step_deg"});
      number(c, "radius", "circle.", p.circle_radius, positive, "a positive radius (m)");
      number(c, "camera_z", "circle.", p.circle_camera_z, positive, "a positive height (m)");
      double step_deg = p.circle_step / kDeg;
      number(c, "step_deg", "circle.", step_deg, [](double v) { return v > 0 && v <= 180; }, "an angle in (0, 180] degrees");
      p.circle_step = step_deg * kDeg;
    }
    if (const YAML::Node r = root["random"]) {
      mapping(r, "random", {"max_distance"});
      number(r, "max_distance", "random.", p.random_max_distance, positive, "a positive distance (m)");
    }
    if (const YAML::Node l = root["landscape"]) {
      mapping(l, "landscape", {"cells", "camera_z", "tilt_offsets_deg"});
      integer(l, "cells", "landscape.", p.landscape_cells, 2, "an integer >= 2");
      number(l, "camera_z", "landscape.", p.landscape_camera_z, positive, "a positive height (m)");
      if (const YAML::Node t = l["tilt_offsets_deg"]) {
        if (!t.IsSequence() || t.size() == 0)
          throw InputError(path_, yaml_line(t), "landscape.tilt_offsets_deg", yaml_text(t), "a non-empty list of angles (deg)");
        p.landscape_tilt_offsets.clear();
        for (std::size_t i = 0; i < t.size(); ++i)
          p.landscape_tilt_offsets.push_back(as_number(t[i], "landscape.tilt_offsets_deg[" + std::to_string(i) + "]") * kDeg);
      }
    }
    integer(root, "stereo_stride", "", p.stereo_stride, 1, "an integer >= 1 (pixels)");
    if (!(p.feasibility.squat_camera_z <= p.objective.camera_z.lo))
      throw InputError(path_, 0, "objective.camera_z_min", quote_number(p.objective.camera_z.lo),
                       "at least feasibility.squat_camera_z (" + quote_number(p.feasibility.squat_camera_z) + ")");
    return p;
  }

 private:
  static bool positive(double v) { return v > 0; }
  static bool non_negative(double v) { return v >= 0; }

  void read_objective(const YAML::Node& o, ObjectiveParameters& q) const {
    mapping(o, "objective", {"lambda_z", "lambda_x", "lambda_y", "lambda_d", "lambda_l", "lambda_n", "camera_z_min",
                             "camera_z_max", "tilt_min_deg", "tilt_max_deg", "roll_min_deg", "roll_max_deg", "p",
                             "d_min", "gamma", "r", "distance_form", "n_l_min", "beta", "delta", "landmark_min_px",
                             "invalid_pose_penalty"});
    for (auto [key, target] : {std::pair{"lambda_z", &q.lambda_z}, {"lambda_x", &q.lambda_x}, {"lambda_y", &q.lambda_y},
                               {"lambda_d", &q.lambda_d}, {"lambda_l", &q.lambda_l}, {"lambda_n", &q.lambda_n},
                               {"beta", &q.beta}, {"delta", &q.delta}, {"invalid_pose_penalty", &q.invalid_pose_penalty}})
      number(o, key, "objective.", *target, non_negative, "a finite number >= 0");
    interval(o, "camera_z_min", "camera_z_max", 1.0, q.camera_z);
    interval(o, "tilt_min_deg", "tilt_max_deg", kDeg, q.tilt);
    interval(o, "roll_min_deg", "roll_max_deg", kDeg, q.roll);
    integer(o, "p", "objective.", q.p, 2, "an even integer >= 2");
    if (q.p % 2 != 0) throw InputError(path_, yaml_line(o["p"]), "objective.p", yaml_text(o["p"]), "an even integer >= 2");
    number(o, "d_min", "objective.", q.d_min, non_negative, "a distance >= 0 (m)");
    number(o, "gamma", "objective.", q.gamma, positive, "a positive number (1/m)");
    number(o, "r", "objective.", q.r, positive, "a positive exponent");
    if (const YAML::Node form = o["distance_form"]) {
      const std::string text = form.IsScalar() ? form.Scalar() : yaml_text(form);
      if (text == "power_of_exp") q.distance_form = DistancePenaltyForm::power_of_exp;
      else if (text == "exp_of_power") q.distance_form = DistancePenaltyForm::exp_of_power;
      else throw InputError(path_, yaml_line(form), "objective.distance_form", text, "power_of_exp | exp_of_power");
    }
    if (q.distance_form == DistancePenaltyForm::exp_of_power) {
      const double rounded = std::round(q.r);
      if (rounded != q.r || int(rounded) % 2 != 1)
        throw InputError(path_, yaml_line(o["r"] ? o["r"] : o), "objective.r", quote_number(q.r),
                         "an odd positive integer with distance_form exp_of_power");
    }
    integer(o, "n_l_min", "objective.", q.n_l_min, 0, "an integer >= 0");
    integer(o, "landmark_min_px", "objective.", q.landmark_min_px, 1, "an integer >= 1 (pixels)");
  }

  void mapping(const YAML::Node& node, const std::string& field, std::initializer_list<const char*> keys) const {
    if (!node.IsMap()) throw InputError(path_, yaml_line(node), field.empty() ? "document" : field, yaml_text(node), "a mapping");
    for (const auto& entry : node) {
      const std::string key = entry.first.Scalar();
      if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return key == k; })) {
        std::string allowed;
        for (const char* k : keys) allowed += (allowed.empty() ? "" : " | ") + std::string(k);
        throw InputError(path_, yaml_line(entry.first), field.empty() ? key : field + "." + key, key, "one of " + allowed);
      }
    }
  }
  double as_number(const YAML::Node& node, const std::string& field) const {
    double value = 0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value) || !std::isfinite(value))
      throw InputError(path_, yaml_line(node), field, yaml_text(node), "a finite number");
    return value;
  }
  void number(const YAML::Node& parent, const char* key, const std::string& prefix, double& target,
              const std::function<bool(double)>& valid, const std::string& expected) const {
    const YAML::Node node = parent[key];
    if (!node) return;
    const double value = as_number(node, prefix + key);
    if (!valid(value)) throw InputError(path_, yaml_line(node), prefix + key, yaml_text(node), expected);
    target = value;
  }
  void integer(const YAML::Node& parent, const char* key, const std::string& prefix, int& target, int minimum,
               const std::string& expected) const {
    const YAML::Node node = parent[key];
    if (!node) return;
    long long value = 0;
    if (!node.IsScalar() || !YAML::convert<long long>::decode(node, value) || value < minimum || value > 1000000)
      throw InputError(path_, yaml_line(node), prefix + key, yaml_text(node), expected);
    target = int(value);
  }
  void interval(const YAML::Node& o, const char* lo_key, const char* hi_key, double scale, Interval& target) const {
    double lo = target.lo / scale, hi = target.hi / scale;
    number(o, lo_key, "objective.", lo, [](double) { return true; }, "");
    number(o, hi_key, "objective.", hi, [](double) { return true; }, "");
    if (!(lo < hi)) {
      const YAML::Node node = o[hi_key] ? o[hi_key] : o[lo_key];
      throw InputError(path_, yaml_line(node), std::string("objective.") + hi_key, quote_number(hi),
                       std::string("above objective.") + lo_key + " (" + quote_number(lo) + ")");
    }
    target = {lo * scale, hi * scale};
  }
  Eigen::Vector3d as_vector3(const YAML::Node& node, const std::string& field) const {
    if (!node.IsSequence() || node.size() != 3) throw InputError(path_, yaml_line(node), field, yaml_text(node), "[x, y, z]");
    return {as_number(node[0], field + "[0]"), as_number(node[1], field + "[1]"), as_number(node[2], field + "[2]")};
  }
  Eigen::Vector3d vector3(const YAML::Node& parent, const char* key, const std::string& prefix,
                          const Eigen::Vector3d& fallback) const {
    const YAML::Node node = parent[key];
    return node ? as_vector3(node, prefix + key) : fallback;
  }

  std::string path_;
};

}  // namespace

ModellingParameters load_modelling_parameters(const std::string& path) { return ParameterReader(path).read(); }

}  // namespace vantage::planners
