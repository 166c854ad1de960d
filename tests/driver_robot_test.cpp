// The robot driver protocol (robots/driver_robot.h): the lines Vantage sends, what it makes of the replies, a
// planner episode end to end through the README's example driver, and drivers that misbehave.
#include "engine/error.h"
#include "robots/driver_robot.h"
#include "tests/test_folder.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <csignal>
#include <dirent.h>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tuple>
#include <unistd.h>

namespace vantage::robots {
namespace {

namespace fs = std::filesystem;

const std::string kSource = VANTAGE_SOURCE_DIR;
const std::string kRoom = kSource + "/assets/scenes/search_room.yaml";

class DriverFolder : public TestFolder {
 public:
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
};

// A pose as the protocol sends it, [x,y,z,qw,qx,qy,qz].
Pose pose_of(const nlohmann::json& v) {
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::Quaterniond(v[3].get<double>(), v[4].get<double>(), v[5].get<double>(), v[6].get<double>())
                      .normalized()
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  return pose;
}

// The hello reply of a driver in sh, every line of which is a command.
const std::string kEchoHello =
    R"(echo '{"ok": true, "head": {"x": 0, "y": 0, "z": 1.5, "pan_deg": 0, "tilt_deg": 0, "waist_deg": 0}}')" "\n";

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
  // The right camera stands one baseline along the left camera's own x axis, looking the same way (a distance in
  // the floor plane alone would also pass a right camera behind, or above, the left one).
  const Pose left = pose_of(log[2]["left_camera"]);
  const Pose right = pose_of(log[2]["right_camera"]);
  const Pose left_T_right = left.inverse() * right;
  EXPECT_LT((left_T_right.translation() - Eigen::Vector3d(robot.stereo.baseline, 0, 0)).norm(), 1e-9)
      << left_T_right.translation().transpose();
  EXPECT_LT((left_T_right.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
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

// A reply that is JSON with "ok": true but the wrong shape is an InputError naming the field, never nlohmann's
// type_error (which the CLI would report as an internal error).
TEST(DriverRobot, MalformedRepliesNameTheirField) {
  DriverFolder folder;
  const std::string head = R"({"x": 1, "y": 2, "z": 1.5, "pan_deg": 0, "tilt_deg": 0, "waist_deg": 0})";
  // Each op answers with <op>.json when that file exists, and well otherwise (in sh: a Python driver per case
  // takes most of a second to start on a loaded machine).
  std::ofstream(folder.file("driver.sh")) << "while read -r request; do\n"
                                             "  case $request in\n"
                                             "    *'\"op\":\"bye\"'*) exit ;;\n"
                                             "    *'\"op\":\"hello\"'*) op=hello ;;\n"
                                             "    *'\"op\":\"move\"'*) op=move ;;\n"
                                             "    *) op=capture ;;\n"
                                             "  esac\n"
                                             "  if [ -f \"$op.json\" ]; then cat \"$op.json\"; echo\n"
                                             "  else echo '{\"ok\": true, \"head\": "
                                          << head << "}'; fi\n"
                                             "done\n";
  const std::string command = "cd '" + folder.file("") + "' && sh driver.sh";
  const RobotDescription robot = small_head();
  struct Case {
    std::string op, reply, field;
  };
  const Case cases[] = {
      {"hello", R"({"ok": true})", "hello.head"},
      {"hello", R"({"ok": true, "head": [1, 2]})", "hello.head"},
      {"hello", R"({"ok": true, "head": {"x": 1, "y": 2, "z": "high", "pan_deg": 0, "tilt_deg": 0, "waist_deg": 0}})",
       "hello.head.z"},
      {"move", R"({"ok": true, "completed": true, "walked": 1})", "move.reached"},
      {"move", R"({"ok": true, "reached": [1, 2]})", "move.reached"},
      {"move", R"({"ok": true, "reached": {"camera": [0, 0, 0, 1, 0, 0, 0]}})", "move.reached.head"},
      {"move", R"({"ok": true, "reached": {"head": )" + head + R"(}, "completed": "yes"})", "move.completed"},
      {"move", R"({"ok": true, "reached": {"head": )" + head + R"(}, "walked": "far"})", "move.walked"},
      {"move", R"({"ok": true, "reached": {"head": )" + head + R"(}, "walked": -1})", "move.walked"},
      {"move", R"({"ok": true, "reached": {"head": )" + head + R"(}, "blocked": [3, "two"]})", "move.blocked"},
      // A stop short of the goal walked part of the path: only the driver can say how much.
      {"move", R"({"ok": true, "reached": {"head": )" + head + R"(}, "completed": false})", "move.walked"},
      {"move", R"({"ok": false, "error": 5})", "move.error"},
      {"camera move", R"({"ok": true, "reached": {"camera": [0, 0, 1]}})", "move.reached.camera"},
      {"camera move", R"({"ok": true, "reached": "there"})", "move.reached"},
      {"capture", R"({"ok": true, "frame": ["l.png", "r.png"]})", "capture.frame"},
      {"capture", R"({"ok": true, "frame": {"left": 3, "right": "r.png"}})", "capture.frame.left"},
      {"capture", R"({"ok": true, "frame": {"right": "r.png"}})", "capture.frame.left"},
  };
  Motion walk;
  walk.path = {{1, 2}, {3, 2}};
  walk.path_length = 2;
  Motion camera_move;
  camera_move.left_camera = Pose::Identity();
  for (const Case& c : cases) {
    const std::string file = folder.file(c.op == "camera move" ? "move.json" : c.op + ".json");
    std::ofstream(file) << c.reply;
    std::string field = "(no error)", value;
    try {
      DriverRobot driver(command, robot, {}, 1);
      if (c.op == "move") driver.execute(walk);
      if (c.op == "camera move") driver.execute(camera_move);
      if (c.op == "capture") driver.capture();
    } catch (const InputError& error) {
      field = error.field();
      value = error.value();
      EXPECT_EQ(error.file(), "--robot-driver");
    }
    EXPECT_EQ(field, c.field) << c.reply;
    // The value quotes the line the driver sent.
    EXPECT_NE(value.find(" sent " + c.reply), std::string::npos) << value;
    fs::remove(file);
  }

  // What may be left out: a completed move walked its whole path, a camera move reached the pose asked for.
  std::ofstream(folder.file("move.json")) << R"({"ok": true, "reached": {"head": )" + head + "}}";
  DriverRobot driver(command, robot, {}, 1);
  const MotionResult result = driver.execute(walk);
  EXPECT_TRUE(result.completed);
  EXPECT_EQ(result.walked, 2);
  std::ofstream(folder.file("move.json")) << R"({"ok": true})";
  camera_move.left_camera->translation() = Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(driver.execute(camera_move).walked, 0);
  EXPECT_EQ(driver.state().left_camera.translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(driver.state().walked, 2);
}

// Whether `pid` still runs. A killed grandchild goes to init, which may take a moment to reap it (or, in some
// containers, never does): a zombie counts as gone.
bool running(pid_t pid) {
  if (::kill(pid, 0) != 0) return false;
  const std::string stat = read_text("/proc/" + std::to_string(pid) + "/stat");
  const std::size_t end = stat.rfind(')');
  return end != std::string::npos && end + 2 < stat.size() && stat[end + 2] != 'Z';
}

bool stops_within(pid_t pid, std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (running(pid) && std::chrono::steady_clock::now() < deadline) ::usleep(10'000);
  return !running(pid);
}

// /bin/sh -c runs COMMAND without exec'ing what it starts: signalling the shell alone left its children running,
// and waiting for a shell that ignores SIGTERM hung vantage.
TEST(DriverRobot, EndingItEndsEverythingTheDriverStarted) {
  DriverFolder folder;
  const RobotDescription robot = small_head();
  const std::string child = "(trap '' TERM; exec sleep 30) & echo $! > '" + folder.file("child.pid") + "'\n";
  const std::string script = "sh '" + folder.file("driver.sh") + "'";
  const std::tuple<std::string, std::string, std::string> drivers[] = {
      // Ignores SIGTERM from the first shell on, as do all it starts, and never reads "bye".
      {"stubborn", "trap '' TERM; " + script, "read request\n" + child + kEchoHello + "wait\n"},
      // Leaves on "bye" but leaves behind a child that ignores SIGTERM.
      {"leaves a child", script, "read request\n" + child + kEchoHello + "read request\n"},
  };
  for (const auto& [name, command, text] : drivers) {
    std::ofstream(folder.file("driver.sh")) << text;
    std::optional<DriverRobot> driver;
    driver.emplace(command, robot, HeadConfiguration{}, 1);
    const pid_t grandchild = std::stoi(read_text(folder.file("child.pid")));
    ASSERT_TRUE(running(grandchild)) << name;
    const auto begin = std::chrono::steady_clock::now();
    driver.reset();
    EXPECT_LT(std::chrono::steady_clock::now() - begin, std::chrono::seconds(4)) << name;
    EXPECT_TRUE(stops_within(grandchild, std::chrono::seconds(1))) << name;
    if (running(grandchild)) ::kill(grandchild, SIGKILL);
  }
}

void on_pipe_signal(int) {}

void (*pipe_handler())(int) {
  struct sigaction now {};
  ::sigaction(SIGPIPE, nullptr, &now);
  return now.sa_handler;
}

// Vantage ignores SIGPIPE while drivers run, but a driver's own commands get the default (an ignored signal stays
// ignored through exec), and vantage's own disposition comes back with the last driver.
TEST(DriverRobot, TheDriverGetsTheDefaultSigpipeAndVantageItsOwnBack) {
  DriverFolder folder;
  const RobotDescription robot = small_head();
  struct sigaction handler {}, before {};
  handler.sa_handler = on_pipe_signal;
  sigemptyset(&handler.sa_mask);
  ::sigaction(SIGPIPE, &handler, &before);
  std::ofstream(folder.file("driver.sh"))
      << "read request\ngrep SigIgn /proc/self/status > '" << folder.file("ignored.txt") << "'\n"
      << kEchoHello << "read request\n";
  const std::string command = "sh '" + folder.file("driver.sh") + "'";
  std::optional<DriverRobot> first, second;
  first.emplace(command, robot, HeadConfiguration{}, 1);
  second.emplace(command, robot, HeadConfiguration{}, 1);
  // SigIgn: the ignored signals as a hex mask, SIGPIPE its bit SIGPIPE - 1.
  const std::string ignored = read_text(folder.file("ignored.txt"));
  ASSERT_EQ(ignored.rfind("SigIgn:", 0), 0u) << ignored;
  EXPECT_EQ(std::stoull(ignored.substr(7), nullptr, 16) >> (SIGPIPE - 1) & 1, 0u) << ignored;
  EXPECT_EQ(pipe_handler(), SIG_IGN);
  first.reset();
  EXPECT_EQ(pipe_handler(), SIG_IGN);  // the second driver still runs
  second.reset();
  EXPECT_EQ(pipe_handler(), &on_pipe_signal);
  ::sigaction(SIGPIPE, &before, nullptr);
}

std::set<int> open_descriptors() {
  std::set<int> descriptors;
  DIR* dir = ::opendir("/proc/self/fd");
  while (const dirent* entry = ::readdir(dir))
    if (entry->d_name[0] != '.' && std::atoi(entry->d_name) != ::dirfd(dir))
      descriptors.insert(std::atoi(entry->d_name));
  ::closedir(dir);
  return descriptors;
}

// A start that failed at the second pipe (or the fork) kept the first pipe's descriptors open.
TEST(DriverRobot, AFailedStartLeaksNoDescriptors) {
  const RobotDescription robot = small_head();
  const std::set<int> before = open_descriptors();
  // A descriptor limit that leaves room for the first pipe but not the second.
  int limit = 0;
  for (int free = 0; free < 3; ++limit) free += !before.contains(limit);
  rlimit saved{};
  ::getrlimit(RLIMIT_NOFILE, &saved);
  rlimit lowered = saved;
  lowered.rlim_cur = rlim_t(limit);
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &lowered), 0);
  const std::string error = error_of([&] { DriverRobot driver("true", robot, {}, 1); });
  ::setrlimit(RLIMIT_NOFILE, &saved);
  EXPECT_NE(error.find("(no pipes)"), std::string::npos) << error;
  EXPECT_EQ(open_descriptors(), before);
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
