#include "robots/stereo_source.h"

#include "engine/error.h"
#include "engine/input_file.h"
#include "engine/output_file.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <charconv>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

namespace vantage::robots {

namespace fs = std::filesystem;

namespace {

std::string size_text(cv::Size size) { return std::to_string(size.width) + "x" + std::to_string(size.height); }

cv::Mat to_grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

// A file name's stem read as seconds, when the whole stem is a number.
std::optional<double> stamp_of(const std::string& stem) {
  double value = 0;
  const auto [end, error] = std::from_chars(stem.data(), stem.data() + stem.size(), value);
  if (error != std::errc() || end != stem.data() + stem.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

bool is_image(const fs::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* known : {".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".bmp", ".tif", ".tiff"})
    if (extension == known) return true;
  return false;
}

std::vector<fs::path> images_in(const fs::path& directory, const std::string& source) {
  std::error_code error;
  if (!fs::is_directory(directory, error))
    throw InputError(source, 0, "directory", directory.string(), "a directory of images (left/ and right/)");
  std::vector<fs::path> images;
  for (const fs::directory_entry& entry : fs::directory_iterator(directory, error))
    if (entry.is_regular_file() && is_image(entry.path())) images.push_back(entry.path());
  if (error) throw InputError(source, 0, "directory", directory.string(), "a readable directory");
  std::sort(images.begin(), images.end());
  if (images.empty()) throw InputError(source, 0, "directory", directory.string(), "at least one image");
  return images;
}

cv::Mat read_grey(const fs::path& path, cv::Size expected, const std::string& source) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) throw InputError(source, 0, "image", path.string(), "a readable image file");
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (image.empty()) throw InputError(source, 0, "image", path.string(), "a readable image (PNG, JPEG, PGM, …)");
  if (image.size() != expected)
    throw InputError(source, 0, "image size", path.string() + " is " + size_text(image.size()),
                     size_text(expected) + " (the stereo head's calibrated image size)");
  return image;
}

class RecordedSource : public StereoSource {
 public:
  RecordedSource(const std::string& directory, const SourceSettings& settings)
      : source_("recorded:" + directory), size_(settings.image_size) {
    const fs::path root(directory);
    const std::vector<fs::path> lefts = images_in(root / "left", source_), rights = images_in(root / "right", source_);
    bool stamped = true;
    for (const auto* side : {&lefts, &rights})
      for (const fs::path& path : *side) stamped = stamped && stamp_of(path.stem().string()).has_value();

    if (stamped) {
      // Nearest right stamp within the tolerance; each right image partners one left image at most.
      std::map<double, fs::path> by_stamp;
      for (const fs::path& right : rights) by_stamp[*stamp_of(right.stem().string())] = right;
      for (const fs::path& left : lefts) {
        const double stamp = *stamp_of(left.stem().string());
        auto best = by_stamp.end();
        for (auto it = by_stamp.lower_bound(stamp - settings.sync_tolerance_s);
             it != by_stamp.end() && it->first <= stamp + settings.sync_tolerance_s; ++it)
          if (best == by_stamp.end() || std::abs(it->first - stamp) < std::abs(best->first - stamp)) best = it;
        if (best == by_stamp.end())
          throw InputError(source_, 0, "left image", left.string(),
                           "a right image within " + quote_number(settings.sync_tolerance_s) + " s of its timestamp");
        pairs_.push_back({left, best->second, stamp, std::nullopt});
        by_stamp.erase(best);
      }
      if (!by_stamp.empty())
        throw InputError(source_, 0, "right image", by_stamp.begin()->second.string(),
                         "a left image within " + quote_number(settings.sync_tolerance_s) + " s of its timestamp");
      // File names sort as text ("10.0" before "2.0"): play the pairs in the order of their stamps.
      std::sort(pairs_.begin(), pairs_.end(), [](const Pair& x, const Pair& y) { return x.stamp < y.stamp; });
    } else {
      std::map<std::string, fs::path> by_name;
      for (const fs::path& right : rights) by_name[right.stem().string()] = right;
      for (const fs::path& left : lefts) {
        const auto partner = by_name.find(left.stem().string());
        if (partner == by_name.end())
          throw InputError(source_, 0, "left image", left.string(), "a right image of the same name in right/");
        pairs_.push_back({left, partner->second, double(pairs_.size()), std::nullopt});
        by_name.erase(partner);
      }
      if (!by_name.empty())
        throw InputError(source_, 0, "right image", by_name.begin()->second.string(),
                         "a left image of the same name in left/");
    }

    const fs::path trajectory_path = root / "trajectory.tum";
    if (input_path_exists(trajectory_path.string())) {
      const std::vector<StampedPose> trajectory = load_tum_trajectory(trajectory_path.string());
      if (!stamped && trajectory.size() != pairs_.size())
        throw InputError(trajectory_path.string(), 0, "rows", std::to_string(trajectory.size()),
                         std::to_string(pairs_.size()) + " poses, one per image pair in name order");
      for (std::size_t k = 0; k < pairs_.size(); ++k) {
        pairs_[k].pose = stamped ? pose_at(trajectory, pairs_[k].stamp, settings.sync_tolerance_s) : trajectory[k].pose;
        if (!pairs_[k].pose)
          throw InputError(trajectory_path.string(), 0, "timestamp", quote_number(pairs_[k].stamp),
                           "a pose within " + quote_number(settings.sync_tolerance_s) + " s of image " +
                               pairs_[k].left.filename().string());
      }
    }
    // Or the poses in Vantage's pose CSV (engine/pose_io.h), one row per pair in the order they play.
    const fs::path csv_path = root / "trajectory.csv";
    if (input_path_exists(csv_path.string())) {
      if (input_path_exists(trajectory_path.string()))
        throw InputError(csv_path.string(), 0, "file", csv_path.string(),
                         "one trajectory per recording (there is a trajectory.tum too)");
      const std::vector<Pose> poses = load_poses(csv_path.string());
      if (poses.size() != pairs_.size())
        throw InputError(csv_path.string(), 0, "rows", std::to_string(poses.size()),
                         std::to_string(pairs_.size()) + " poses, one per image pair in the order they play");
      for (std::size_t k = 0; k < pairs_.size(); ++k) pairs_[k].pose = poses[k];
    }
  }

  std::optional<StereoImages> next() override {
    if (next_ == pairs_.size()) return std::nullopt;
    const Pair& pair = pairs_[next_++];
    StereoImages images;
    images.left = read_grey(pair.left, size_, source_);
    images.right = read_grey(pair.right, size_, source_);
    images.stamp = pair.stamp;
    images.name = pair.left.stem().string();
    images.left_pose = pair.pose;
    return images;
  }

  std::optional<std::size_t> size() const override { return pairs_.size(); }

 private:
  struct Pair {
    fs::path left, right;
    double stamp;
    std::optional<Pose> pose;
  };
  std::string source_;
  cv::Size size_;
  std::vector<Pair> pairs_;
  std::size_t next_ = 0;
};

// One capture device read on its own thread, so that a device that blocks (a stalled camera, a pipe nobody
// writes) is noticed after a timeout instead of hanging the program. The thread owns the VideoCapture and is
// detached; when the source goes it is asked to quit and given a second to close its capture, so that it never
// runs OpenCV code while the process tears OpenCV down (a crash at exit, seen once in CI). A read that never
// returns then ends with the process.
class CaptureDevice {
 public:
  explicit CaptureDevice(std::string name) : state_(std::make_shared<State>()) {
    state_->name = std::move(name);
    std::thread([state = state_] {
      run(*state);
      std::lock_guard lock(state->mutex);
      state->finished = true;
      state->exited.notify_all();
    }).detach();
  }
  ~CaptureDevice() {
    std::unique_lock lock(state_->mutex);
    state_->quit = true;
    state_->wake.notify_all();
    state_->exited.wait_for(lock, std::chrono::seconds(1), [&] { return state_->finished; });
  }

  struct Frame {
    cv::Mat image;
    double stamp = 0;
  };
  // Asks for the next frame; `collect` waits for it. Two devices asked one after the other grab at the same time.
  void request() {
    std::lock_guard lock(state_->mutex);
    state_->requested = true;
    state_->wake.notify_all();
  }
  // nullopt: the stream ended (a file played to its end). Throws InputError on a stall or a failed open.
  std::optional<Frame> collect(std::chrono::milliseconds timeout, const std::string& source) {
    std::unique_lock lock(state_->mutex);
    if (!state_->done.wait_for(lock, timeout, [&] { return !state_->requested; }))
      throw InputError(source, 0, "device", state_->name,
                       "a frame within " + quote_number(double(timeout.count()) / 1000.0) +
                           " s (the device stalled or never opened)");
    if (!state_->error.empty()) throw InputError(source, 0, "device", state_->name, state_->error);
    if (state_->ended) return std::nullopt;
    if (state_->frame.depth() != CV_8U)
      throw InputError(source, 0, "device", state_->name, "8-bit frames (this one delivers " +
                                                              std::to_string(8 * state_->frame.elemSize1()) + "-bit)");
    return Frame{state_->frame, state_->stamp};
  }
  std::optional<Frame> read(std::chrono::milliseconds timeout, const std::string& source) {
    request();
    return collect(timeout, source);
  }

 private:
  struct State {
    std::string name;
    std::mutex mutex;
    std::condition_variable wake, done, exited;
    bool requested = false, quit = false, ended = false, finished = false;  // finished: run() returned
    std::string error;
    cv::Mat frame;
    double stamp = 0;
  };

  static void run(State& state) {
    cv::VideoCapture capture;
    int index = -1;
    const bool is_device = std::from_chars(state.name.data(), state.name.data() + state.name.size(), index).ec ==
                               std::errc() &&
                           std::to_string(index) == state.name;
    const auto start = std::chrono::steady_clock::now();
    bool opened = false;
    for (;;) {
      {
        std::unique_lock lock(state.mutex);
        state.wake.wait(lock, [&] { return state.requested || state.quit; });
        if (state.quit) return;
      }
      std::string error;
      cv::Mat frame;
      double stamp = 0;
      bool ended = false;
      if (!opened) {
        // Files and streams through FFmpeg only: other OpenCV back-ends print their own errors when they refuse.
        opened = is_device ? capture.open(index) : capture.open(state.name, cv::CAP_FFMPEG);
        if (!opened) error = "a capture device, video file or stream OpenCV can open";
      }
      if (opened) {
        if (!capture.read(frame) || frame.empty()) {
          // A file ends; a camera that stops delivering has been unplugged or failed.
          if (is_device) error = "a device that keeps delivering frames (it stopped)";
          ended = !is_device;
        } else {
          // Files and streams carry their own timestamps; for a camera whose driver gives none, the time of
          // capture since the source opened stands in.
          const double position_ms = capture.get(cv::CAP_PROP_POS_MSEC);
          stamp = !is_device || position_ms > 0
                      ? position_ms / 1000.0
                      : std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        }
      }
      std::lock_guard lock(state.mutex);
      state.error = error;
      state.ended = ended;
      state.frame = frame;
      state.stamp = stamp;
      state.requested = false;
      state.done.notify_all();
      if (!error.empty()) return;
    }
  }

  std::shared_ptr<State> state_;
};

class LiveSource : public StereoSource {
 public:
  LiveSource(const std::string& spec, const SourceSettings& settings, std::optional<std::vector<StampedPose>> trajectory)
      : source_("live:" + spec), settings_(settings), trajectory_(std::move(trajectory)) {
    const std::size_t comma = spec.find(',');
    if (spec.empty() || (comma != std::string::npos && (comma == 0 || comma + 1 == spec.size())))
      throw InputError(source_, 0, "devices", spec, "live:LEFT,RIGHT (two devices) or live:STREAM (side by side)");
    left_ = std::make_unique<CaptureDevice>(spec.substr(0, comma));
    if (comma != std::string::npos) right_ = std::make_unique<CaptureDevice>(spec.substr(comma + 1));
  }

  std::optional<StereoImages> next() override {
    StereoImages images;
    images.name = std::to_string(frames_++);
    if (!right_) {
      const auto frame = left_->read(settings_.stall_timeout, source_);
      if (!frame) return std::nullopt;
      const cv::Mat grey = to_grey(frame->image);
      const cv::Size expected(settings_.image_size.width * 2, settings_.image_size.height);
      if (grey.size() != expected)
        throw InputError(source_, 0, "frame size", size_text(grey.size()),
                         size_text(expected) + " (left and right side by side at the head's calibrated size)");
      images.left = grey(cv::Rect(0, 0, expected.width / 2, expected.height)).clone();
      images.right = grey(cv::Rect(expected.width / 2, 0, expected.width / 2, expected.height)).clone();
      images.stamp = frame->stamp;
    } else {
      left_->request();
      right_->request();
      auto left = left_->collect(settings_.stall_timeout, source_);
      auto right = right_->collect(settings_.stall_timeout, source_);
      // Advance whichever side is behind until the stamps agree; a few frames of skew are normal at start-up.
      for (int tries = 0; left && right && std::abs(left->stamp - right->stamp) > settings_.sync_tolerance_s; ++tries) {
        if (tries == 30)
          throw InputError(source_, 0, "timestamps",
                           quote_number(left->stamp) + " s (left) vs " + quote_number(right->stamp) + " s (right)",
                           "pairs within " + quote_number(settings_.sync_tolerance_s) + " s (the streams drift apart)");
        if (left->stamp < right->stamp)
          left = left_->read(settings_.stall_timeout, source_);
        else
          right = right_->read(settings_.stall_timeout, source_);
      }
      if (!left || !right) return std::nullopt;
      images.left = to_grey(left->image);
      images.right = to_grey(right->image);
      for (const cv::Mat* image : {&images.left, &images.right})
        if (image->size() != settings_.image_size)
          throw InputError(source_, 0, "frame size", size_text(image->size()),
                           size_text(settings_.image_size) + " (the stereo head's calibrated image size)");
      images.stamp = left->stamp;
    }
    if (trajectory_) {
      images.left_pose = pose_at(*trajectory_, images.stamp, settings_.sync_tolerance_s);
      if (!images.left_pose)
        throw InputError(source_, 0, "timestamp", quote_number(images.stamp),
                         "a trajectory pose within " + quote_number(settings_.sync_tolerance_s) + " s");
    }
    return images;
  }

 private:
  std::string source_;
  SourceSettings settings_;
  std::optional<std::vector<StampedPose>> trajectory_;
  std::unique_ptr<CaptureDevice> left_, right_;
  std::size_t frames_ = 0;
};

std::string stamp_name(double stamp) {
  char name[64];
  std::snprintf(name, sizeof name, "%.6f", stamp);
  return name;
}

}  // namespace

std::unique_ptr<StereoSource> open_recorded_source(const std::string& directory, const SourceSettings& settings) {
  return std::make_unique<RecordedSource>(directory, settings);
}

std::unique_ptr<StereoSource> open_live_source(const std::string& spec, const SourceSettings& settings,
                                               std::optional<std::vector<StampedPose>> trajectory) {
  return std::make_unique<LiveSource>(spec, settings, std::move(trajectory));
}

StereoRecorder::StereoRecorder(std::string directory) : directory_(std::move(directory)) {
  for (const char* side : {"left", "right"}) fs::create_directories(fs::path(directory_) / side);
}

void StereoRecorder::write(const StereoImages& images) {
  const std::string name = stamp_name(images.stamp) + ".png";
  std::vector<std::uint8_t> left_png, right_png;
  cv::imencode(".png", images.left, left_png);
  cv::imencode(".png", images.right, right_png);
  write_files_atomically(
      {{(fs::path(directory_) / "left" / name).string(), std::string(left_png.begin(), left_png.end())},
       {(fs::path(directory_) / "right" / name).string(), std::string(right_png.begin(), right_png.end())}});
  if (images.left_pose) trajectory_.push_back({images.stamp, *images.left_pose});
}

void StereoRecorder::finish() {
  if (trajectory_.empty()) return;
  std::string text = "# timestamp tx ty tz qx qy qz qw: the left camera, world_T_camera (OpenCV camera frame)\n";
  for (const StampedPose& stamped : trajectory_) text += format_tum_line(stamped) + "\n";
  write_file_atomically((fs::path(directory_) / "trajectory.tum").string(), text);
}

struct StereoVideoWriter::Writers {
  cv::VideoWriter left, right;
};

StereoVideoWriter::StereoVideoWriter(const std::string& left_path, const std::string& right_path, cv::Size size,
                                     double fps)
    : writers_(std::make_shared<Writers>()), left_path_(left_path), right_path_(right_path) {
  const int ffv1 = cv::VideoWriter::fourcc('F', 'F', 'V', '1');
  if (!writers_->left.open(left_path, cv::CAP_FFMPEG, ffv1, fps, size, false))
    throw std::runtime_error("cannot write the lossless video " + left_path + " (FFV1 through OpenCV's FFmpeg)");
  if (!writers_->right.open(right_path, cv::CAP_FFMPEG, ffv1, fps, size, false))
    throw std::runtime_error("cannot write the lossless video " + right_path + " (FFV1 through OpenCV's FFmpeg)");
}

void StereoVideoWriter::write(const StereoImages& images) {
  writers_->left.write(images.left);
  writers_->right.write(images.right);
}

}  // namespace vantage::robots
