#include "robots/robot_description.h"

#include "engine/error.h"
#include "engine/yaml_fields.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <numbers>

namespace vantage::robots {

namespace {


class RobotReader {
 public:
  explicit RobotReader(std::string path) : path_(std::move(path)) {}

  RobotDescription read() {
    std::ifstream stream(path_);
    if (!stream) throw InputError(path_, 0, "file", path_, "a readable robot description file");
    YAML::Node root;
    try {
      root = YAML::Load(stream);
    } catch (const YAML::Exception& error) {
      throw InputError(path_, error.mark.line >= 0 ? error.mark.line + 1 : 0, "document", error.msg,
                       "well-formed YAML");
    }
    if (!root || !root.IsMap()) throw InputError(path_, 0, "document", "", "a robot description mapping");
    RobotDescription robot;
    const YAML::Node name = required(root, "name", "");
    robot.name = name.IsScalar() ? name.Scalar() : "";
    if (robot.name.empty()) throw InputError(path_, yaml_line(name), "name", yaml_text(name), "a robot name");

    const YAML::Node stereo = required(root, "stereo", "");
    Camera& camera = robot.stereo.camera;
    camera.width = int(number(stereo, "image_width", "stereo."));
    camera.height = int(number(stereo, "image_height", "stereo."));
    camera.fx = number(stereo, "fx", "stereo.");
    camera.fy = number(stereo, "fy", "stereo.");
    camera.cx = number(stereo, "cx", "stereo.");
    camera.cy = number(stereo, "cy", "stereo.");
    robot.stereo.baseline = positive(stereo, "baseline", "stereo.");
    robot.stereo.min_depth = positive(stereo, "min_depth", "stereo.");
    robot.stereo.max_depth = positive(stereo, "max_depth", "stereo.");
    if (!(robot.stereo.min_depth < robot.stereo.max_depth))
      throw InputError(path_, yaml_line(stereo["max_depth"]), "stereo.max_depth", yaml_text(stereo["max_depth"]),
                       "a depth above stereo.min_depth");
    robot.stereo.disparity_noise_px = number(stereo, "disparity_noise_px", "stereo.");
    if (!(robot.stereo.disparity_noise_px >= 0))
      throw InputError(path_, yaml_line(stereo["disparity_noise_px"]), "stereo.disparity_noise_px",
                       yaml_text(stereo["disparity_noise_px"]), "a non-negative noise in pixels");
    camera.near = robot.stereo.min_depth;
    camera.far = robot.stereo.max_depth;
    camera.validate(path_);

    const YAML::Node head = required(root, "head", "");
    std::tie(robot.pan_min, robot.pan_max) = degree_range(head, "pan_limits_deg", "head.");
    std::tie(robot.tilt_min, robot.tilt_max) = degree_range(head, "tilt_limits_deg", "head.");
    std::tie(robot.waist_min, robot.waist_max) = degree_range(head, "waist_limits_deg", "head.");
    const YAML::Node heights = required(head, "camera_heights", "head.");
    if (!heights.IsSequence() || heights.size() == 0)
      throw InputError(path_, yaml_line(heights), "head.camera_heights", yaml_text(heights),
                       "a non-empty list of heights (m), the walking height first");
    for (std::size_t i = 0; i < heights.size(); ++i)
      robot.camera_heights.push_back(as_number(heights[i], "head.camera_heights[" + std::to_string(i) + "]"));

    const YAML::Node body = required(root, "body", "");
    robot.body_radius = positive(body, "radius", "body.");
    robot.body_height = positive(body, "height", "body.");

    const YAML::Node recognition = required(root, "recognition", "");
    robot.recognition_min_range = number(recognition, "min_range", "recognition.");
    robot.recognition_max_range = number(recognition, "max_range", "recognition.");
    if (!(robot.recognition_min_range >= 0 && robot.recognition_min_range < robot.recognition_max_range))
      throw InputError(path_, yaml_line(recognition["max_range"]), "recognition.max_range",
                       yaml_text(recognition["max_range"]), "0 <= recognition.min_range < recognition.max_range");
    return robot;
  }

