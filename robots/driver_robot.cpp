#include "robots/driver_robot.h"

#include "engine/error.h"
#include "engine/json_limits.h"
#include "robots/stereo_matching.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <csignal>
#include <cerrno>
#include <cmath>
#include <fcntl.h>
#include <limits>
#include <mutex>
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

// Vantage ignores SIGPIPE while a driver runs: a driver that dies then makes writes fail with EPIPE, which is
// reported, instead of killing vantage. The disposition it had before comes back with the last driver.
class PipeSignalIgnored {
 public:
  PipeSignalIgnored() {
    const std::lock_guard lock(mutex_);
    if (count_++ > 0) return;
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    ::sigaction(SIGPIPE, &ignore, &previous_);
  }
  ~PipeSignalIgnored() {
    const std::lock_guard lock(mutex_);
    if (--count_ == 0) ::sigaction(SIGPIPE, &previous_, nullptr);
  }
  PipeSignalIgnored(const PipeSignalIgnored&) = delete;
  PipeSignalIgnored& operator=(const PipeSignalIgnored&) = delete;

 private:
  static inline std::mutex mutex_;
  static inline int count_ = 0;
  static inline struct sigaction previous_ {};
};

// One reply and the line it came in: an error about any of its fields quotes what the driver sent.
struct Reply {
  nlohmann::json json;
  std::string op, line, command;

  [[noreturn]] void bad(const std::string& field, const std::string& expected) const {
    throw InputError(kSource, 0, op + "." + field, "'" + command + "' sent " + line.substr(0, 200), expected);
  }
};

// `object`'s member `key`, nullptr when it has none or is no object: every reader below takes the pointer, so
// that no access to a reply can throw nlohmann's type_error (an "internal" exit) instead of naming the field.
const nlohmann::json* member(const nlohmann::json& object, const std::string& key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

double read_number(const Reply& reply, const nlohmann::json* value, const std::string& field) {
  if (!value || !value->is_number() || !std::isfinite(value->get<double>())) reply.bad(field, "a finite number");
  return value->get<double>();
}

HeadConfiguration read_head(const Reply& reply, const nlohmann::json* head, const std::string& field) {
  if (!head || !head->is_object())
    reply.bad(field, "a head {\"x\",\"y\",\"z\",\"pan_deg\",\"tilt_deg\",\"waist_deg\"}");
  const auto number = [&](const std::string& key) {
    return read_number(reply, member(*head, key), field + "." + key);
  };
  HeadConfiguration h;
  h.x = number("x");
  h.y = number("y");
  h.z = number("z");
  h.pan = number("pan_deg") / kDegrees;
  h.tilt = number("tilt_deg") / kDegrees;
  h.waist = number("waist_deg") / kDegrees;
  return h;
}

Pose read_pose(const Reply& reply, const nlohmann::json* value, const std::string& field) {
  if (!value || !value->is_array() || value->size() != 7) reply.bad(field, "[x,y,z,qw,qx,qy,qz]");
  double v[7];
  for (std::size_t k = 0; k < 7; ++k) {
    const nlohmann::json& number = (*value)[k];
    if (!number.is_number() || !std::isfinite(number.get<double>()))
      reply.bad(field, "[x,y,z,qw,qx,qy,qz] of numbers");
    v[k] = number.get<double>();
  }
  const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1) > kUnitQuaternionTolerance)
    reply.bad(field, "a unit quaternion");
  Pose pose = Pose::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return pose;
}

cv::Mat read_frame_image(const Reply& reply, const nlohmann::json& frame, const std::string& key,
                         const Camera& camera, int flags) {
  const nlohmann::json* value = member(frame, key);
  if (!value || !value->is_string()) reply.bad("frame." + key, "the path of a PNG");
  const std::string path = value->get<std::string>();
  const cv::Mat image = cv::imread(path, flags);
  if (image.empty())
    throw InputError(path, 0, "capture.frame." + key, path, "a readable image from the driver");
  if (image.cols != camera.width || image.rows != camera.height)
    throw InputError(path, 0, "capture.frame." + key, std::to_string(image.cols) + "x" + std::to_string(image.rows),
                     std::to_string(camera.width) + "x" + std::to_string(camera.height) + " (the head camera's size)");
  return image;
}

}  // namespace

