// The robot driver protocol (robots/driver_robot.h): the lines Vantage sends, what it makes of the replies, a
// planner episode end to end through the README's example driver, and drivers that misbehave.
#include "engine/error.h"
#include "robots/driver_robot.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace vantage::robots {
namespace {

namespace fs = std::filesystem;

const std::string kSource = VANTAGE_SOURCE_DIR;
const std::string kRoom = kSource + "/assets/scenes/search_room.yaml";

std::string read_text(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

class DriverFolder {
 public:
  DriverFolder() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("vantage_driver_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~DriverFolder() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // A driver in Python from `body`, which reads the requests as `request` and sets `reply`; every request line
  // is logged to log.jsonl.
  std::string driver(const std::string& body) const {
    std::ofstream(file("driver.py")) << "import json, sys\n"
                                        "log = open(" << "'" << file("log.jsonl") << "', 'w')\n"
                                        "for line in sys.stdin:\n"
                                        "    log.write(line); log.flush()\n"
                                        "    request = json.loads(line)\n"
                                        "    if request['op'] == 'bye': break\n"
                                     << body << "    print(json.dumps(reply), flush=True)\n";
    return "python3 '" + file("driver.py") + "'";
  }
  std::vector<nlohmann::json> log() const {
    std::vector<nlohmann::json> lines;
    std::istringstream stream(read_text(file("log.jsonl")));
    for (std::string line; std::getline(stream, line);) lines.push_back(nlohmann::json::parse(line));
    return lines;
  }

 private:
  fs::path path_;
};

RobotDescription small_head() {
  RobotDescription robot;
  robot.name = "test_head";
  robot.stereo.camera.width = 64;
  robot.stereo.camera.height = 48;
  robot.stereo.camera.fx = robot.stereo.camera.fy = 60;
  robot.stereo.camera.cx = 31.5;
  robot.stereo.camera.cy = 23.5;
  robot.stereo.baseline = 0.1;
  robot.stereo.min_depth = 0.2;
  robot.stereo.max_depth = 10;
  robot.stereo.matching.num_disparities = 16;
  return robot;
}

TEST(DriverRobot, SpeaksTheProtocolAndTriangulatesTheFramesItIsSent) {
  DriverFolder folder;
  // A textured left image and the right one shifted by 6 px: a wall at z = f·b/6 = 1 m.
  cv::Mat texture(48, 64 + 6, CV_8UC1);
  cv::randu(texture, 0, 256);
  cv::imwrite(folder.file("l.png"), texture(cv::Rect(0, 0, 64, 48)));
  cv::imwrite(folder.file("r.png"), texture(cv::Rect(6, 0, 64, 48)));
  const std::string command = folder.driver(
      "    if request['op'] == 'hello':\n"
      "        reply = {'ok': True, 'head': {'x': 1, 'y': 2, 'z': 1.5, 'pan_deg': 0, 'tilt_deg': 0, 'waist_deg': 90}}\n"
      "    elif request['op'] == 'move':\n"
      "        head = dict(request['head']); head['x'] -= 0.5\n"
      "        reply = {'ok': True, 'reached': {'head': head}, 'completed': False, 'walked': 0.7, 'blocked': [3, 2]}\n"
      "    else:\n"
      "        reply = {'ok': True, 'frame': {'left': '" + folder.file("l.png") + "', 'right': '" + folder.file("r.png") +
      "', 'stamp': 1.0}}\n");
  const RobotDescription robot = small_head();
  HeadConfiguration start;
  start.z = 1.5;
  {
    DriverRobot driver(command, robot, start, 1);
    // The driver's own idea of where the robot stands wins over the start Vantage proposed.
    EXPECT_EQ(driver.state().head.x, 1);
    EXPECT_NEAR(driver.state().head.waist, M_PI / 2, 1e-12);
    Motion motion;
    motion.head = driver.state().head;
    motion.head.x = 3;
    motion.path = {{1, 2}, {3, 2}};
    motion.path_length = 2;
    const MotionResult result = driver.execute(motion);
    EXPECT_FALSE(result.completed);
    EXPECT_EQ(result.walked, 0.7);
    ASSERT_TRUE(result.blocked);
    EXPECT_EQ(*result.blocked, Eigen::Vector2d(3, 2));
    EXPECT_EQ(driver.state().head.x, 2.5);
    const StereoFrame frame = driver.capture();
    ASSERT_GT(frame.points.size(), 1000u);
    // The head looks along +y (waist 90°): every point of the wall lies 1 m ahead of the left camera.
    const Pose left = left_camera_pose(robot, driver.state().head);
    std::size_t on_wall = 0;
    for (const Eigen::Vector3d& point : frame.points) on_wall += std::abs((left.inverse() * point).z() - 1.0) < 0.02;
    // The 6 leftmost columns (9 % of the image) have no match in the right image; the rest lie on the wall.
  EXPECT_GT(double(on_wall) / double(frame.points.size()), 0.85);
  }
  const std::vector<nlohmann::json> log = folder.log();
  ASSERT_EQ(log.size(), 4u);
  EXPECT_EQ(log[0]["op"], "hello");
  EXPECT_EQ(log[0]["protocol"], "vantage-robot/1");
  EXPECT_EQ(log[0]["robot"], "test_head");
  EXPECT_EQ(log[1]["op"], "move");
  EXPECT_EQ(log[1]["head"]["x"], 3);
  EXPECT_EQ(log[1]["path"], nlohmann::json::parse("[[1,2],[3,2]]"));
  EXPECT_EQ(log[2]["op"], "capture");
  // The right camera stands one baseline along the left camera's x axis.
  const auto& l = log[2]["left_camera"];
  const auto& r = log[2]["right_camera"];
  EXPECT_NEAR(std::hypot(r[0].get<double>() - l[0].get<double>(), r[1].get<double>() - l[1].get<double>()), 0.1, 1e-9);
  EXPECT_EQ(log[3]["op"], "bye");
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(DriverRobot, MisbehavingDriversAreNamedErrors) {
  DriverFolder folder;
  const RobotDescription robot = small_head();
  const std::pair<std::string, std::string> cases[] = {
      {"exit 3", "exited with status 3"},
      {"echo not json; sleep 5", "one JSON object per line"},
      {"echo '{\"ok\": false, \"error\": \"battery low\"}'; sleep 5", "battery low"},
      {"echo '{\"ok\": true, \"head\": {\"x\": 1}}'; sleep 5", "hello.head.y"},
      {"sleep 5", "no reply to 'hello'"},
  };
  for (const auto& [command, expected] : cases) {
    const std::string error = error_of([&, command = command] {
      DriverRobot driver(command, robot, {}, 1, std::chrono::milliseconds(1500));
    });
    EXPECT_NE(error.find(expected), std::string::npos) << command << ": " << error;
    EXPECT_NE(error.find("--robot-driver"), std::string::npos) << error;
  }
  // A frame whose image is missing.
  const std::string command = folder.driver(
      "    if request['op'] == 'hello':\n"
      "        reply = {'ok': True, 'head': request['start']}\n"
      "    else:\n"
      "        reply = {'ok': True, 'frame': {'left': '/nonexistent.png', 'right': '/nonexistent.png'}}\n");
  DriverRobot driver(command, robot, {}, 1);
  const std::string error = error_of([&] { driver.capture(); });
  EXPECT_NE(error.find("/nonexistent.png"), std::string::npos) << error;
}

TEST(DriverRobot, AnObjectSearchRunsEndToEndThroughTheExampleDriver) {
  DriverFolder folder;
  const std::string driver = "python3 '" + kSource + "/examples/simulated_robot_driver.py' '" + VANTAGE_CLI_PATH +
                             "' '" + kRoom + "' '" + kSource + "/assets/cameras/hrp2_stereo.yaml'";
  // The example driver renders into a temporary folder: TMPDIR puts it where the test can count the frames.
  const std::string command = "TMPDIR='" + folder.file("") + "' '" + VANTAGE_CLI_PATH + "' search --scene '" + kRoom +
                              "' --robot '" + kSource + "/robots/hrp2.yaml' --out '" + folder.file("run") +
                              "' --max-views 3 --keep-going --robot-driver \"" + driver + "\" > '" +
                              folder.file("out.txt") + "' 2> '" + folder.file("err.txt") + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << read_text(folder.file("err.txt"));
  const nlohmann::json record = nlohmann::json::parse(read_text(folder.file("run/run.json")));
  const std::size_t views = record.at("views").size();
  EXPECT_EQ(views, 3u);
  // Every view was a frame the driver rendered: a left, a right and a label image each.
  std::size_t lefts = 0;
  for (const auto& entry : fs::recursive_directory_iterator(folder.file("")))
    lefts += entry.path().filename().string().ends_with("_left.png");
  EXPECT_EQ(lefts, views);
  // The planner mapped the room from those frames: the first view sees free space and surfaces.
  EXPECT_LT(record.at("views")[0].at("unknown_pct").get<double>(), 100.0);
}

}  // namespace
}  // namespace vantage::robots
