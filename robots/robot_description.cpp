#include "robots/robot_description.h"

#include "engine/camera_io.h"
#include "engine/error.h"
#include "engine/input_file.h"
#include "engine/yaml_fields.h"
#include "robots/stereo_matching.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <tuple>

namespace vantage::robots {

namespace {

namespace fs = std::filesystem;

const std::vector<std::string_view> kMatchingKeys = {
    "min_disparity",       "num_disparities", "block_size",     "p1",
    "p2",                  "uniqueness_ratio", "speckle_window_size", "speckle_range",
    "pre_filter_cap",      "disp12_max_diff", "left_right_tolerance_px", "mode"};

class RobotReader {
 public:
  explicit RobotReader(std::string path) : path_(std::move(path)) {}

  RobotDescription read() {
    const YamlMap root =
        load_yaml_file(path_, "robot description file")
            .mapping({"name", "stereo", "head", "body", "recognition", "depth_sensor"});
    RobotDescription robot;
    const YamlValue name = root.required("name");
    robot.name = name.string();
    if (robot.name.empty()) name.fail("a robot name");

    const YamlMap stereo = root.required("stereo").mapping({"camera", "image_width", "image_height", "fx", "fy", "cx",
                                                            "cy", "baseline", "min_depth", "max_depth",
                                                            "disparity_noise_px", "matching", "simulation"});
    Camera& camera = robot.stereo.camera;
    if (const auto camera_file = stereo.optional("camera")) {
      // The rectified cameras from a file: a camera_info, or a `vantage calibrate` stereo file, which also gives
      // the baseline (−P_right[0,3] / P_right[0,0]).
      for (const char* inline_key : {"image_width", "image_height", "fx", "fy", "cx", "cy"})
        if (const auto duplicate = stereo.optional(inline_key))
          duplicate->fail("no " + std::string(inline_key) + " beside stereo.camera (the camera file gives it)");
      const fs::path camera_path = fs::path(path_).parent_path() / camera_file->string();
      if (!is_regular_input_file(camera_path.string())) camera_file->fail("a camera file (relative to the robot file)");
      camera = load_camera(camera_path.string());
      if (camera.distorted())
        camera_file->fail("a rectified camera (the file's projection_matrix, or no distortion): stereo matching, "
                          "the head's kinematics and the planners work on rectified images");
      if (const auto record = load_stereo_calibration_record_if_stereo(camera_path.string())) {
        const std::array<double, 12>& p = *record->right.projection_matrix;
        robot.stereo.baseline = -p[3] / p[0];
        robot.stereo.calibration_file = camera_path.string();
        if (stereo.optional("baseline")) stereo.required("baseline").fail("no baseline beside a stereo calibration file");
      } else {
        robot.stereo.baseline = stereo.required("baseline").positive();
      }
      if (!(robot.stereo.baseline > 0)) camera_file->fail("a stereo calibration whose right camera is to the right");
    } else {
      // Camera::validate below rules on the image size; this only keeps it a whole number within int.
      camera.width = int(stereo.required("image_width").integer(-1'000'000'000, 1'000'000'000));
      camera.height = int(stereo.required("image_height").integer(-1'000'000'000, 1'000'000'000));
      camera.fx = stereo.required("fx").number();
      camera.fy = stereo.required("fy").number();
      camera.cx = stereo.required("cx").number();
      camera.cy = stereo.required("cy").number();
      robot.stereo.baseline = stereo.required("baseline").positive();
    }
    robot.stereo.min_depth = stereo.required("min_depth").positive();
    const YamlValue max_depth = stereo.required("max_depth");
    robot.stereo.max_depth = max_depth.positive();
    if (!(robot.stereo.min_depth < robot.stereo.max_depth)) max_depth.fail("a depth above stereo.min_depth");
    const YamlValue noise = stereo.required("disparity_noise_px");
    robot.stereo.disparity_noise_px = noise.number();
    if (!(robot.stereo.disparity_noise_px >= 0)) noise.fail("a non-negative noise in pixels");
    if (const auto matching = stereo.optional("matching")) read_matching(*matching, robot.stereo.matching);
    if (const auto simulation = stereo.optional("simulation")) {
      const std::string mode = simulation->string();
      if (mode == "rendered_images")
        robot.stereo.simulation = StereoSimulation::rendered_images;
      else if (mode == "truth_depth")
        robot.stereo.simulation = StereoSimulation::truth_depth;
      else
        simulation->fail("rendered_images or truth_depth");
    }
    camera.near = robot.stereo.min_depth;
    camera.far = robot.stereo.max_depth;
    camera.validate(path_);
    // The matcher must reach the nearest depth the head claims: z = f·b/d, so d up to f·b/min_depth.
    const double nearest_disparity = camera.fx * robot.stereo.baseline / robot.stereo.min_depth;
    // A point nearer than fx·b/W is in one image only; this also keeps the disparity range within int (fuzzing
    // found a 37-digit baseline overflowing the conversion below).
    if (!(nearest_disparity < camera.width))
      stereo.required("min_depth")
          .fail("a depth at which fx * baseline / min_depth (" + quote_number(nearest_disparity) +
                " px) is below the image width (" + std::to_string(camera.width) +
                " px): nearer points are in one image only");
    StereoMatching& m = robot.stereo.matching;
    const auto matching_block = stereo.optional("matching");
    if (!matching_block || !matching_block->mapping(kMatchingKeys).optional("num_disparities"))
      m.num_disparities = std::max(16, int(std::ceil((nearest_disparity - m.min_disparity) / 16.0)) * 16);
    if (m.min_disparity + m.num_disparities < nearest_disparity) {
      const std::string rule = "min_disparity + num_disparities >= fx * baseline / min_depth = " +
                               quote_number(std::ceil(nearest_disparity)) + " px (or a larger stereo.min_depth)";
      matching_block->mapping(kMatchingKeys).required("num_disparities").fail(rule);
    }

    const YamlMap head =
        root.required("head").mapping({"pan_limits_deg", "tilt_limits_deg", "waist_limits_deg", "camera_heights"});
    std::tie(robot.pan_min, robot.pan_max) = degree_range(head.required("pan_limits_deg"));
    std::tie(robot.tilt_min, robot.tilt_max) = degree_range(head.required("tilt_limits_deg"));
    std::tie(robot.waist_min, robot.waist_max) = degree_range(head.required("waist_limits_deg"));
    const YamlValue heights = head.required("camera_heights");
    const std::string heights_rule = "a non-empty list of heights (m), the walking height first";
    for (const YamlValue& height : heights.list(heights_rule)) robot.camera_heights.push_back(height.number());
    if (robot.camera_heights.empty()) heights.fail(heights_rule);

    const YamlMap body = root.required("body").mapping({"radius", "height"});
    robot.body_radius = body.required("radius").positive();
    robot.body_height = body.required("height").positive();

    const YamlMap recognition = root.required("recognition").mapping({"min_range", "max_range"});
    robot.recognition_min_range = recognition.required("min_range").number();
    const YamlValue max_range = recognition.required("max_range");
    robot.recognition_max_range = max_range.number();
    if (!(robot.recognition_min_range >= 0 && robot.recognition_min_range < robot.recognition_max_range))
      max_range.fail("0 <= recognition.min_range < recognition.max_range");

    if (const auto depth = root.optional("depth_sensor")) {
      const YamlMap block = depth->mapping({"camera", "max_range", "offset_in_head"});
      DepthSensor sensor;
      const YamlValue camera_file = block.required("camera");
      const fs::path camera_path = fs::path(path_).parent_path() / camera_file.string();
      if (!is_regular_input_file(camera_path.string())) camera_file.fail("a camera file (relative to the robot file)");
      sensor.camera = load_camera(camera_path.string());
      if (sensor.camera.distorted())
        camera_file.fail("a rectified camera (the file's projection_matrix, or no distortion): the planners project "
                         "depth images as pinholes");
      sensor.max_range = block.required("max_range").positive();
      sensor.camera.far = std::min(sensor.camera.far, sensor.max_range);
      sensor.camera.validate(camera_path.string());
      if (const auto offset = block.optional("offset_in_head")) sensor.offset_in_head = offset->vector3();
      robot.depth_sensor = sensor;
    }
    return robot;
  }

