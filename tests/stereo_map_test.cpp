// The simulated head through the real disparity path, judged against the ground truth: depth from matching the
// rendered textured images against the renderer's own depth, and the map `vantage map` builds against the truth's
// visible surface; the same sequence through a recording and through video files gives the same map; Ctrl-C
// leaves a complete map of the frames so far; bad input is one line and exit 2.
#include "engine/evaluator.h"
#include "engine/octomap_io.h"
#include "engine/pose_io.h"
#include "engine/scene.h"
#include "robots/rendered_stereo.h"
#include "robots/robot_description.h"
#include "robots/stereo_matching.h"
#include "tests/test_folder.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace vantage::robots {
namespace {

namespace fs = std::filesystem;

const std::string kSource = VANTAGE_SOURCE_DIR;
const std::string kRoom = kSource + "/assets/scenes/search_room.yaml";
const std::string kRobot = kSource + "/robots/hrp2.yaml";

// Views of the search room from its open western half and from the flanks: walls, floor, both obstacles.
std::vector<Pose> room_views(const RobotDescription& robot) {
  std::vector<Pose> poses;
  const Eigen::Vector3d spots[] = {{1.0, 2.0, 1.4}, {2.5, 3.2, 1.4}, {2.5, 0.8, 1.1}};
  for (const Eigen::Vector3d& spot : spots)
    for (const double pan_deg : {-60.0, -20.0, 20.0, 60.0})
      poses.push_back(pose_from_pan_tilt(spot, pan_deg * M_PI / 180, 25 * M_PI / 180) *
                      Eigen::Translation3d(-robot.stereo.baseline / 2, 0, 0));
  return poses;
}

double median(std::vector<double> values) {
  if (values.empty()) return NAN;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

TEST(StereoSimulation, MatchedDepthOfTheTexturedRoomIsWithinTwoPercent) {
  const World truth = load_scene(kRoom);
  RobotDescription robot = load_robot(kRobot);
  const auto renderer = make_evaluator("reference", truth);
  std::vector<double> relative_errors;
  std::size_t surface_pixels = 0;
  for (const Pose& left : room_views(robot)) {
    LabelImage labels;
    const StereoImages pair = render_stereo_pair(*renderer, truth, robot.stereo, left,
                                                 left * Eigen::Translation3d(robot.stereo.baseline, 0, 0), &labels);
    const cv::Mat disparity = match_disparity(pair.left, pair.right, robot.stereo.matching);
    const Camera& camera = robot.stereo.camera;
    const double fb = camera.fx * robot.stereo.baseline;
    for (int v = 0; v < camera.height; ++v)
      for (int u = 0; u < camera.width; ++u) {
        const float true_depth = labels.depths[std::size_t(v) * camera.width + u];
        if (!std::isfinite(true_depth) || true_depth > robot.stereo.max_depth) continue;
        ++surface_pixels;
        const float d = disparity.at<float>(v, u);
        if (std::isnan(d)) continue;
        relative_errors.push_back(std::abs(fb / d - true_depth) / true_depth);
      }
  }
  const double density = double(relative_errors.size()) / double(surface_pixels);
  const double median_error = median(relative_errors);
  RecordProperty("density", std::to_string(density));
  RecordProperty("median_relative_depth_error", std::to_string(median_error));
  std::printf("matched %.4f of %zu surface pixels, median relative depth error %.5f\n", density, surface_pixels,
              median_error);
  EXPECT_GT(density, 0.7);
  EXPECT_LE(median_error, 0.02);
}

using MapFolder = TestFolder;

std::string write_trajectory(const std::string& path, const std::vector<Pose>& poses) {
  std::ofstream out(path);
  for (std::size_t k = 0; k < poses.size(); ++k) out << format_tum_line({double(k) / 10.0, poses[k]}) << "\n";
  return path;
}

// The truth's surface voxels the views see within the stereo range: the voxel behind each pixel's hit.
std::set<std::int64_t> visible_surface(const World& truth, const RobotDescription& robot, const std::vector<Pose>& poses) {
  const auto renderer = make_evaluator("reference", truth);
  const Camera& camera = robot.stereo.camera;
  std::set<std::int64_t> voxels;
  for (const Pose& pose : poses) {
    const LabelImage image = renderer->render(camera, pose);
    for (int v = 0; v < camera.height; ++v)
      for (int u = 0; u < camera.width; ++u) {
        const float depth = image.depths[std::size_t(v) * camera.width + u];
        if (!std::isfinite(depth) || depth < robot.stereo.min_depth || depth > robot.stereo.max_depth) continue;
        const Eigen::Vector3d ray = camera.ray_direction(u, v);
        const Eigen::Vector3d hit = pose * (ray * depth) + pose.linear() * ray.normalized() * 1e-4;
        const auto voxel = truth.voxel_at(hit);
        if (voxel && truth.at(*voxel).is_solid())
          voxels.insert((std::int64_t(voxel->z()) * truth.dims().y() + voxel->y()) * truth.dims().x() + voxel->x());
      }
  }
  return voxels;
}

TEST(MapCommand, TheSimulatedSequenceMapsTheVisibleSurfaceAndRecordedAndLiveGiveTheSameMap) {
  MapFolder folder;
  const World truth = load_scene(kRoom);
  const RobotDescription robot = load_robot(kRobot);
  const std::vector<Pose> poses = room_views(robot);
  const std::string trajectory = write_trajectory(folder.file("views.tum"), poses);
  const std::string bounds = "0,0,0,6,4,1.5";
  const CliRun sim = folder.run({"map", "--source", "sim:" + kRoom, "--robot", kRobot, "--trajectory", trajectory,
                                 "--stride", "1", "--out", folder.file("sim.bt"), "--record", folder.file("recording"),
                                 "--video", folder.file("left.mkv") + "," + folder.file("right.mkv"), "--report",
                                 folder.file("sim.json")});
  ASSERT_EQ(sim.status, 0) << sim.err;
  const nlohmann::json report = nlohmann::json::parse(read_text(folder.file("sim.json")));
  EXPECT_EQ(report["frames"], poses.size());

  // Against the truth: the map's grid is the scene's (same bounds and resolution).
  const World map = load_octomap(folder.file("sim.bt"), truth.bounds());
  ASSERT_EQ(map.dims(), truth.dims());
  const std::set<std::int64_t> visible = visible_surface(truth, robot, poses);
  // Within one voxel: stereo depth is good to 1-2 % (2-7 cm over the room's 1-3.5 m), a 5 cm voxel's size, so a
  // surface point lands in the voxel in front of the face as often as in the one behind it.
  const auto near = [](const World& world, const Eigen::Vector3i& v, const auto& predicate) {
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3i n = v + Eigen::Vector3i(dx, dy, dz);
          if (world.contains(n) && predicate(world.at(n), n)) return true;
        }
    return false;
  };
  std::size_t occupied = 0, falsely_occupied = 0, falsely_occupied_strict = 0;
  for (int z = 0; z < map.dims().z(); ++z)
    for (int y = 0; y < map.dims().y(); ++y)
      for (int x = 0; x < map.dims().x(); ++x) {
        if (!map.at({x, y, z}).is_solid()) continue;
        ++occupied;
        falsely_occupied_strict += truth.at({x, y, z}).is_free();
        falsely_occupied += !near(truth, {x, y, z}, [](const Cell& cell, const Eigen::Vector3i&) { return cell.is_solid(); });
      }
  std::size_t found = 0, found_strict = 0;
  for (const std::int64_t index : visible) {
    const Eigen::Vector3i v(int(index % truth.dims().x()), int(index / truth.dims().x() % truth.dims().y()),
                            int(index / (std::int64_t(truth.dims().x()) * truth.dims().y())));
    found_strict += map.at(v).is_solid();
    found += near(map, v, [](const Cell& cell, const Eigen::Vector3i&) { return cell.is_solid(); });
  }
  const double recall = double(found) / double(visible.size());
  const double false_share = double(falsely_occupied) / double(occupied);
  std::printf("visible %zu, occupied %zu: recall %.4f (strict %.4f), falsely occupied %.4f (strict %.4f)\n",
              visible.size(), occupied, recall, double(found_strict) / double(visible.size()), false_share,
              double(falsely_occupied_strict) / double(occupied));
  RecordProperty("visible_surface_voxels", std::to_string(visible.size()));
  RecordProperty("recall", std::to_string(recall));
  RecordProperty("falsely_occupied_share", std::to_string(false_share));
  EXPECT_GT(visible.size(), 5000u);
  EXPECT_GE(recall, 0.90);
  EXPECT_LE(false_share, 0.02);

  const CliRun recorded = folder.run({"map", "--source", "recorded:" + folder.file("recording"), "--robot", kRobot,
                                      "--bounds", bounds, "--stride", "1", "--out", folder.file("recorded.bt")});
  ASSERT_EQ(recorded.status, 0) << recorded.err;
  const CliRun live = folder.run({"map", "--source", "live:" + folder.file("left.mkv") + "," + folder.file("right.mkv"),
                                  "--robot", kRobot, "--trajectory", folder.file("recording") + "/trajectory.tum",
                                  "--bounds", bounds, "--stride", "1", "--out", folder.file("live.bt")});
  ASSERT_EQ(live.status, 0) << live.err;
  const std::string sim_bytes = read_text(folder.file("sim.bt"));
  EXPECT_EQ(read_text(folder.file("recorded.bt")), sim_bytes);
  EXPECT_EQ(read_text(folder.file("live.bt")), sim_bytes);
}

TEST(MapCommand, CtrlCStopsAfterTheCurrentFrameWithACompleteMap) {
  MapFolder folder;
  const RobotDescription robot = load_robot(kRobot);
  std::vector<Pose> poses;
  for (int k = 0; k < 400; ++k) poses.push_back(room_views(robot)[std::size_t(k) % 12]);
  const std::string trajectory = write_trajectory(folder.file("long.tum"), poses);
  const std::string command = std::string("exec '") + VANTAGE_CLI_PATH + "' map --source 'sim:" + kRoom +
                              "' --robot '" + kRobot + "' --trajectory '" + trajectory + "' --out '" +
                              folder.file("map.bt") + "' --progress > '" + folder.file("out.txt") + "' 2> '" +
                              folder.file("err.txt") + "'";
  const pid_t child = ::fork();
  if (child == 0) {
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Interrupt once a progress line ("map: N / 400 frames, ...", cli/progress.h) shows a few frames done.
  const auto frames_done = [&] {
    const std::string err = read_text(folder.file("err.txt"));
    std::size_t most = 0;
    for (std::size_t at = err.find("map: "); at != std::string::npos; at = err.find("map: ", at + 1))
      most = std::max<std::size_t>(most, std::strtoul(err.c_str() + at + 5, nullptr, 10));
    return most;
  };
  for (int k = 0; k < 600 && frames_done() < 3; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(child, SIGINT);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130) << read_text(folder.file("err.txt"));
  const std::string out = read_text(folder.file("out.txt"));
  EXPECT_NE(out.find("stopped by Ctrl-C after"), std::string::npos) << out;
  const World map = load_octomap(folder.file("map.bt"));
  EXPECT_GT(map.voxel_count(), 0);
}

TEST(MapCommand, BadInputIsOneLineAndExitTwo) {
  MapFolder folder;
  fs::create_directories(folder.file("empty/left"));
  fs::create_directories(folder.file("empty/right"));
  ASSERT_EQ(::mkfifo(folder.file("stalled.mkv").c_str(), 0600), 0);
  // Its second pose (the file's third line) is outside the room: named by file and line before any frame renders.
  std::ofstream(folder.file("astray.tum")) << "# t tx ty tz qx qy qz qw\n0 1 1 1 0 0 0 1\n1 1 100 1 0 0 0 1\n";
  // The left camera 10 cm west of the east wall, the right one (14.4 cm to its +x) inside it.
  std::ofstream(folder.file("astray_right.tum")) << "0 5.8 2 1 0 0 0 1\n";
  const std::pair<std::vector<std::string>, std::string> cases[] = {
      {{"--source", "recorded:" + folder.file("missing"), "--bounds", "0,0,0,1,1,1"}, "missing"},
      {{"--source", "recorded:" + folder.file("empty"), "--bounds", "0,0,0,1,1,1"}, "at least one image"},
      {{"--source", "tape:x"}, "field 'source'"},
      {{"--source", "sim:" + kRoom, "--resolution", "0"}, "resolution"},
      {{"--source", "live:" + folder.file("nothing.mkv"), "--bounds", "0,0,0,1,1,1"}, "nothing.mkv"},
      {{"--source", "sim:" + kRoom, "--record", folder.file("empty")}, "does not exist yet"},
      {{"--source", "sim:" + kRoom, "--bounds", "4,0,0,6,4,1.5"}, "a camera inside the map"},
      {{"--source", "sim:" + kRoom, "--bounds", "0,0,0,6000,4000,1.5"}, "400 million voxels"},
      {{"--source", "sim:" + kRoom, "--trajectory", folder.file("astray.tum")},
       "astray.tum:3: field 'pose' value '1 100 1 (left camera outside_world)'"},
      {{"--source", "sim:" + kRoom, "--trajectory", folder.file("astray_right.tum")},
       "(right camera inside_occupied)': expected both cameras in free voxels"},
      // A pipe nobody writes: the device stalls, and is named after the timeout.
      {{"--source", "live:" + folder.file("stalled.mkv"), "--bounds", "0,0,0,1,1,1"}, "stalled"},
  };
  for (const auto& [arguments, expected] : cases) {
    std::vector<std::string> all = {"map", "--robot", kRobot, "--out", folder.file("map.bt")};
    all.insert(all.end(), arguments.begin(), arguments.end());
    const CliRun run = folder.run(all);
    EXPECT_EQ(run.status, 2) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_NE(run.err.find(expected), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(folder.file("map.bt"))) << run.err;
  }
  // Nothing half-written is left beside the outputs either (recordings, videos and images are written under
  // temporary names until the run ends well).
  for (const auto& entry : fs::directory_iterator(folder.file("")))
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos) << entry.path();
}

TEST(CalibrateCommand, SwappedCamerasAreRefused) {
  MapFolder folder;
  const std::string data = "/usr/share/doc/opencv-doc/examples/data";
  const CliRun run = folder.run({"calibrate", "--left", data + "/right[0-9]*.jpg", "--right", data + "/left[0-9]*.jpg",
                                 "--board", "9x6", "--square", "0.025", "--out", folder.file("stereo.yaml")});
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_NE(run.err.find("swapped"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(folder.file("stereo.yaml")));
}

}  // namespace
}  // namespace vantage::robots