 private:
  YAML::Node required(const YAML::Node& parent, const std::string& key, const std::string& prefix) const {
    if (!parent.IsMap())
      throw InputError(path_, yaml_line(parent), prefix.empty() ? "document" : prefix.substr(0, prefix.size() - 1),
                       yaml_text(parent), "a mapping");
    YAML::Node node = parent[key];
    if (!node) throw InputError(path_, yaml_line(parent), prefix + key, "missing", "the key '" + prefix + key + "'");
    return node;
  }
  double as_number(const YAML::Node& node, const std::string& field) const {
    double value = 0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value) || !std::isfinite(value))
      throw InputError(path_, yaml_line(node), field, yaml_text(node), "a finite number");
    return value;
  }
  double number(const YAML::Node& parent, const std::string& key, const std::string& prefix) const {
    return as_number(required(parent, key, prefix), prefix + key);
  }
  double positive(const YAML::Node& parent, const std::string& key, const std::string& prefix) const {
    const double value = number(parent, key, prefix);
    if (!(value > 0)) throw InputError(path_, yaml_line(parent[key]), prefix + key, yaml_text(parent[key]), "a positive number");
    return value;
  }
  std::pair<double, double> degree_range(const YAML::Node& parent, const std::string& key,
                                         const std::string& prefix) const {
    const YAML::Node node = required(parent, key, prefix);
    if (!node.IsSequence() || node.size() != 2)
      throw InputError(path_, yaml_line(node), prefix + key, yaml_text(node), "[min_deg, max_deg]");
    const double lo = as_number(node[0], prefix + key + "[0]"), hi = as_number(node[1], prefix + key + "[1]");
    if (!(lo < hi) || lo < -180 || hi > 180)
      throw InputError(path_, yaml_line(node), prefix + key, yaml_text(node), "min < max within [-180, 180] degrees");
    return {lo * std::numbers::pi / 180, hi * std::numbers::pi / 180};
  }

  std::string path_;
};

}  // namespace

RobotDescription load_robot(const std::string& path) { return RobotReader(path).read(); }

double wrap_angle(double angle) {
  const double two_pi = 2 * std::numbers::pi;
  double wrapped = std::fmod(angle + std::numbers::pi, two_pi);
  if (wrapped < 0) wrapped += two_pi;
  return wrapped - std::numbers::pi;
}

Pose head_pose(const HeadConfiguration& c) {
  return pose_from_pan_tilt({c.x, c.y, c.z}, c.waist + c.pan, c.tilt);
}

Pose left_camera_pose(const RobotDescription& robot, const HeadConfiguration& c) {
  return head_pose(c) * Eigen::Translation3d(-robot.stereo.baseline / 2, 0, 0);
}

Pose right_camera_pose(const RobotDescription& robot, const HeadConfiguration& c) {
  return head_pose(c) * Eigen::Translation3d(robot.stereo.baseline / 2, 0, 0);
}

std::string limit_violation(const RobotDescription& robot, const HeadConfiguration& c) {
  const auto check = [](const char* joint, double value, double lo, double hi) -> std::string {
    if (value >= lo - 1e-9 && value <= hi + 1e-9) return "";
    return std::string(joint) + " " + quote_number(value * 180 / std::numbers::pi) + " deg outside [" +
           quote_number(lo * 180 / std::numbers::pi) + ", " + quote_number(hi * 180 / std::numbers::pi) + "]";
  };
  for (const std::string& violation : {check("pan", c.pan, robot.pan_min, robot.pan_max),
                                       check("tilt", c.tilt, robot.tilt_min, robot.tilt_max),
                                       check("waist", wrap_angle(c.waist), robot.waist_min, robot.waist_max)})
    if (!violation.empty()) return violation;
  return "";
}

Camera rating_camera(const RobotDescription& robot, int width, int height) {
  const Camera& stereo = robot.stereo.camera;
  Camera camera;
  camera.width = width;
  camera.height = height;
  // Same angular field of view: scale the focal lengths with the image size, keep the principal point centred
  // in the same relative place.
  camera.fx = stereo.fx * width / stereo.width;
  camera.fy = stereo.fy * height / stereo.height;
  camera.cx = (stereo.cx + 0.5) * width / stereo.width - 0.5;
  camera.cy = (stereo.cy + 0.5) * height / stereo.height - 0.5;
  camera.near = 0.05;
  camera.far = robot.recognition_max_range * 2;
  camera.min_range = robot.recognition_min_range;
  camera.max_range = robot.recognition_max_range;
  camera.validate("rating camera");
  return camera;
}

}  // namespace vantage::robots