// The driver process and its two pipes; every reply is read with a timeout, so a driver that hangs is reported.
struct DriverRobot::Process {
  PipeSignalIgnored pipe_signal;  // first: destroyed last, after the goodbye in ~Process has been written
  std::string command;
  std::chrono::milliseconds timeout;
  pid_t pid = -1;    // the driver's shell, until it is reaped
  pid_t group = -1;  // its process group (the same id), which outlives it when the driver leaves children behind
  int to_driver = -1, from_driver = -1;
  std::string buffer;

  [[noreturn]] void fail(const std::string& value, const std::string& expected) const {
    throw InputError(kSource, 0, "driver", "'" + command + "' " + value, expected);
  }

  void start() {
    // Close-on-exec from the start, not set after the fork: a process that another thread forks and execs in
    // between would inherit them, and while anything else holds the write end the driver never sees "bye"'s EOF.
    int in[2], out[2];
    if (::pipe2(in, O_CLOEXEC) != 0) fail("(no pipes)", "a driver process that can be started");
    if (::pipe2(out, O_CLOEXEC) != 0) {
      for (int fd : in) ::close(fd);
      fail("(no pipes)", "a driver process that can be started");
    }
    pid = ::fork();
    if (pid < 0) {
      for (int fd : {in[0], in[1], out[0], out[1]}) ::close(fd);
      fail("(fork failed)", "a driver process that can be started");
    }
    if (pid == 0) {
      // Only async-signal-safe calls until exec: vantage has threads. A process group of its own, so that the end
      // of the run reaches whatever the shell starts, not only the shell.
      ::setpgid(0, 0);
      // Ignored signals stay ignored through exec; the driver's own pipelines (`… | head`) need SIGPIPE back.
      struct sigaction default_action {};
      default_action.sa_handler = SIG_DFL;
      ::sigaction(SIGPIPE, &default_action, nullptr);
      // Copies above stderr first: dup2 onto a descriptor that already is the target (vantage started with stdin
      // or stdout closed) does nothing and would keep its close-on-exec. Every pipe descriptor but 0 and 1 then
      // closes at exec.
      const int requests = ::fcntl(in[0], F_DUPFD_CLOEXEC, 3), replies = ::fcntl(out[1], F_DUPFD_CLOEXEC, 3);
      if (requests < 0 || replies < 0 || ::dup2(requests, STDIN_FILENO) < 0 ||
          ::dup2(replies, STDOUT_FILENO) < 0)
        ::_exit(127);
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // Also here, so that the group exists before any kill(-group) whichever of the two runs first (it fails
    // harmlessly once the child has exec'd).
    ::setpgid(pid, pid);
    group = pid;
    ::close(in[0]);
    ::close(out[1]);
    to_driver = in[1];
    from_driver = out[0];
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

  Reply receive(const std::string& op) {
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
    Reply reply{{}, op, buffer.substr(0, newline), command};
    buffer.erase(0, newline + 1);
    if (json_nesting(reply.line).first_too_deep != std::string::npos)
      fail("replied to '" + op + "' with JSON nested over " + std::to_string(kMaxJsonNesting) + " deep",
           "one flat JSON object per line");
    try {
      reply.json = nlohmann::json::parse(reply.line);
    } catch (const nlohmann::json::exception&) {
      fail("replied to '" + op + "' with '" + reply.line.substr(0, 200) + "'", "one JSON object per line");
    }
    const nlohmann::json* ok = member(reply.json, "ok");
    if (!ok || !ok->is_boolean())
      fail("replied to '" + op + "' with '" + reply.line.substr(0, 200) + "'", "an object with \"ok\": true or false");
    if (!ok->get<bool>()) {
      const nlohmann::json* error = member(reply.json, "error");
      if (error && !error->is_string()) reply.bad("error", "the error message as a string");
      fail("reported an error on '" + op + "': " + (error ? error->get<std::string>() : "(no message)"),
           "a request the robot can carry out");
    }
    return reply;
  }

  // Waits up to a second for the shell to be reaped and, with `whole_group`, for its group to be empty too.
  bool gone_within_a_second(bool whole_group) {
    for (int k = 0; k < 100; ++k) {
      if (pid > 0 && ::waitpid(pid, nullptr, WNOHANG) == pid) pid = -1;
      if (pid < 0 && (!whole_group || ::kill(-group, 0) != 0)) return true;
      ::usleep(10'000);
    }
    return false;
  }

  ~Process() {
    if (to_driver >= 0) {
      const std::string bye = "{\"op\":\"bye\"}\n";
      [[maybe_unused]] const ssize_t ignored = ::write(to_driver, bye.data(), bye.size());
      ::close(to_driver);
    }
    if (from_driver >= 0) ::close(from_driver);
    if (group <= 0) return;  // never started: kill(-group) would reach far more than the driver
    // A second to leave on its own after "bye"; then the whole group (children the shell did not exec, or left
    // behind) is asked to stop, and a second later killed, so that a driver ignoring SIGTERM cannot hang vantage.
    gone_within_a_second(false);
    ::kill(-group, SIGTERM);
    if (gone_within_a_second(true)) return;
    ::kill(-group, SIGKILL);
    if (pid > 0) ::waitpid(pid, nullptr, 0);
  }
};

DriverRobot::DriverRobot(const std::string& command, const RobotDescription& robot, const HeadConfiguration& start,
                         int pixel_stride, std::chrono::milliseconds reply_timeout)
    : process_(std::make_unique<Process>()), robot_(robot), stride_(std::max(1, pixel_stride)), head_(start) {
  process_->command = command;
  process_->timeout = reply_timeout;
  process_->start();
  process_->send({{"op", "hello"}, {"protocol", "vantage-robot/1"}, {"robot", robot.name}, {"start", head_json(start)}});
  const Reply reply = process_->receive("hello");
  head_ = read_head(reply, member(reply.json, "head"), "head");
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
  const Reply reply = process_->receive("move");
  const nlohmann::json* reached = member(reply.json, "reached");
  if (reached && !reached->is_object()) reply.bad("reached", "an object with the head (or camera) reached");
  MotionResult result;
  if (motion.left_camera) {
    // A driver may leave out where the camera went: then it reached the pose asked for.
    const nlohmann::json* camera = reached ? member(*reached, "camera") : nullptr;
    camera_ = camera ? read_pose(reply, camera, "reached.camera") : *motion.left_camera;
    const Eigen::Vector3d c = camera_->translation();
    head_.x = c.x();
    head_.y = c.y();
    head_.z = c.z();
  } else {
    if (!reached) reply.bad("reached", "{\"head\": HEAD}, where the robot stopped");
    camera_.reset();
    head_ = read_head(reply, member(*reached, "head"), "reached.head");
  }
  const nlohmann::json* completed = member(reply.json, "completed");
  if (completed && !completed->is_boolean()) reply.bad("completed", "true or false");
  result.completed = !completed || completed->get<bool>();
  // Only the driver knows how much of the path a stop short of the goal walked; a completed move walked it all.
  const nlohmann::json* walked = member(reply.json, "walked");
  if (!walked && !result.completed) reply.bad("walked", "the metres walked (required when \"completed\" is false)");
  result.walked = walked ? read_number(reply, walked, "walked") : motion.path_length;
  if (result.walked < 0) reply.bad("walked", "a distance >= 0 m");
  if (const nlohmann::json* blocked = member(reply.json, "blocked")) {
    if (!blocked->is_array() || blocked->size() != 2 || !(*blocked)[0].is_number() || !(*blocked)[1].is_number())
      reply.bad("blocked", "[x, y]");
    result.blocked = Eigen::Vector2d((*blocked)[0].get<double>(), (*blocked)[1].get<double>());
  }
  walked_ += result.walked;
  return result;
}

StereoFrame DriverRobot::capture() {
  const Pose left = camera_ ? *camera_ : left_camera_pose(robot_, head_);
  const Pose right = camera_ ? right_camera_of(robot_.stereo, *camera_) : right_camera_pose(robot_, head_);
  process_->send({{"op", "capture"}, {"left_camera", pose_json(left)}, {"right_camera", pose_json(right)}});
  const Reply reply = process_->receive("capture");
  const nlohmann::json* found = member(reply.json, "frame");
  if (!found || !found->is_object()) reply.bad("frame", "a frame object with left and right image paths");
  const nlohmann::json& frame = *found;
  const Camera& camera = robot_.stereo.camera;
  const cv::Mat left_image = read_frame_image(reply, frame, "left", camera, cv::IMREAD_GRAYSCALE);
  const cv::Mat right_image = read_frame_image(reply, frame, "right", camera, cv::IMREAD_GRAYSCALE);
  const nlohmann::json* measured = member(frame, "left_camera");
  const Pose left_pose = measured ? read_pose(reply, measured, "frame.left_camera") : left;

  // The recogniser's labels, when the driver has them: raw label PNG (R class, G id >> 8, B id & 255).
  LabelImage labels;
  const bool labelled = member(frame, "labels") != nullptr;
  if (labelled) {
    const cv::Mat raw = read_frame_image(reply, frame, "labels", camera, cv::IMREAD_COLOR);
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