 private:
  // Each key optional; StereoMatching's defaults stand for the rest. The domain checks name the YAML line.
  static void read_matching(const YamlValue& value, StereoMatching& m) {
    const YamlMap block = value.mapping(kMatchingKeys);
    const std::pair<const char*, int*> integers[] = {
        {"min_disparity", &m.min_disparity},     {"num_disparities", &m.num_disparities},
        {"block_size", &m.block_size},           {"p1", &m.p1},
        {"p2", &m.p2},                           {"uniqueness_ratio", &m.uniqueness_ratio},
        {"speckle_window_size", &m.speckle_window_size}, {"speckle_range", &m.speckle_range},
        {"pre_filter_cap", &m.pre_filter_cap},   {"disp12_max_diff", &m.disp12_max_diff}};
    for (const auto& [key, target] : integers)
      if (const auto node = block.optional(key)) *target = int(node->integer(-100'000, 100'000));
    if (const auto node = block.optional("left_right_tolerance_px")) m.left_right_tolerance_px = node->number();
    if (const auto node = block.optional("mode")) {
      const std::string mode = node->string();
      if (mode == "sgbm")
        m.mode = StereoMatching::Mode::sgbm;
      else if (mode == "three_way")
        m.mode = StereoMatching::Mode::three_way;
      else if (mode == "full")
        m.mode = StereoMatching::Mode::full;
      else
        node->fail("sgbm, three_way or full");
    }
    try {
      validate(m, value.file());
    } catch (const InputError& error) {
      // Point at the offending key's line.
      const std::string key = error.field().substr(error.field().rfind('.') + 1);
      const auto node = block.optional(key);
      if (!node) throw;
      node->fail(error.expected());
    }
  }

  static std::pair<double, double> degree_range(const YamlValue& value) {
    const std::vector<YamlValue> ends = value.list("[min_deg, max_deg]");
    if (ends.size() != 2) value.fail("[min_deg, max_deg]");
    const double lo = ends[0].number(), hi = ends[1].number();
    if (!(lo <= hi) || lo < -180 || hi > 180) value.fail("min <= max within [-180, 180] degrees (equal: a fixed joint)");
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

Pose right_camera_of(const StereoHead& head, const Pose& left) {
  return left * Eigen::Translation3d(head.baseline, 0, 0);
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
