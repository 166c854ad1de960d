#include "robots/driver_robot.h"

#include "engine/error.h"
#include "robots/stereo_matching.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <csignal>
#include <cerrno>
#include <cmath>
#include <fcntl.h>
#include <limits>
#include <numbers>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

namespace vantage::robots {

namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;
const std::string kSource = "--robot-driver";

nlohmann::json head_json(const HeadConfiguration& h) {
  return {{"x", h.x}, {"y", h.y}, {"z", h.z}, {"pan_deg", h.pan * kDegrees}, {"tilt_deg", h.tilt * kDegrees},
          {"waist_deg", h.waist * kDegrees}};
}

nlohmann::json pose_json(const Pose& pose) {
  const Eigen::Quaterniond q(pose.linear());
  const Eigen::Vector3d& t = pose.translation();
  return nlohmann::json::array({t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()});
}

}  // namespace

// The driver process and its two pipes; every reply is read with a timeout, so a driver that hangs is reported.
struct DriverRobot::Process {
  std::string command;
  std::chrono::milliseconds timeout;
  pid_t pid = -1;
  int to_driver = -1, from_driver = -1;
  std::string buffer;

  [[noreturn]] void fail(const std::string& value, const std::string& expected) const {
    throw InputError(kSource, 0, "driver", "'" + command + "' " + value, expected);
  }

  void start() {
    int in[2], out[2];
    if (::pipe(in) != 0 || ::pipe(out) != 0) fail("(no pipes)", "a driver process that can be started");
    pid = ::fork();
    if (pid < 0) fail("(fork failed)", "a driver process that can be started");
    if (pid == 0) {
      ::dup2(in[0], STDIN_FILENO);
      ::dup2(out[1], STDOUT_FILENO);
      for (int fd : {in[0], in[1], out[0], out[1]}) ::close(fd);
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    to_driver = in[1];
    from_driver = out[0];
    ::fcntl(to_driver, F_SETFD, FD_CLOEXEC);
    ::fcntl(from_driver, F_SETFD, FD_CLOEXEC);
  }

  std::string exit_text() {
    // Its output closed: it is exiting, or closed stdout and runs on; a second to tell which.
    int status = 0;
    for (int k = 0; pid > 0 && k < 100; ++k) {
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        pid = -1;
        if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
        if (WIFSIGNALED(status)) return "was killed by signal " + std::to_string(WTERMSIG(status));
      }
      ::usleep(10'000);
    }
    return "closed its output";
  }

  void send(const nlohmann::json& request) {
    const std::string line = request.dump() + "\n";
    for (std::size_t written = 0; written < line.size();) {
      const ssize_t n = ::write(to_driver, line.data() + written, line.size() - written);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail(exit_text() + " before reading '" + request.value("op", "") + "'", "a driver that keeps running");
      written += std::size_t(n);
    }
  }

  nlohmann::json receive(const std::string& op) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::size_t newline;
    while ((newline = buffer.find('\n')) == std::string::npos) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      pollfd fd{from_driver, POLLIN, 0};
      const int ready = left.count() > 0 ? ::poll(&fd, 1, int(left.count())) : 0;
      if (ready < 0 && errno == EINTR) continue;
      if (ready == 0)
        fail("gave no reply to '" + op + "' within " + std::to_string(timeout.count() / 1000.0).substr(0, 4) + " s",
             "a reply line per request");
      char chunk[4096];
      const ssize_t n = ::read(from_driver, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail(exit_text() + " before replying to '" + op + "'", "a reply line per request");
      buffer.append(chunk, std::size_t(n));
      if (buffer.size() > (1 << 20)) fail("sent a reply line over 1 MiB", "one JSON object per line");
    }
    const std::string line = buffer.substr(0, newline);
    buffer.erase(0, newline + 1);
    nlohmann::json reply;
    try {
      reply = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception&) {
      fail("replied to '" + op + "' with '" + line.substr(0, 200) + "'", "one JSON object per line");
    }
    if (!reply.is_object() || !reply.contains("ok") || !reply["ok"].is_boolean())
      fail("replied to '" + op + "' with '" + line.substr(0, 200) + "'", "an object with \"ok\": true or false");
    if (!reply["ok"].get<bool>())
      fail("reported an error on '" + op + "': " + reply.value("error", std::string("(no message)")),
           "a request the robot can carry out");
    return reply;
  }

