// Pose files, camera files, YAML files and PNG dumps: good inputs against values derived by hand, each bad input
// by name.
#include "engine/camera_io.h"
#include "engine/error.h"
#include "engine/image_io.h"
#include "engine/evaluator.h"
#include "engine/figure.h"
#include "engine/output_file.h"
#include "engine/octomap_io.h"
#include "engine/pose_io.h"
#include "engine/world_io.h"
#include "engine/yaml_fields.h"
#include "tests/test_folder.h"
#include "robots/robot_description.h"
#include "tests/png_test_reader.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <array>
#include <limits>
#include <map>
#include <set>
#include <tuple>
#include <unistd.h>

namespace vantage {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed afterwards.
class IoFolder : public TestFolder {
 public:
  std::vector<std::string> names() const {
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(path())) found.push_back(entry.path().filename().string());
    return found;
  }
};

const double kHalfSqrt2 = std::sqrt(0.5);

// ----------------------------------------------------------------------------------------------------------
// Poses

TEST(PoseIo, QuaternionCsvGivesPositionAndRotation) {
  IoFolder folder;
  // (√½, −√½, 0, 0) is −90° about world x: camera z (optical axis) → +y, camera y (image down) → −z.
  const auto path = folder.write("poses.csv", "x,y,z,qw,qx,qy,qz\n1,2,3," + std::to_string(kHalfSqrt2) + ",-" +
                                                  std::to_string(kHalfSqrt2) + ",0,0\n0,0,0,1,0,0,0\n");
  const auto poses = load_poses(path);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_TRUE(poses[0].translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((poses[0].linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(0, 1, 0), 1e-6));
  EXPECT_TRUE((poses[0].linear() * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d(0, 0, -1), 1e-6));
  EXPECT_TRUE(poses[1].linear().isApprox(Eigen::Matrix3d::Identity()));
}

TEST(PoseIo, PanNinetyTiltZeroLooksAlongPlusY) {
  IoFolder folder;
  const auto poses = load_poses(folder.write("pan.csv", "x,y,z,pan_deg,tilt_deg\n1,2,3,90,0\n"));
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_TRUE((poses[0].linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  // Image x stays horizontal, to the right of the view direction: looking along +y, right is +x.
  EXPECT_TRUE((poses[0].linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  // The same rotation as the quaternion for −90° about x.
  const Eigen::Quaterniond expected(kHalfSqrt2, -kHalfSqrt2, 0, 0);
  EXPECT_TRUE(poses[0].linear().isApprox(expected.toRotationMatrix(), 1e-12));
}

TEST(PoseIo, TiltNinetyLooksDownAndRollTurnsTheImage) {
  IoFolder folder;
  const auto poses =
      load_poses(folder.write("roll.csv", "x,y,z,pan_deg,tilt_deg,roll_deg\n0,0,1,0,90,0\n0,0,1,0,0,90\n"));
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_TRUE((poses[0].linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
  // Looking along +x with image x = −y (right) and image y = −z (down); rolling 90° about the optical axis
  // takes image x to where image y was.
  EXPECT_TRUE((poses[1].linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  EXPECT_TRUE((poses[1].linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
}

TEST(PoseIo, JsonAcceptsBothKeySets) {
  IoFolder folder;
  const auto poses = load_poses(folder.write(
      "poses.json", R"([{"x": 1, "y": 2, "z": 3, "qw": 1, "qx": 0, "qy": 0, "qz": 0},
                        {"x": 0, "y": 0, "z": 1, "pan_deg": 90, "tilt_deg": 0}])"));
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_TRUE(poses[0].translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((poses[1].linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
}

TEST(PoseIo, CommandLinePoseInBothForms) {
  const Pose quaternion = parse_pose("1,2,3,1,0,0,0");
  EXPECT_TRUE(quaternion.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(quaternion.linear().isApprox(Eigen::Matrix3d::Identity()));
  const Pose pan_tilt = parse_pose(" 1, 2, 3, 90, 0 ");
  EXPECT_TRUE((pan_tilt.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  const auto error = expect_input_error([] { parse_pose("1,2,3"); });
  EXPECT_EQ(error.file(), "--pose");
  EXPECT_EQ(error.field(), "pose");
}

TEST(PoseIo, NanIsRejected) {
  IoFolder folder;
  const auto path = folder.write("nan.csv", "x,y,z,pan_deg,tilt_deg\n1,2,3,0,0\n1,nan,3,0,0\n");
  const auto error = expect_input_error([&] { load_poses(path); });
  EXPECT_EQ(error.file(), path);
  EXPECT_EQ(error.line(), 3);
  EXPECT_EQ(error.field(), "y");
  EXPECT_EQ(error.value(), "nan");
}

TEST(PoseIo, InfIsRejected) {
  IoFolder folder;
  const auto path = folder.write("inf.csv", "x,y,z,pan_deg,tilt_deg\n1,2,3,0,-inf\n");
  const auto error = expect_input_error([&] { load_poses(path); });
  EXPECT_EQ(error.line(), 2);
  EXPECT_EQ(error.field(), "tilt_deg");
  // JSON has no inf literal; a number that overflows to one is rejected while parsing.
  const auto json = folder.write("inf.json", R"([{"x": 1e999, "y": 0, "z": 0, "pan_deg": 0, "tilt_deg": 0}])");
  const auto json_error = expect_input_error([&] { load_poses(json); });
  EXPECT_EQ(json_error.file(), json);
  EXPECT_NE(json_error.value().find("1e999"), std::string::npos);
}

TEST(PoseIo, NonUnitQuaternionIsRejectedNotNormalised) {
  IoFolder folder;
  const auto path = folder.write("scaled.csv", "x,y,z,qw,qx,qy,qz\n0,0,0,2,0,0,0\n");
  const auto error = expect_input_error([&] { load_poses(path); });
  EXPECT_EQ(error.line(), 2);
  EXPECT_EQ(error.field(), "qw,qx,qy,qz");
  // Just inside the tolerance is accepted; just outside is not.
  EXPECT_NO_THROW(parse_pose("0,0,0,1.0009,0,0,0"));
  EXPECT_THROW(parse_pose("0,0,0,1.0011,0,0,0"), InputError);
}

TEST(PoseIo, ZeroQuaternionIsRejected) {
  IoFolder folder;
  const auto path = folder.write("zero.json", R"([{"x": 0, "y": 0, "z": 0, "qw": 0, "qx": 0, "qy": 0, "qz": 0}])");
  const auto error = expect_input_error([&] { load_poses(path); });
  EXPECT_EQ(error.field(), "[0].qw,qx,qy,qz");
  EXPECT_NE(error.expected().find("non-zero"), std::string::npos);
}

TEST(PoseIo, WrongFieldCountIsRejected) {
  IoFolder folder;
  const auto path = folder.write("short.csv", "x,y,z,qw,qx,qy,qz\n0,0,0,1,0,0,0\n0,0,0,1,0,0\n");
  const auto error = expect_input_error([&] { load_poses(path); });
  EXPECT_EQ(error.line(), 3);
  EXPECT_EQ(error.field(), "row");
  const auto extra = folder.write("extra.csv", "x,y,z,pan_deg,tilt_deg\n0,0,0,1,0,0\n");
  EXPECT_EQ(expect_input_error([&] { load_poses(extra); }).line(), 2);
}

TEST(PoseIo, BadHeaderIsRejected) {
  IoFolder folder;
  const auto path = folder.write("header.csv", "x,y,z,yaw,pitch\n0,0,0,0,0\n");
  const auto error = expect_input_error([&] { load_poses(path); });
  EXPECT_EQ(error.line(), 1);
  EXPECT_EQ(error.field(), "header");
  EXPECT_EQ(error.value(), "x,y,z,yaw,pitch");
  const auto json = folder.write("mixed.json", R"([{"x": 0, "y": 0, "z": 0, "qw": 1, "qx": 0, "qy": 0, "qz": 0,
                                                     "pan_deg": 0}])");
  EXPECT_EQ(expect_input_error([&] { load_poses(json); }).field(), "[0]");
}

TEST(PoseIo, EmptyFileIsRejected) {
  IoFolder folder;
  const auto csv = folder.write("empty.csv", "");
  EXPECT_EQ(expect_input_error([&] { load_poses(csv); }).field(), "header");
  const auto header_only = folder.write("header_only.csv", "x,y,z,pan_deg,tilt_deg\n");
  EXPECT_EQ(expect_input_error([&] { load_poses(header_only); }).field(), "rows");
  const auto json = folder.write("empty.json", "");
  EXPECT_EQ(expect_input_error([&] { load_poses(json); }).field(), "document");
  const auto missing = folder.file("missing.csv");
  EXPECT_EQ(expect_input_error([&] { load_poses(missing); }).file(), missing);
}

// Issue 19: a pose file nested 100,000 deep crashed (nlohmann's recursive dump on the error path). It is refused
// before parsing, on the line where the nesting passes the bound, and the CLI says so in one line.
TEST(PoseIo, DeeplyNestedJsonIsRefusedBeforeParsing) {
  IoFolder folder;
  const std::string deep = folder.write("deep.json", std::string(100'000, '[') + std::string(100'000, ']'));
  const InputError error = expect_input_error([&] { load_poses(deep); });
  EXPECT_EQ(error.field(), "document");
  EXPECT_NE(error.value().find("100000"), std::string::npos) << error.what();
  // Brackets inside strings are text, not nesting; 64 levels are still read (and refused for their content).
  const std::string quoted = folder.write("quoted.json", R"([{"x": 1, "y": 2, "z": 3, "pan_deg": 0, "tilt_deg": 0, "note": "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[["}])");
  EXPECT_EQ(expect_input_error([&] { load_poses(quoted); }).field(), "[0]");
  const std::string deep64 = folder.write("deep64.json", std::string(64, '[') + std::string(64, ']'));
  EXPECT_NE(expect_input_error([&] { load_poses(deep64); }).field(), "document");
}

// Issue 19: a repeated key in a JSON pose kept its last value silently; YAML files refuse repeated keys, so does this.
TEST(PoseIo, RepeatedJsonKeysAreRefused) {
  IoFolder folder;
  const std::string path =
      folder.write("dup.json", R"([{"x": 1, "x": 2, "y": 2, "z": 1, "pan_deg": 0, "tilt_deg": 0}])");
  const InputError error = expect_input_error([&] { load_poses(path); });
  EXPECT_EQ(error.field(), "key");
  EXPECT_EQ(error.value(), "x");
  EXPECT_NE(error.expected().find("at most once"), std::string::npos);
}

// Issue 19: a pose file or an OctoMap that is /dev/zero (here through a link with the right extension) was read
// until memory ran out; every reader now takes regular files only, of a bounded size.
TEST(PoseIo, DevicesAreRefusedBeforeReading) {
  IoFolder folder;
  const std::string poses = folder.file("zero.csv"), map = folder.file("zero.bt"), scene = folder.file("zero.yaml");
  for (const std::string& link : {poses, map, scene}) fs::create_symlink("/dev/zero", link);
  EXPECT_NE(expect_input_error([&] { load_poses(poses); }).expected().find("not a regular file"), std::string::npos);
  EXPECT_NE(expect_input_error([&] { load_octomap(map); }).expected().find("not a regular file"), std::string::npos);
  EXPECT_NE(expect_input_error([&] { load_yaml_file(scene, "scene file"); }).expected().find("not a regular file"),
            std::string::npos);
}

TEST(PoseIo, NotANumberIsRejected) {
  IoFolder folder;
  const auto path = folder.write("text.csv", "x,y,z,pan_deg,tilt_deg\n0,0,0,1.5x,0\n");
  const auto error = expect_input_error([&] { load_poses(path); });
  EXPECT_EQ(error.field(), "pan_deg");
  EXPECT_EQ(error.value(), "1.5x");
  const auto json = folder.write("text.json", R"([{"x": "1", "y": 0, "z": 0, "pan_deg": 0, "tilt_deg": 0}])");
  EXPECT_EQ(expect_input_error([&] { load_poses(json); }).field(), "[0].x");
}

TEST(PoseIo, BoundsParse) {
  const auto box = parse_bounds("0,-1,0.5,6,4,1.5");
  EXPECT_TRUE(box.min().isApprox(Eigen::Vector3d(0, -1, 0.5)));
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3d(6, 4, 1.5)));
  EXPECT_EQ(expect_input_error([] { parse_bounds("0,0,0,1,1"); }).field(), "bounds");
  EXPECT_EQ(expect_input_error([] { parse_bounds("0,0,0,1,1,1,1"); }).field(), "bounds");
  EXPECT_EQ(expect_input_error([] { parse_bounds("0,0,2,1,1,1"); }).field(), "zmax");
  EXPECT_EQ(expect_input_error([] { parse_bounds("0,0,0,inf,1,1"); }).field(), "xmax");
  EXPECT_EQ(expect_input_error([] { load_world("world.obj"); }).field(), "extension");
}

// ----------------------------------------------------------------------------------------------------------
// Cameras

// A camera_info file whose lines are known: line 1 image_width, 2 image_height, 3-6 camera_matrix (data on 6),
// 7 distortion_model, 8-11 distortion_coefficients (data on 11), 12 vantage.
std::string camera_text(const std::string& width = "160", const std::string& height = "120",
                        const std::string& k_data = "[140, 0, 79.5, 0, 141, 59.5, 0, 0, 1]",
                        const std::string& distortion = "[0, 0, 0, 0, 0]",
                        const std::string& vantage = "{near: 0.1, far: 30, min_range: 0.5, max_range: 5}") {
  return "image_width: " + width + "\nimage_height: " + height +
         "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: " + k_data +
         "\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: " + distortion +
         "\nvantage: " + vantage + "\n";
}

TEST(CameraIo, ShippedDefaultCamera) {
  const Camera camera = load_camera(std::string(VANTAGE_SOURCE_DIR) + "/assets/cameras/default.yaml");
  EXPECT_EQ(camera.width, 160);
  EXPECT_EQ(camera.height, 120);
  EXPECT_EQ(camera.fx, 140.0);
  EXPECT_EQ(camera.fy, 140.0);
  EXPECT_EQ(camera.cx, 79.5);
  EXPECT_EQ(camera.cy, 59.5);
  EXPECT_EQ(camera.near, 0.05);
  EXPECT_EQ(camera.far, 20.0);
  EXPECT_EQ(camera.min_range, 0.3);
  EXPECT_EQ(camera.max_range, 6.0);
  const Camera vga = load_camera(std::string(VANTAGE_SOURCE_DIR) + "/assets/cameras/vga.yaml");
  EXPECT_EQ(vga.width, 640);
  EXPECT_EQ(vga.height, 480);
}

TEST(CameraIo, ReadsEveryField) {
  IoFolder folder;
  const Camera camera = load_camera(folder.write("camera.yaml", camera_text()));
  EXPECT_EQ(camera.fx, 140.0);
  EXPECT_EQ(camera.fy, 141.0);
  EXPECT_EQ(camera.near, 0.1);
  EXPECT_EQ(camera.far, 30.0);
  EXPECT_EQ(camera.min_range, 0.5);
  EXPECT_EQ(camera.max_range, 5.0);
  // Without a vantage block, the Camera defaults stand; .inf is an accepted max_range.
  const Camera defaults = load_camera(folder.write("plain.yaml", camera_text("160", "120",
      "[140, 0, 79.5, 0, 141, 59.5, 0, 0, 1]", "[0, 0, 0, 0, 0]", "{max_range: .inf}")));
  EXPECT_EQ(defaults.near, Camera{}.near);
  EXPECT_TRUE(std::isinf(defaults.max_range));
}

TEST(CameraIo, MissingKeyIsRejected) {
  IoFolder folder;
  const auto path = folder.write("no_height.yaml", "image_width: 160\ncamera_matrix: {rows: 3, cols: 3, data: "
                                                   "[140, 0, 79.5, 0, 140, 59.5, 0, 0, 1]}\n");
  const auto error = expect_input_error([&] { load_camera(path); });
  EXPECT_EQ(error.file(), path);
  EXPECT_EQ(error.field(), "image_height");
  EXPECT_EQ(error.value(), "missing");
}

TEST(CameraIo, WrongElementCountIsRejected) {
  IoFolder folder;
  const auto path = folder.write("eight.yaml", camera_text("160", "120", "[140, 0, 79.5, 0, 140, 59.5, 0, 0]"));
  const auto error = expect_input_error([&] { load_camera(path); });
  EXPECT_EQ(error.line(), 6);
  EXPECT_EQ(error.field(), "camera_matrix.data");
  EXPECT_EQ(error.value(), "8 elements");
}

TEST(CameraIo, NonPositiveFocalLengthIsRejected) {
  IoFolder folder;
  const auto zero = folder.write("fx0.yaml", camera_text("160", "120", "[0, 0, 79.5, 0, 140, 59.5, 0, 0, 1]"));
  auto error = expect_input_error([&] { load_camera(zero); });
  EXPECT_EQ(error.line(), 6);
  EXPECT_EQ(error.field(), "camera_matrix.data[0] (fx)");
  EXPECT_EQ(error.value(), "0");
  const auto negative = folder.write("fy.yaml", camera_text("160", "120", "[140, 0, 79.5, 0, -5, 59.5, 0, 0, 1]"));
  error = expect_input_error([&] { load_camera(negative); });
  EXPECT_EQ(error.field(), "camera_matrix.data[4] (fy)");
  EXPECT_EQ(error.value(), "-5");
}

TEST(CameraIo, ZeroImageIsRejected) {
  IoFolder folder;
  const auto path = folder.write("zero.yaml", camera_text("0"));
  const auto error = expect_input_error([&] { load_camera(path); });
  EXPECT_EQ(error.line(), 1);
  EXPECT_EQ(error.field(), "image_width");
  EXPECT_EQ(error.value(), "0");
}

TEST(CameraIo, HugeImageIsRejected) {
  IoFolder folder;
  const auto path = folder.write("huge.yaml", camera_text("160", "100000"));
  const auto error = expect_input_error([&] { load_camera(path); });
  EXPECT_EQ(error.line(), 2);
  EXPECT_EQ(error.field(), "image_height");
  const auto overflow = folder.write("overflow.yaml", camera_text("99999999999999"));
  EXPECT_EQ(expect_input_error([&] { load_camera(overflow); }).field(), "image_width");
}

// Without a P the raw image is rendered, through its lens; a lens Vantage cannot trace is named.
TEST(CameraIo, DistortionWithoutAProjectionMatrixIsTheRawImagesLens) {
  IoFolder folder;
  const auto path = folder.write("distorted.yaml", camera_text("160", "120", "[140, 0, 79.5, 0, 140, 59.5, 0, 0, 1]",
                                                               "[-0.2, 0.05, 0.001, 0, 0]"));
  const Camera camera = load_camera(path);
  EXPECT_EQ(camera.distortion.model(), DistortionModel::plumb_bob);
  EXPECT_EQ(camera.distortion.coefficients(), (std::array<double, 5>{-0.2, 0.05, 0.001, 0, 0}));
  EXPECT_EQ(camera.fx, 140.0);
  // Four coefficients (OpenCV's k1 k2 p1 p2) are plumb_bob's too.
  std::string text = camera_text("160", "120", "[140, 0, 79.5, 0, 140, 59.5, 0, 0, 1]", "[-0.2, 0.05, 0.001, 0]");
  text.replace(text.find("cols: 5"), 7, "cols: 4");
  EXPECT_EQ(load_camera(folder.write("four.yaml", text)).distortion.coefficients()[0], -0.2);
  // All-zero coefficients are a pinhole, whatever the model.
  EXPECT_FALSE(load_camera(folder.write("zero.yaml", camera_text())).distorted());

  std::string rational = camera_text("160", "120", "[140, 0, 79.5, 0, 140, 59.5, 0, 0, 1]", "[-0.2, 0, 0, 0, 0]");
  rational.replace(rational.find("plumb_bob"), 9, "rational_polynomial");
  const auto error = expect_input_error([&] { load_camera(folder.write("rational.yaml", rational)); });
  EXPECT_EQ(error.line(), 7);
  EXPECT_EQ(error.field(), "distortion_model");
  EXPECT_EQ(error.value(), "rational_polynomial");

  std::string missing = camera_text("160", "120", "[140, 0, 79.5, 0, 140, 59.5, 0, 0, 1]", "[-0.2, 0, 0, 0, 0]");
  missing.erase(missing.find("distortion_model: plumb_bob\n"), 28);
  EXPECT_EQ(expect_input_error([&] { load_camera(folder.write("no_model.yaml", missing)); }).field(),
            "distortion_model");

  // A lens too strong for the image (it folds before the corners) names the coefficients' line.
  const auto folded = folder.write("folded.yaml", camera_text("160", "120", "[60, 0, 79.5, 0, 60, 59.5, 0, 0, 1]",
                                                              "[-0.6, 0, 0, 0, 0]"));
  const auto fold_error = expect_input_error([&] { load_camera(folded); });
  EXPECT_EQ(fold_error.line(), 11);
  EXPECT_EQ(fold_error.field(), "distortion_coefficients.data");
}

TEST(CameraIo, SkewAndBadRangesAreRejected) {
  IoFolder folder;
  const auto skew = folder.write("skew.yaml", camera_text("160", "120", "[140, 1, 79.5, 0, 140, 59.5, 0, 0, 1]"));
  EXPECT_EQ(expect_input_error([&] { load_camera(skew); }).field(), "camera_matrix.data[1]");
  const auto ranges = folder.write("ranges.yaml", camera_text("160", "120", "[140, 0, 79.5, 0, 140, 59.5, 0, 0, 1]",
                                                              "[0, 0, 0, 0, 0]", "{min_range: 3, max_range: 2}"));
  const auto error = expect_input_error([&] { load_camera(ranges); });
  EXPECT_EQ(error.line(), 12);
  EXPECT_EQ(error.field(), "vantage.max_range");
  const auto typo = folder.write("typo.yaml", camera_text("160", "120", "[140, 0, 79.5, 0, 140, 59.5, 0, 0, 1]",
                                                          "[0, 0, 0, 0, 0]", "{max_rnage: 2}"));
  EXPECT_EQ(expect_input_error([&] { load_camera(typo); }).field(), "vantage.max_rnage");
  const auto text = folder.write("text.yaml", camera_text("wide"));
  EXPECT_EQ(expect_input_error([&] { load_camera(text); }).field(), "image_width");
}

// A camera_info with a rectification and a projection matrix: line 12-15 rectification_matrix (data on 15),
// 16-19 projection_matrix (data on 19).
std::string rectified_camera_text(const std::string& distortion, const std::string& r_data,
                                  const std::string& p_data) {
  return "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
         "  data: [520, 0, 320, 0, 521, 240, 0, 0, 1]\n"
         "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: " + distortion +
         "\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: " + r_data +
         "\nprojection_matrix:\n  rows: 3\n  cols: 4\n  data: " + p_data + "\n";
}

const std::string kIdentity = "[1, 0, 0, 0, 1, 0, 0, 0, 1]";

// The rectified image is what P describes, so with a P the distortion of the raw image is no longer an error.
TEST(CameraIo, ProjectionMatrixIsRenderedAndAllowsDistortion) {
  IoFolder folder;
  const Camera camera = load_camera(folder.write(
      "rectified.yaml", rectified_camera_text("[-0.26, 0.1, 0.001, 0, 0.02]", kIdentity,
                                              "[500, 0, 330, 0, 0, 501, 245, 0, 0, 0, 1, 0]")));
  EXPECT_EQ(camera.width, 640);
  EXPECT_EQ(camera.fx, 500.0);
  EXPECT_EQ(camera.fy, 501.0);
  EXPECT_EQ(camera.cx, 330.0);
  EXPECT_EQ(camera.cy, 245.0);
  // A stereo pair's right camera: Tx = -fx * baseline, not rendered (a camera's position is its pose); a
  // rectifying rotation with zero distortion makes P a camera of its own too.
  const Camera right = load_camera(folder.write(
      "right.yaml", rectified_camera_text("[0, 0, 0, 0, 0]", "[0.99995, -0.01, 0, 0.01, 0.99995, 0, 0, 0, 1]",
                                          "[500, 0, 330, -41.5, 0, 500, 245, 0, 0, 0, 1, 0]")));
  EXPECT_EQ(right.fx, 500.0);
  EXPECT_EQ(right.cx, 330.0);
  // Validation names P's element when P is what is rendered.
  const auto zero_fx = folder.write(
      "zero_fx.yaml",
      rectified_camera_text("[-0.2, 0, 0, 0, 0]", kIdentity, "[0, 0, 330, 0, 0, 501, 245, 0, 0, 0, 1, 0]"));
  const auto error = expect_input_error([&] { load_camera(zero_fx); });
  EXPECT_EQ(error.line(), 19);
  EXPECT_EQ(error.field(), "projection_matrix.data[0] (fx)");
}

// Without distortion or rectification the raw image is the rectified one: a P other than K is a contradiction,
// which used to be ignored.
TEST(CameraIo, ProjectionMatrixContradictingKIsRejected) {
  IoFolder folder;
  const auto path = folder.write("contradiction.yaml",
                                 rectified_camera_text("[0, 0, 0, 0, 0]", kIdentity,
                                                       "[520, 0, 300, 0, 0, 521, 240, 0, 0, 0, 1, 0]"));
  auto error = expect_input_error([&] { load_camera(path); });
  EXPECT_EQ(error.file(), path);
  EXPECT_EQ(error.line(), 19);
  EXPECT_EQ(error.field(), "projection_matrix.data[2]");
  EXPECT_EQ(error.value(), "300");
  EXPECT_NE(error.expected().find("320"), std::string::npos) << error.what();
  // The same without the rectification_matrix (absent = identity) and without distortion coefficients.
  const auto bare = folder.write(
      "bare.yaml",
      "image_width: 640\nimage_height: 480\n"
      "camera_matrix: {rows: 3, cols: 3, data: [520, 0, 320, 0, 521, 240, 0, 0, 1]}\n"
      "projection_matrix: {rows: 3, cols: 4, data: [520, 0, 320, 0, 0, 600, 240, 0, 0, 0, 1, 0]}\n");
  error = expect_input_error([&] { load_camera(bare); });
  EXPECT_EQ(error.line(), 4);
  EXPECT_EQ(error.field(), "projection_matrix.data[5]");
  // Equal to K within the rounding of a printed number is no contradiction.
  const Camera agreed = load_camera(folder.write(
      "agreed.yaml", rectified_camera_text("[0, 0, 0, 0, 0]", kIdentity,
                                           "[520.0000001, 0, 320, 0, 0, 521, 240, 0, 0, 0, 1, 0]")));
  EXPECT_NEAR(agreed.fx, 520.0, 1e-6);
}

TEST(CameraIo, ProjectionMatrixMustBeAPinhole) {
  IoFolder folder;
  const auto skew = folder.write("skew.yaml", rectified_camera_text("[-0.2, 0, 0, 0, 0]", kIdentity,
                                                                    "[500, 2, 330, 0, 0, 501, 245, 0, 0, 0, 1, 0]"));
  EXPECT_EQ(expect_input_error([&] { load_camera(skew); }).field(), "projection_matrix.data[1]");
  const auto row = folder.write("row.yaml", rectified_camera_text("[-0.2, 0, 0, 0, 0]", kIdentity,
                                                                  "[500, 0, 330, 0, 0, 501, 245, 0, 0, 0, 2, 0]"));
  EXPECT_EQ(expect_input_error([&] { load_camera(row); }).field(), "projection_matrix.data[10]");
  // A P of the wrong shape is named.
  const auto shape = folder.write("shape.yaml", rectified_camera_text("[0, 0, 0, 0, 0]", kIdentity,
                                                                      "[500, 0, 330, 0, 501, 245, 0, 0, 1]"));
  EXPECT_EQ(expect_input_error([&] { load_camera(shape); }).field(), "projection_matrix.data");
}

TEST(CameraIo, VantageBlockChoosesTheRawOrTheRectifiedImage) {
  IoFolder folder;
  const std::string distorted = rectified_camera_text("[-0.2, 0.03, 0, 0, 0]", kIdentity,
                                                      "[500, 0, 330, 0, 0, 501, 245, 0, 0, 0, 1, 0]");
  const Camera rectified = load_camera(folder.write("default.yaml", distorted));
  EXPECT_FALSE(rectified.distorted());
  EXPECT_EQ(rectified.fx, 500.0);
  const Camera raw = load_camera(folder.write("raw.yaml", distorted + "vantage: {image: raw, far: 20}\n"));
  EXPECT_EQ(raw.distortion.model(), DistortionModel::plumb_bob);
  EXPECT_EQ(raw.fx, 520.0);
  EXPECT_EQ(raw.far, 20.0);
  EXPECT_EQ(load_camera(folder.write("rect.yaml", distorted + "vantage: {image: rectified}\n")), rectified);
  const auto error = expect_input_error([&] { load_camera(folder.write("bad.yaml", distorted + "vantage: {image: fisheye}\n")); });
  EXPECT_EQ(error.field(), "vantage.image");
  EXPECT_EQ(error.value(), "fisheye");
  // Without a P there is no rectified image to choose.
  EXPECT_EQ(expect_input_error([&] {
              load_camera(folder.write("no_p.yaml", camera_text("160", "120", "[140, 0, 79.5, 0, 140, 59.5, 0, 0, 1]",
                                                                "[0, 0, 0, 0, 0]", "{image: rectified}")));
            }).field(),
            "vantage.image");
}

// `ros2 topic echo --once /camera_info` of the same camera as a ROS 1 file: the same Camera.
TEST(CameraIo, Ros2CameraInfoMessageLayoutReadsAsTheRos1File) {
  IoFolder folder;
  const std::string ros2 =
      "header:\n  stamp:\n    sec: 1734000000\n    nanosec: 5000\n  frame_id: head_camera\n"
      "height: 480\nwidth: 640\ndistortion_model: plumb_bob\n"
      "d:\n- -0.2\n- 0.03\n- 0.0\n- 0.0\n- 0.0\n"
      "k:\n- 520.0\n- 0.0\n- 320.0\n- 0.0\n- 521.0\n- 240.0\n- 0.0\n- 0.0\n- 1.0\n"
      "r:\n- 1.0\n- 0.0\n- 0.0\n- 0.0\n- 1.0\n- 0.0\n- 0.0\n- 0.0\n- 1.0\n"
      "p:\n- 500.0\n- 0.0\n- 330.0\n- 0.0\n- 0.0\n- 501.0\n- 245.0\n- 0.0\n- 0.0\n- 0.0\n- 1.0\n- 0.0\n"
      "binning_x: 0\nbinning_y: 0\n"
      "roi:\n  x_offset: 0\n  y_offset: 0\n  height: 0\n  width: 0\n  do_rectify: false\n";
  const std::string ros1 = rectified_camera_text("[-0.2, 0.03, 0, 0, 0]", kIdentity,
                                                 "[500, 0, 330, 0, 0, 501, 245, 0, 0, 0, 1, 0]");
  EXPECT_EQ(load_camera(folder.write("ros2.yaml", ros2)), load_camera(folder.write("ros1.yaml", ros1)));
  EXPECT_EQ(load_camera(folder.write("ros2_raw.yaml", ros2 + "vantage: {image: raw}\n")),
            load_camera(folder.write("ros1_raw.yaml", ros1 + "vantage: {image: raw}\n")));
  // An uncalibrated driver's all-zero P means none: the raw image (here a pinhole, d being zero too).
  std::string zero_p = ros2;
  zero_p.replace(zero_p.find("\np:") + 1, zero_p.find("binning_x") - zero_p.find("\np:") - 1,
                 "p: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n");
  EXPECT_EQ(load_camera(folder.write("zero_p.yaml", zero_p)).fx, 520.0);
  // Binning and a region of interest are refused, naming the field.
  std::string binned = ros2;
  binned.replace(binned.find("binning_x: 0"), 12, "binning_x: 2");
  const auto error = expect_input_error([&] { load_camera(folder.write("binned.yaml", binned)); });
  EXPECT_EQ(error.field(), "binning_x");
  EXPECT_EQ(error.value(), "2");
  std::string roi = ros2;
  roi.replace(roi.find("x_offset: 0"), 11, "x_offset: 8");
  EXPECT_EQ(expect_input_error([&] { load_camera(folder.write("roi.yaml", roi)); }).field(), "roi.x_offset");
  std::string short_k = ros2;
  short_k.replace(short_k.find("- 1.0\nr:"), 6, "");
  EXPECT_EQ(expect_input_error([&] { load_camera(folder.write("short_k.yaml", short_k)); }).field(), "k");
}

// A stereo calibration file (the layout of `vantage calibrate`): the left camera's P is rendered; each camera
// needs its P, and the file's own keys are checked like any other.
TEST(CameraIo, StereoCalibrationFileRendersTheRectifiedLeftCamera) {
  IoFolder folder;
  const auto side = [](const std::string& p_data) {
    return "  image_width: 640\n  image_height: 480\n"
           "  camera_matrix: {rows: 3, cols: 3, data: [520, 0, 320, 0, 521, 240, 0, 0, 1]}\n"
           "  distortion_model: plumb_bob\n"
           "  distortion_coefficients: {rows: 1, cols: 5, data: [-0.2, 0.1, 0, 0, 0]}\n"
           "  rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\n" +
           (p_data.empty() ? std::string() : "  projection_matrix: {rows: 3, cols: 4, data: " + p_data + "}\n");
  };
  const std::string tail =
      "extrinsics:\n  rotation: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\n"
      "  translation: {rows: 3, cols: 1, data: [-0.1, 0, 0]}\nrms_reprojection_error_px: 0.3\n";
  const std::string left = side("[500, 0, 330, 0, 0, 500, 245, 0, 0, 0, 1, 0]");
  const std::string right = side("[500, 0, 330, -50, 0, 500, 245, 0, 0, 0, 1, 0]");
  const Camera camera = load_camera(folder.write("stereo.yaml", "left:\n" + left + "right:\n" + right + tail +
                                                                    "vantage: {far: 8}\n"));
  EXPECT_EQ(camera.fx, 500.0);
  EXPECT_EQ(camera.cx, 330.0);
  EXPECT_EQ(camera.far, 8.0);
  const StereoCalibrationRecord record = load_stereo_calibration_record(folder.file("stereo.yaml"));
  EXPECT_EQ(record.right.projection_matrix.value()[3], -50.0);
  EXPECT_EQ(record.translation[0], -0.1);
  EXPECT_TRUE(record.pairs.empty());

  const auto no_p = folder.write("no_p.yaml", "left:\n" + side("") + "right:\n" + right + tail);
  auto error = expect_input_error([&] { load_camera(no_p); });
  EXPECT_EQ(error.field(), "left.projection_matrix");
  EXPECT_EQ(error.value(), "missing");
  EXPECT_EQ(error.line(), 2);
  const auto no_right = folder.write("no_right.yaml", "left:\n" + left + tail);
  EXPECT_EQ(expect_input_error([&] { load_camera(no_right); }).field(), "right");
  const auto typo = folder.write("typo.yaml", "left:\n" + left + "right:\n" + right + tail + "rms_error: 1\n");
  EXPECT_EQ(expect_input_error([&] { load_camera(typo); }).field(), "rms_error");
  const auto bad_t = folder.write("bad_t.yaml",
                                  "left:\n" + left + "right:\n" + right +
                                      "extrinsics:\n  rotation: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\n"
                                      "  translation: {rows: 1, cols: 3, data: [-0.1, 0, 0]}\n"
                                      "rms_reprojection_error_px: 0.3\n");
  EXPECT_EQ(expect_input_error([&] { load_camera(bad_t); }).field(), "extrinsics.translation.rows");
}

// ----------------------------------------------------------------------------------------------------------
// YAML files (engine/yaml_fields.h, which scenes, cameras and robots are read through): each error names the file,
// the line, the field path, the value as written and what was expected; keys given twice are refused everywhere.

void expect_error(const InputError& error, int line, const std::string& field, const std::string& value,
                  const std::string& expected_part) {
  EXPECT_EQ(error.line(), line) << error.what();
  EXPECT_EQ(error.field(), field) << error.what();
  EXPECT_EQ(error.value(), value) << error.what();
  EXPECT_NE(error.expected().find(expected_part), std::string::npos) << error.what();
}

TEST(YamlFields, FilesThatCannotBeReadAreNamed) {
  IoFolder folder;
  const std::string missing = folder.file("missing.yaml");
  InputError error = expect_input_error([&] { load_yaml_file(missing, "test file"); });
  EXPECT_EQ(error.file(), missing);
  expect_error(error, 0, "file", missing, "no such file");
  const std::string directory = folder.file("folder.yaml");
  fs::create_directory(directory);
  expect_error(expect_input_error([&] { load_yaml_file(directory, "test file"); }), 0, "file", directory, "directory");
  const std::string empty = folder.write("empty.yaml", "# nothing but a comment\n");
  expect_error(expect_input_error([&] { load_yaml_file(empty, "test file"); }), 0, "document", "", "empty");
  const std::string broken = folder.write("broken.yaml", "a: 1\nb: [1, 2\nc: 3\n");
  error = expect_input_error([&] { load_yaml_file(broken, "test file"); });
  EXPECT_EQ(error.field(), "document");
  EXPECT_GE(error.line(), 2) << error.what();
  EXPECT_EQ(error.expected(), "well-formed YAML");
}

// Issue 19: a 546-byte alias bomb under `resolution:` hung the scene reader (8 copies per level, 9 levels: 134 M
// nodes, and the error message walked them). Documents are refused once their aliases expand past 100,000 nodes.
// Issue 19, found by fuzzing (tests/fuzz/regressions/yaml_alias_cycle_*.yaml): an alias inside its own anchor
// (`&a1 [*a0, *a1]`) makes yaml-cpp's tree a cycle, and the recursive count of expanded nodes overflowed the stack.
// The count now comes from the parse events (no walk of the tree at all) and names a cycle as one; a document
// nested deeper than 64 is refused too.
TEST(YamlFields, AnAliasInsideItsOwnAnchorOrADeepChainOfAliasesIsRefused) {
  IoFolder folder;
  const std::string cycle = folder.write("cycle.yaml", "resolution:\n  - &a0 [x, x]\n  - &a1 [*a0, *a1, *a0]\n");
  const InputError cyclic = expect_input_error([&] { load_yaml_file(cycle, "scene file"); });
  EXPECT_EQ(cyclic.file(), cycle);
  EXPECT_EQ(cyclic.field(), "document");
  EXPECT_EQ(cyclic.value(), "an alias inside the node it names");
  EXPECT_EQ(cyclic.line(), 3);  // the alias *a1, inside &a1
  // 100 anchors each holding the one before: the root mapping (level 1), its sequence (2), a99 (3) down to a0
  // (102) and the x in a0: 103 levels.
  std::string chain = "resolution:\n  - &a0 [x]\n";
  for (int level = 1; level < 100; ++level)
    chain += "  - &a" + std::to_string(level) + " [*a" + std::to_string(level - 1) + "]\n";
  const std::string deep = folder.write("deep.yaml", chain);
  const InputError nested = expect_input_error([&] { load_yaml_file(deep, "scene file"); });
  EXPECT_EQ(nested.field(), "document");
  EXPECT_NE(nested.value().find("nested 103 levels deep"), std::string::npos) << nested.what();
  // 58 anchors are 61 levels: fine.
  chain = "resolution:\n  - &a0 [x]\n";
  for (int level = 1; level < 58; ++level)
    chain += "  - &a" + std::to_string(level) + " [*a" + std::to_string(level - 1) + "]\n";
  EXPECT_NO_THROW(load_yaml_file(folder.write("fine.yaml", chain), "scene file"));
}

// The alias documents the fuzz targets found (tests/fuzz/regressions: cycles that overflowed the stack, and
// documents whose count through a million shared nodes took seconds) are each refused by the document check.
TEST(YamlFields, TheAliasDocumentsFoundByFuzzingAreRefusedAsDocuments) {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(std::string(VANTAGE_SOURCE_DIR) + "/tests/fuzz/regressions")) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with("yaml_alias_") && !name.starts_with("yaml_slow_aliases_")) continue;
    const InputError error = expect_input_error([&] { load_yaml_file(entry.path().string(), "YAML file"); });
    EXPECT_EQ(error.field(), "document") << name << ": " << error.what();
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

// The nodes a walk of the document meets, aliases expanded: a plain recursive count through yaml-cpp's tree.
std::size_t expanded_nodes(const YAML::Node& node) {
  std::size_t nodes = 1;
  if (node.IsSequence())
    for (const YAML::Node& child : node) nodes += expanded_nodes(child);
  if (node.IsMap())
    for (const auto& entry : node) nodes += expanded_nodes(entry.first) + expanded_nodes(entry.second);
  return nodes;
}

TEST(YamlFields, AliasesCountAsTheNodesTheyExpandToUpToTheLimitOf100000) {
  IoFolder folder;
  // A base of 10 nodes, 9,998 aliases of it and a padding list: 16 + 99,980 + p nodes in all.
  const auto document = [](int padding) {
    std::string text = "base: &b [0, 0, 0, 0, 0, 0, 0, 0, 0]\ncopies: [*b";
    for (int k = 1; k < 9998; ++k) text += ", *b";
    text += "]\npad: [";
    for (int k = 0; k < padding; ++k) text += k ? ", 0" : "0";
    return text + "]\n";
  };
  EXPECT_EQ(expanded_nodes(YAML::Load(document(4))), 100'000u);
  const std::string at_limit = folder.write("at_limit.yaml", document(4));
  EXPECT_EQ(load_yaml_file(at_limit, "test file").mapping({"base", "copies", "pad"}).required("copies").list().size(),
            9998u);
  const std::string over = folder.write("over.yaml", document(5));
  const InputError error = expect_input_error([&] { load_yaml_file(over, "test file"); });
  EXPECT_EQ(error.field(), "document");
  EXPECT_NE(error.expected().find("at most 100000 nodes"), std::string::npos) << error.what();
}

TEST(YamlFields, AnAliasBombIsRefusedAtOnce) {
  IoFolder folder;
  std::string bomb = "resolution:\n  - &a0 [x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level < 9; ++level) {
    bomb += "  - &a" + std::to_string(level) + " [";
    for (int k = 0; k < 8; ++k) bomb += (k ? ", *a" : "*a") + std::to_string(level - 1);
    bomb += "]\n";
  }
  bomb += "bounds: {min: [0, 0, 0], max: [1, 1, 1]}\n";
  const std::string path = folder.write("bomb.yaml", bomb);
  // Refused from the parse events, before anything expands the aliases (a hang would meet the tests' timeout).
  const InputError error = expect_input_error([&] { load_yaml_file(path, "scene file"); });
  EXPECT_EQ(error.field(), "document");
  EXPECT_NE(error.expected().find("aliases expanded"), std::string::npos) << error.what();
  // A few aliases, as people use them for repeated blocks, are fine.
  const std::string modest = folder.write("modest.yaml", "a: &size [1, 2, 3]\nb: *size\nc: *size\n");
  EXPECT_EQ(load_yaml_file(modest, "test file").mapping({"a", "b", "c"}).required("c").list().size(), 3u);
}

TEST(YamlFields, MappingsRefuseUnknownAndRepeatedKeysAndNameMissingOnes) {
  IoFolder folder;
  const std::string path = folder.write("keys.yaml", "near: 1\nfar: 2\nnear: 3\n");
  const YamlValue root = load_yaml_file(path, "test file");
  expect_error(expect_input_error([&] { root.mapping({"near", "far"}); }), 3, "near", "near", "each key at most once");
  expect_error(expect_input_error([&] { root.mapping({"near"}); }), 2, "far", "far", "one of near");
  expect_error(expect_input_error([&] { root.mapping({"far", "near", "tilt"}); }), 3, "near", "near", "at most once");

  const std::string nested = folder.write("nested.yaml", "block:\n  a: 1\n  b: two\nlist: [1, 2]\n");
  const YamlMap top = load_yaml_file(nested, "test file").mapping({"block", "list"});
  expect_error(expect_input_error([&] {
                 top.required("block").mapping({"a", "c"});
               }),
               3, "block.b", "b", "one of a | c");
  const YamlMap block = top.required("block").mapping({"a", "b", "c"});
  expect_error(expect_input_error([&] { block.required("c"); }), 2, "block.c", "missing", "'c'");
  expect_error(expect_input_error([&] { block.required("c", "a c, always"); }), 2, "block.c", "missing", "a c, always");
  EXPECT_FALSE(block.optional("c"));
  expect_error(expect_input_error([&] { top.required("list").mapping({"a"}); }), 4, "list", "[1, 2]",
               "a mapping with keys among a");
  expect_error(expect_input_error([&] { block.value().list("a list of things"); }), 2, "block", "{a: 1, b: two}",
               "a list of things");
}

TEST(YamlFields, ScalarsAreCheckedWithTheirFieldPathAndValueAsWritten) {
  IoFolder folder;
  const std::string path = folder.write("values.yaml",
                                        "objects:\n"
                                        "  - {box: {size: [1, 2, 3]}}\n"
                                        "  - {box: {size: [1, .nan, 3]}}\n"
                                        "  - {box: {size: [1, 2]}}\n"
                                        "numbers: [abc, .inf, -.inf, .nan, 1e3, 0, -2]\n"
                                        "integers: [7, 2.5, 0x10, '', 99999999999999999999, -3]\n"
                                        "flags: [true, false, maybe]\n"
                                        "names: [hrp2, [a, b], ~]\n");
  const YamlMap root = load_yaml_file(path, "test file").mapping({"objects", "numbers", "integers", "flags", "names"});
  const std::vector<YamlValue> objects = root.required("objects").list();
  ASSERT_EQ(objects.size(), 3u);
  const auto size = [](const YamlValue& object) {
    return object.mapping({"box"}).required("box").mapping({"size"}).required("size");
  };
  EXPECT_EQ(size(objects[0]).vector3(), Eigen::Vector3d(1, 2, 3));
  expect_error(expect_input_error([&] { size(objects[1]).vector3(); }), 3, "objects[1].box.size[1]", ".nan",
               "a finite number");
  expect_error(expect_input_error([&] { size(objects[2]).vector3(); }), 4, "objects[2].box.size", "[1, 2]",
               "a list of 3 numbers");

  const std::vector<YamlValue> numbers = root.required("numbers").list();
  expect_error(expect_input_error([&] { numbers[0].number(); }), 5, "numbers[0]", "abc", "a number");
  expect_error(expect_input_error([&] { numbers[1].number(); }), 5, "numbers[1]", ".inf", "a finite number");
  EXPECT_EQ(numbers[1].number_or_infinity(), INFINITY);
  EXPECT_EQ(numbers[2].number_or_infinity(), -INFINITY);
  expect_error(expect_input_error([&] { numbers[3].number_or_infinity(); }), 5, "numbers[3]", ".nan", "a number");
  EXPECT_EQ(numbers[4].number(), 1000.0);
  EXPECT_EQ(numbers[4].positive(), 1000.0);
  expect_error(expect_input_error([&] { numbers[5].positive(); }), 5, "numbers[5]", "0", "a number > 0");
  expect_error(expect_input_error([&] { numbers[6].positive(); }), 5, "numbers[6]", "-2", "a number > 0");

  const std::vector<YamlValue> integers = root.required("integers").list();
  EXPECT_EQ(integers[0].integer(1, 7), 7);
  expect_error(expect_input_error([&] { integers[0].integer(1, 5); }), 6, "integers[0]", "7", "an integer from 1 to 5");
  expect_error(expect_input_error([&] { integers[0].integer(1, 5, "a count of 1 to 5 cats"); }), 6, "integers[0]", "7",
               "a count of 1 to 5 cats");
  for (std::size_t i = 1; i <= 4; ++i)
    expect_error(expect_input_error([&] { integers[i].integer(-1000, 1000); }), 6,
                 "integers[" + std::to_string(i) + "]", integers[i].text(), "an integer from -1000 to 1000");
  EXPECT_EQ(integers[5].integer(-3, 0), -3);

  const std::vector<YamlValue> flags = root.required("flags").list();
  EXPECT_TRUE(flags[0].boolean());
  EXPECT_FALSE(flags[1].boolean());
  expect_error(expect_input_error([&] { flags[2].boolean(); }), 7, "flags[2]", "maybe", "true or false");

  const std::vector<YamlValue> names = root.required("names").list();
  EXPECT_EQ(names[0].string(), "hrp2");
  expect_error(expect_input_error([&] { names[1].string(); }), 8, "names[1]", "[a, b]", "a string");
  expect_error(expect_input_error([&] { names[2].string(); }), 8, "names[2]", "null", "a string");
  // A check of the reader's own ends in fail(), with the same file, line and field.
  const InputError custom = expect_input_error([&] { names[0].fail("a robot we know"); });
  EXPECT_EQ(custom.file(), path);
  expect_error(custom, 8, "names[0]", "hrp2", "a robot we know");
  // The document itself is called "document".
  expect_error(expect_input_error([&] { load_yaml_file(path, "test file").fail("x", "something else"); }), 1,
               "document", "x", "something else");
}

// A camera_info file with one key twice: yaml-cpp keeps both, so the reader must refuse the second.
TEST(YamlFields, RepeatedKeysInACameraFileAreRefused) {
  IoFolder folder;
  const std::string top =
      folder.write("top.yaml",
                   "image_width: 160\nimage_height: 120\nimage_width: 320\n"
                   "camera_matrix: {rows: 3, cols: 3, data: [140, 0, 79.5, 0, 140, 59.5, 0, 0, 1]}\n");
  expect_error(expect_input_error([&] { load_camera(top); }), 3, "image_width", "image_width", "each key at most once");
  const std::string nested =
      folder.write("nested.yaml",
                   "image_width: 160\nimage_height: 120\n"
                   "camera_matrix: {rows: 3, cols: 3, rows: 3, data: [140, 0, 79.5, 0, 140, 59.5, 0, 0, 1]}\n"
                   "vantage:\n  near: 0.1\n  near: 0.2\n");
  expect_error(expect_input_error([&] { load_camera(nested); }), 3, "camera_matrix.rows", "rows",
               "each key at most once");
}

// The robot description: a minimal valid file, then the same with a repeated and with an unknown key.
std::string robot_text(const std::string& stereo_extra = "", const std::string& body_extra = "") {
  return "name: testbot\n"                                          // 1
         "stereo:\n"                                                // 2
         "  image_width: 320\n  image_height: 240\n"                // 3, 4
         "  fx: 540.0\n  fy: 540.0\n  cx: 159.5\n  cy: 119.5\n"     // 5-8
         "  baseline: 0.144\n  min_depth: 0.3\n  max_depth: 3.5\n"  // 9-11
         "  disparity_noise_px: 0.3\n" +                            // 12
         stereo_extra +
         "head:\n  pan_limits_deg: [-45, 45]\n  tilt_limits_deg: [-30, 45]\n  waist_limits_deg: [-180, 180]\n"
         "  camera_heights: [1.4, 1.1]\n"
         "body:\n  radius: 0.25\n  height: 1.45\n" +
         body_extra + "recognition:\n  min_range: 0.6\n  max_range: 2.6\n";
}

TEST(YamlFields, RepeatedAndUnknownKeysInARobotFileAreRefused) {
  IoFolder folder;
  const robots::RobotDescription robot = robots::load_robot(folder.write("robot.yaml", robot_text()));
  EXPECT_EQ(robot.name, "testbot");
  EXPECT_EQ(robot.stereo.baseline, 0.144);
  EXPECT_EQ(robot.camera_heights, (std::vector<double>{1.4, 1.1}));
  const std::string twice = folder.write("twice.yaml", robot_text("  baseline: 0.2\n"));
  expect_error(expect_input_error([&] { robots::load_robot(twice); }), 13, "stereo.baseline", "baseline",
               "each key at most once");
  const std::string typo = folder.write("typo.yaml", robot_text("", "  raduis: 0.3\n"));
  expect_error(expect_input_error([&] { robots::load_robot(typo); }), 21, "body.raduis", "raduis",
               "one of radius | height");
}

// Issue 19, found by fuzzing (tests/fuzz/regressions/robot_camera_path_too_long.yaml): a camera path longer than
// the system takes made std::filesystem throw from the check that names the field; now it is that field's error.
TEST(YamlFields, ACameraPathTooLongForTheSystemIsTheFieldsError) {
  IoFolder folder;
  const std::string found = std::string(VANTAGE_SOURCE_DIR) + "/tests/fuzz/regressions/robot_camera_path_too_long.yaml";
  const InputError fuzzed = expect_input_error([&] { robots::load_robot(found); });
  EXPECT_EQ(fuzzed.field(), "stereo.camera") << fuzzed.what();
  const std::string long_name = "/" + std::string(5000, 'a');
  const std::string long_path = folder.write("long.yaml", "name: r\nstereo:\n  camera: " + long_name + "\n");
  expect_error(expect_input_error([&] { robots::load_robot(long_path); }), 3, "stereo.camera", long_name,
               "a camera file (relative to the robot file)");
}

// Issue 19, found by fuzzing (tests/fuzz/regressions/robot_disparity_overflow.yaml): a baseline of 37 digits made
// the nearest disparity fx·b/min_depth overflow int (undefined behaviour). A head whose min_depth puts that
// disparity at or beyond the image width is refused: nearer points are in one image only.
TEST(YamlFields, AMinDepthWhoseDisparityPassesTheImageWidthIsRefused) {
  IoFolder folder;
  const std::string found = std::string(VANTAGE_SOURCE_DIR) + "/tests/fuzz/regressions/robot_disparity_overflow.yaml";
  EXPECT_EQ(expect_input_error([&] { robots::load_robot(found); }).field(), "stereo.min_depth");
  // 540 · 0.144 / min_depth against 320 px: 0.2 m gives 388.8 px (refused), 0.25 m gives 311 px (read).
  std::string text = robot_text();
  const std::string original = "  min_depth: 0.3\n";
  ASSERT_NE(text.find(original), std::string::npos);
  const std::string refused = folder.write("near.yaml", std::string(text).replace(text.find(original), original.size(),
                                                                                  "  min_depth: 0.2\n"));
  const InputError error = expect_input_error([&] { robots::load_robot(refused); });
  EXPECT_EQ(error.line(), 10) << error.what();
  EXPECT_EQ(error.field(), "stereo.min_depth") << error.what();
  EXPECT_NE(error.expected().find("below the image width (320 px)"), std::string::npos) << error.what();
  const std::string read = folder.write("far.yaml", std::string(text).replace(text.find(original), original.size(),
                                                                              "  min_depth: 0.25\n"));
  EXPECT_EQ(robots::load_robot(read).stereo.min_depth, 0.25);
}

// ----------------------------------------------------------------------------------------------------------
// Images

// 4 × 3: row 0 background, unknown, occupied, out of range; row 1 landmark 7, landmark 7, landmark 300,
// background; row 2 occupied everywhere. Depths chosen to exercise the millimetre conversion.
LabelImage sample_image() {
  LabelImage image;
  image.width = 4;
  image.height = 3;
  using P = PixelClass;
  image.classes = {P::background, P::unknown,  P::occupied,   P::out_of_range, P::landmark, P::landmark,
                   P::landmark,   P::background, P::occupied, P::occupied,    P::occupied, P::occupied};
  image.landmark_ids = {0, 0, 0, 0, 7, 7, 300, 0, 0, 0, 0, 0};
  const float inf = std::numeric_limits<float>::infinity();
  image.depths = {inf, 1.234f, 2.0f, 10.5f, 0.5f, 0.5f, 65.535f, inf, 70.0f, 0.0002f, 3.0f, 3.0f};
  image.ranges = image.depths;
  return image;
}

TEST(ImageIo, RawLabelsRoundTrip) {
  IoFolder folder;
  const auto path = folder.file("labels.png");
  write_raw_label_png(sample_image(), path);
  const auto png = test::read_png(path);
  ASSERT_TRUE(png.ok);
  EXPECT_EQ(png.width, 4);
  EXPECT_EQ(png.height, 3);
  EXPECT_EQ(png.bit_depth, 8);
  EXPECT_EQ(png.colour_type, PNG_COLOR_TYPE_RGB);
  // R = the class code of engine/evaluator.h, G:B = the landmark id (300 = 1 × 256 + 44).
  EXPECT_EQ(png.sample(1, 0, 0), 1u);  // unknown
  EXPECT_EQ(png.sample(2, 0, 0), 2u);  // occupied
  EXPECT_EQ(png.sample(3, 0, 0), 4u);  // out of range
  EXPECT_EQ(png.sample(0, 1, 0), 3u);  // landmark 7
  EXPECT_EQ(png.sample(0, 1, 1), 0u);
  EXPECT_EQ(png.sample(0, 1, 2), 7u);
  EXPECT_EQ(png.sample(2, 1, 1), 1u);  // landmark 300
  EXPECT_EQ(png.sample(2, 1, 2), 44u);
  EXPECT_EQ(png.sample(3, 1, 0), 0u);  // background
}

TEST(ImageIo, RgbPicturesKeepTheirPixelsAndRowOrder) {
  IoFolder folder;
  // 3 × 2, every pixel different, row 0 on top.
  const std::vector<Rgb> pixels = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {1, 2, 3}, {250, 251, 252}, {0, 0, 0}};
  const auto path = folder.write("picture.png", encode_rgb_png(3, 2, pixels));
  const auto png = test::read_png(path);
  ASSERT_TRUE(png.ok);
  EXPECT_EQ(png.width, 3);
  EXPECT_EQ(png.height, 2);
  EXPECT_EQ(png.bit_depth, 8);
  EXPECT_EQ(png.colour_type, PNG_COLOR_TYPE_RGB);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) {
      const Rgb& expected = pixels[std::size_t(y) * 3 + std::size_t(x)];
      EXPECT_EQ(png.sample(x, y, 0), expected.r) << x << ", " << y;
      EXPECT_EQ(png.sample(x, y, 1), expected.g) << x << ", " << y;
      EXPECT_EQ(png.sample(x, y, 2), expected.b) << x << ", " << y;
    }
  EXPECT_THROW(encode_rgb_png(2, 2, pixels), std::invalid_argument);
  EXPECT_THROW(encode_rgb_png(0, 6, pixels), std::invalid_argument);
}

TEST(ImageIo, DepthInMillimetres) {
  IoFolder folder;
  const auto path = folder.file("depth.png");
  EXPECT_EQ(write_depth_png(sample_image(), path), 2);  // 70 m and 0.2 mm do not fit
  const auto png = test::read_png(path);
  ASSERT_TRUE(png.ok);
  EXPECT_EQ(png.width, 4);
  EXPECT_EQ(png.height, 3);
  EXPECT_EQ(png.bit_depth, 16);
  EXPECT_EQ(png.colour_type, PNG_COLOR_TYPE_GRAY);
  EXPECT_EQ(png.sample(0, 0, 0), 0u);      // background: no hit
  EXPECT_EQ(png.sample(1, 0, 0), 1234u);   // 1.234 m
  EXPECT_EQ(png.sample(3, 0, 0), 10500u);  // out of range is still a hit with a depth
  EXPECT_EQ(png.sample(0, 1, 0), 500u);
  EXPECT_EQ(png.sample(2, 1, 0), 65535u);  // 65.535 m, the deepest that fits
  EXPECT_EQ(png.sample(0, 2, 0), 0u);      // 70 m: too deep, written as 0 and counted
  EXPECT_EQ(png.sample(1, 2, 0), 0u);      // 0.2 mm would read as 1 mm or "no hit"
  EXPECT_EQ(png.sample(2, 2, 0), 3000u);
}

TEST(ImageIo, FalseColourImageWithLegend) {
  IoFolder folder;
  const auto path = folder.file("view.png");
  const LabelImage image = sample_image();
  write_label_png(image, path);
  const auto png = test::read_png(path);
  ASSERT_TRUE(png.ok);
  EXPECT_EQ(png.colour_type, PNG_COLOR_TYPE_RGB);
  // The view scaled up by a whole factor (4 px wide: to about 480, at most 8 times), the legend below it.
  const int scale = label_view_scale(image);
  EXPECT_EQ(scale, 8);
  EXPECT_EQ(png.width, image.width * scale);
  EXPECT_EQ(png.height, image.height * scale + label_legend_height(image));
  EXPECT_GT(label_legend_height(image), 0);
  const auto colour = [&](int x, int y) {
    return std::array<unsigned, 3>{png.sample(x, y, 0), png.sample(x, y, 1), png.sample(x, y, 2)};
  };
  // Each view pixel is a block of scale × scale equal pixels (nearest neighbour: labels never blend), and its
  // colour is its class's base colour times one light factor in [0.3, 1] (shading dims, never changes the hue).
  for (int j = 0; j < image.height; ++j)
    for (int i = 0; i < image.width; ++i) {
      const std::size_t k = std::size_t(j) * std::size_t(image.width) + std::size_t(i);
      const auto seen = colour(i * scale, j * scale);
      EXPECT_EQ(colour(i * scale + scale - 1, j * scale + scale - 1), seen) << i << ", " << j;
      const Rgb base = label_colour(image.classes[k], image.landmark_ids[k]);
      const unsigned top = std::max({base.r, base.g, base.b});
      if (top == 0) {
        EXPECT_EQ(seen, (std::array<unsigned, 3>{0, 0, 0})) << "background is black";
        continue;
      }
      const double light = double(std::max({seen[0], seen[1], seen[2]})) / top;
      EXPECT_GE(light, 0.3 - 0.01) << i << ", " << j;
      EXPECT_LE(light, 1.0 + 0.01) << i << ", " << j;
      EXPECT_NEAR(seen[0], base.r * light, 1.5) << i << ", " << j;
      EXPECT_NEAR(seen[1], base.g * light, 1.5) << i << ", " << j;
      EXPECT_NEAR(seen[2], base.b * light, 1.5) << i << ", " << j;
    }
  // Pixels of one class at one depth look the same; the nearer of two is the brighter.
  EXPECT_EQ(colour(0 * scale, 1 * scale), colour(1 * scale, 1 * scale));  // landmark 7, both at 0.5 m
  EXPECT_GT(colour(2 * scale, 0)[0], colour(0, 2 * scale)[0]);            // occupied at 2 m brighter than at 70 m
  // The palette: every class and the two ids apart.
  std::set<Rgb, bool (*)(const Rgb&, const Rgb&)> bases([](const Rgb& a, const Rgb& b) {
    return std::tie(a.r, a.g, a.b) < std::tie(b.r, b.g, b.b);
  });
  for (const PixelClass c : {PixelClass::background, PixelClass::unknown, PixelClass::occupied, PixelClass::out_of_range})
    bases.insert(label_colour(c));
  bases.insert(label_colour(PixelClass::landmark, 7));
  bases.insert(label_colour(PixelClass::landmark, 300));
  EXPECT_EQ(bases.size(), 6u);
  // The legend shows a swatch of every class and id in the view (their base colours), on a white ground.
  std::set<std::array<unsigned, 3>> legend_colours;
  for (int y = image.height * scale; y < png.height; ++y)
    for (int x = 0; x < png.width; ++x) legend_colours.insert(colour(x, y));
  for (const Rgb& base : bases) EXPECT_TRUE(legend_colours.contains({base.r, base.g, base.b})) << int(base.r);
  EXPECT_TRUE(legend_colours.contains({255, 255, 255}));
}

// With the camera and pose, each surface is lit by its normal: the floor and two walls of a room corner, all at
// similar depths, get three different light factors.
TEST(ImageIo, ShadingByNormalSetsFloorAndWallsApart) {
  World world(Eigen::Vector3d(0, 0, 0), 0.1, Eigen::Vector3i(40, 40, 20), Cell::free());
  world.fill({0, 0, 0}, {40, 40, 1}, Cell::occupied());    // floor
  world.fill({30, 0, 0}, {31, 40, 20}, Cell::occupied());  // wall facing -x
  world.fill({0, 30, 0}, {40, 31, 20}, Cell::occupied());  // wall facing -y
  Camera camera;
  camera.width = 80, camera.height = 60, camera.fx = camera.fy = 40, camera.cx = 39.5, camera.cy = 29.5;
  const Pose pose = pose_looking_at({1.0, 1.0, 1.2}, {3.0, 3.0, 0.6});
  const LabelImage image = make_evaluator("reference", world)->render(camera, pose);
  const std::string bytes = encode_label_png(image, LabelShading{camera, pose});
  IoFolder folder;
  const auto png = test::read_png(folder.write("shaded.png", bytes));
  ASSERT_TRUE(png.ok);
  const int scale = label_view_scale(image);
  // Classify each pixel by the surface its ray meets (the hit point's coordinates), then collect the shades.
  std::map<int, std::set<unsigned>> shades;  // 0 floor, 1 wall x, 2 wall y
  for (int j = 0; j < camera.height; ++j)
    for (int i = 0; i < camera.width; ++i) {
      const std::size_t k = std::size_t(j) * camera.width + i;
      if (image.classes[k] != PixelClass::occupied) continue;
      const Eigen::Vector3d p = pose * (camera.ray_direction(i, j) * double(image.depths[k]));
      const int surface = std::abs(p.z() - 0.1) < 1e-3 ? 0 : std::abs(p.x() - 3.0) < 1e-3 ? 1 : std::abs(p.y() - 3.0) < 1e-3 ? 2 : -1;
      if (surface >= 0) shades[surface].insert(png.sample(i * scale, j * scale, 0));
    }
  ASSERT_EQ(shades.size(), 3u);
  const auto median = [](const std::set<unsigned>& values) { return *std::next(values.begin(), values.size() / 2); };
  EXPECT_GT(std::abs(int(median(shades[0])) - int(median(shades[1]))), 15);
  EXPECT_GT(std::abs(int(median(shades[0])) - int(median(shades[2]))), 15);
  EXPECT_GT(std::abs(int(median(shades[1])) - int(median(shades[2]))), 5);
}

TEST(ImageIo, DepthPreviewIsColourMappedWithABar) {
  IoFolder folder;
  const LabelImage image = sample_image();
  const auto png = test::read_png(folder.write("preview.png", encode_depth_preview_png(image)));
  ASSERT_TRUE(png.ok);
  const int scale = label_view_scale(image);
  EXPECT_GT(png.width, image.width * scale);  // the colour bar at the right
  // No hit is black; the nearest hit (0.0002 m) is viridis's dark end, the farthest (70 m) its yellow end.
  EXPECT_EQ(png.sample(0, 0, 0) + png.sample(0, 0, 1) + png.sample(0, 0, 2), 0u);
  const cv::Vec3b near = figure::viridis(0.0), far = figure::viridis(1.0);
  EXPECT_EQ(png.sample(1 * scale, 2 * scale, 2), unsigned(near[0]));  // PNG is RGB; viridis() is BGR
  EXPECT_EQ(png.sample(0 * scale, 2 * scale, 0), unsigned(far[2]));
}

// Figures (8-bit BGR or grey cv::Mat, whole or a region of a larger one) go through the engine's libpng writer:
// OpenCV's own decoder must read back every pixel as drawn, and anything else is refused.
TEST(ImageIo, FigurePngsDecodeToThePixelsDrawnAndOtherTypesAreRefused) {
  cv::Mat bgr(5, 7, CV_8UC3), grey(4, 3, CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(10 * x), uchar(40 * y), uchar(x + 7 * y));
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) grey.at<uchar>(y, x) = uchar(60 * y + x);
  const cv::Mat region = bgr(cv::Rect(2, 1, 4, 3));  // rows not contiguous in memory
  for (const cv::Mat& drawn : {bgr, grey, region}) {
    const std::string bytes = figure::encode_png(drawn);
    const cv::Mat read = cv::imdecode(std::vector<uchar>(bytes.begin(), bytes.end()), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(read.type(), drawn.type());
    ASSERT_EQ(read.size(), drawn.size());
    EXPECT_EQ(cv::norm(read, drawn, cv::NORM_INF), 0.0);
  }
  EXPECT_THROW(figure::encode_png(cv::Mat(2, 2, CV_16UC1, cv::Scalar(1))), std::invalid_argument);
  EXPECT_THROW(figure::encode_png(cv::Mat(2, 2, CV_8UC4, cv::Scalar(1))), std::invalid_argument);
  EXPECT_THROW(figure::encode_png(cv::Mat()), std::invalid_argument);
}

TEST(ImageIo, FailedWriteLeavesNoFile) {
  IoFolder folder;
  const auto missing_folder = folder.file("no_such_folder/view.png");
  EXPECT_EQ(expect_input_error([&] { write_label_png(sample_image(), missing_folder); }).file(), missing_folder);
  // Of several files written together, none appears when one fails.
  const auto good = folder.file("good.png");
  EXPECT_THROW(write_files_atomically({{good, "first"}, {missing_folder, "second"}}), InputError);
  EXPECT_TRUE(folder.names().empty());
  LabelImage mismatched = sample_image();
  mismatched.depths.pop_back();
  EXPECT_THROW(encode_depth_png(mismatched), std::invalid_argument);
}

}  // namespace
}  // namespace vantage