  ~Process() {
    if (to_driver >= 0) {
      const std::string bye = "{\"op\":\"bye\"}\n";
      [[maybe_unused]] const ssize_t ignored = ::write(to_driver, bye.data(), bye.size());
      ::close(to_driver);
    }
    if (from_driver >= 0) ::close(from_driver);
    if (pid > 0) {
      // A second to leave on its own, then it is stopped.
      for (int k = 0; k < 100; ++k) {
        if (::waitpid(pid, nullptr, WNOHANG) == pid) return;
        ::usleep(10'000);
      }
      ::kill(pid, SIGTERM);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

namespace {

double number_field(const nlohmann::json& object, const std::string& key, const std::string& where,
                    const std::string& command) {
  if (!object.is_object() || !object.contains(key) || !object[key].is_number() ||
      !std::isfinite(object[key].get<double>()))
    throw InputError(kSource, 0, where + "." + key, "'" + command + "' sent " + (object.is_object() && object.contains(key) ? object[key].dump() : "nothing"),
                     "a finite number");
  return object[key].get<double>();
}

HeadConfiguration read_head(const nlohmann::json& head, const std::string& where, const std::string& command) {
  HeadConfiguration h;
  h.x = number_field(head, "x", where, command);
  h.y = number_field(head, "y", where, command);
  h.z = number_field(head, "z", where, command);
  h.pan = number_field(head, "pan_deg", where, command) / kDegrees;
  h.tilt = number_field(head, "tilt_deg", where, command) / kDegrees;
  h.waist = number_field(head, "waist_deg", where, command) / kDegrees;
  return h;
}

Pose read_pose(const nlohmann::json& value, const std::string& where, const std::string& command) {
  if (!value.is_array() || value.size() != 7)
    throw InputError(kSource, 0, where, "'" + command + "' sent " + value.dump(), "[x,y,z,qw,qx,qy,qz]");
  double v[7];
  for (int k = 0; k < 7; ++k) {
    if (!value[std::size_t(k)].is_number())
      throw InputError(kSource, 0, where, "'" + command + "' sent " + value.dump(), "[x,y,z,qw,qx,qy,qz] of numbers");
    v[k] = value[std::size_t(k)].get<double>();
  }
  const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1) > kUnitQuaternionTolerance)
    throw InputError(kSource, 0, where, "'" + command + "' sent " + value.dump(), "a unit quaternion");
  Pose pose = Pose::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return pose;
}

cv::Mat read_frame_image(const nlohmann::json& frame, const std::string& key, const Camera& camera, int flags,
                         const std::string& command) {
  if (!frame.contains(key) || !frame[key].is_string())
    throw InputError(kSource, 0, "frame." + key, "'" + command + "' sent " + (frame.contains(key) ? frame[key].dump() : "nothing"),
                     "the path of a PNG");
  const std::string path = frame[key].get<std::string>();
  const cv::Mat image = cv::imread(path, flags);
  if (image.empty()) throw InputError(path, 0, "frame." + key, path, "a readable image from the driver");
  if (image.cols != camera.width || image.rows != camera.height)
    throw InputError(path, 0, "frame." + key, std::to_string(image.cols) + "x" + std::to_string(image.rows),
                     std::to_string(camera.width) + "x" + std::to_string(camera.height) + " (the head camera's size)");
  return image;
}

}  // namespace

DriverRobot::DriverRobot(const std::string& command, const RobotDescription& robot, const HeadConfiguration& start,
                         int pixel_stride, std::chrono::milliseconds reply_timeout)
    : process_(std::make_unique<Process>()), robot_(robot), stride_(std::max(1, pixel_stride)), head_(start) {
  // A driver that dies makes writes fail with EPIPE, which is reported, instead of killing vantage.
  std::signal(SIGPIPE, SIG_IGN);
  process_->command = command;
  process_->timeout = reply_timeout;
  process_->start();
  process_->send({{"op", "hello"}, {"protocol", "vantage-robot/1"}, {"robot", robot.name}, {"start", head_json(start)}});
  const nlohmann::json reply = process_->receive("hello");
  head_ = read_head(reply.value("head", nlohmann::json()), "hello.head", command);
}

DriverRobot::~DriverRobot() = default;

RobotState DriverRobot::state() const { return {head_, camera_ ? *camera_ : left_camera_pose(robot_, head_), walked_}; }

MotionResult DriverRobot::execute(const Motion& motion) {
  nlohmann::json request = {{"op", "move"}};
  if (motion.left_camera) {
    request["camera"] = pose_json(*motion.left_camera);
  } else {
    request["head"] = head_json(motion.head);
    nlohmann::json path = nlohmann::json::array();
    for (const Eigen::Vector2d& waypoint : motion.path) path.push_back({waypoint.x(), waypoint.y()});
    request["path"] = path;
    request["path_length"] = motion.path_length;
  }
  process_->send(request);
  const nlohmann::json reply = process_->receive("move");
  const nlohmann::json reached = reply.value("reached", nlohmann::json());
  MotionResult result;
  if (motion.left_camera) {
    camera_ = reached.contains("camera") ? read_pose(reached["camera"], "move.reached.camera", process_->command)
                                         : *motion.left_camera;
    const Eigen::Vector3d c = camera_->translation();
    head_.x = c.x();
    head_.y = c.y();
    head_.z = c.z();
  } else {
    camera_.reset();
    head_ = read_head(reached.value("head", nlohmann::json()), "move.reached.head", process_->command);
  }
  result.completed = reply.value("completed", true);
  result.walked = reply.contains("walked") ? number_field(reply, "walked", "move", process_->command) : motion.path_length;
  if (reply.contains("blocked")) {
    const auto& blocked = reply["blocked"];
    if (!blocked.is_array() || blocked.size() != 2 || !blocked[0].is_number() || !blocked[1].is_number())
      throw InputError(kSource, 0, "move.blocked", "'" + process_->command + "' sent " + blocked.dump(), "[x, y]");
    result.blocked = Eigen::Vector2d(blocked[0].get<double>(), blocked[1].get<double>());
  }
  walked_ += result.walked;
  return result;
}

StereoFrame DriverRobot::capture() {
  const Pose left = camera_ ? *camera_ : left_camera_pose(robot_, head_);
  const Pose right = camera_ ? *camera_ * Eigen::Translation3d(robot_.stereo.baseline, 0, 0) : right_camera_pose(robot_, head_);
  process_->send({{"op", "capture"}, {"left_camera", pose_json(left)}, {"right_camera", pose_json(right)}});
  const nlohmann::json reply = process_->receive("capture");
  if (!reply.contains("frame") || !reply["frame"].is_object())
    throw InputError(kSource, 0, "capture.frame", "'" + process_->command + "' sent " + reply.dump().substr(0, 200),
                     "a frame object with left and right image paths");
  const nlohmann::json& frame = reply["frame"];
  const Camera& camera = robot_.stereo.camera;
  const cv::Mat left_image = read_frame_image(frame, "left", camera, cv::IMREAD_GRAYSCALE, process_->command);
  const cv::Mat right_image = read_frame_image(frame, "right", camera, cv::IMREAD_GRAYSCALE, process_->command);
  const Pose left_pose = frame.contains("left_camera") ? read_pose(frame["left_camera"], "frame.left_camera", process_->command) : left;

  // The recogniser's labels, when the driver has them: raw label PNG (R class, G id >> 8, B id & 255).
  LabelImage labels;
  const bool labelled = frame.contains("labels");
  if (labelled) {
    const cv::Mat raw = read_frame_image(frame, "labels", camera, cv::IMREAD_COLOR, process_->command);
    labels.width = camera.width;
    labels.height = camera.height;
    const std::size_t pixels = std::size_t(camera.width) * camera.height;
    labels.classes.resize(pixels);
    labels.landmark_ids.resize(pixels);
    labels.ranges.assign(pixels, std::numeric_limits<float>::infinity());
    labels.depths.assign(pixels, std::numeric_limits<float>::infinity());
    for (int v = 0; v < camera.height; ++v)
      for (int u = 0; u < camera.width; ++u) {
        const cv::Vec3b bgr = raw.at<cv::Vec3b>(v, u);
        const std::size_t k = std::size_t(v) * camera.width + u;
        if (bgr[2] > std::uint8_t(PixelClass::out_of_range))
          throw InputError(frame["labels"].get<std::string>(), 0, "class", std::to_string(bgr[2]),
                           "a pixel class 0 … 4 in the red channel");
        labels.classes[k] = PixelClass(bgr[2]);
        labels.landmark_ids[k] = std::uint16_t(bgr[1] << 8 | bgr[0]);
      }
  }
  const cv::Mat disparity = match_disparity(left_image, right_image, robot_.stereo.matching);
  return frame_from_disparity(disparity, robot_.stereo, left_pose, stride_, labelled ? &labels : nullptr);
}

}  // namespace vantage::robots
