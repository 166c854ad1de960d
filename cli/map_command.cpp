// `vantage map`: a stream of stereo pairs (recorded, live, or the simulated head rendering a scene) through
// disparity matching into an occupancy map, written as an OctoMap file.
#include "cli/commands.h"
#include "cli/common.h"
#include "cli/progress.h"

#include "engine/error.h"
#include "engine/image_io.h"
#include "engine/input_file.h"
#include "engine/octomap_io.h"
#include "engine/output_file.h"
#include "engine/pose_io.h"
#include "engine/view_counting.h"
#include "engine/world_io.h"
#include "robots/map_update.h"
#include "robots/rendered_stereo.h"
#include "robots/stereo_calibration.h"
#include "robots/stereo_matching.h"
#include "robots/stereo_source.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <unistd.h>

namespace vantage::cli {

namespace {

namespace fs = std::filesystem;
using robots::StereoImages;

struct MapOptions {
  std::string source, robot, out, trajectory, bounds, images, record, video, report;
  double resolution = 0.05;
  double fps = 10;
  int stride = 2;
  std::size_t max_frames = 0;
  bool progress = false;
  BackendChoice backend;
};

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted = true; }

// Without --trajectory the simulated head stands at the middle of the scene's floor plan at `height` and turns
// round in steps of half its horizontal field of view, level and then tilted 20° down.
std::vector<Pose> turn_on_the_spot(const World& truth, const robots::StereoHead& head, double height) {
  const Eigen::AlignedBox3d bounds = truth.bounds();
  const Eigen::Vector3d centre(bounds.center().x(), bounds.center().y(), bounds.min().z() + height);
  const auto voxel = truth.voxel_at(centre);
  if (!voxel || !truth.at(*voxel).is_free())
    throw InputError("--trajectory", 0, "trajectory", "(none)",
                     "a trajectory file: the middle of the scene at " + quote_number(height) +
                         " m is not free space for the default turn on the spot");
  const double fov = 2 * std::atan((head.camera.width / 2.0) / head.camera.fx);
  const int steps = int(std::ceil(2 * std::numbers::pi / (fov / 2)));
  std::vector<Pose> poses;
  for (const double tilt_deg : {0.0, 20.0})
    for (int k = 0; k < steps; ++k) {
      const Pose head_pose = pose_from_pan_tilt(centre, 2 * std::numbers::pi * k / steps, tilt_deg * std::numbers::pi / 180);
      poses.push_back(head_pose * Eigen::Translation3d(-head.baseline / 2, 0, 0));
    }
  return poses;
}

// The map's grid: --bounds (snapped outwards to multiples of the resolution, as OctoMap's grid is) or the box of
// the trajectory's camera positions grown by the stereo range.
World empty_map(const std::optional<Eigen::AlignedBox3d>& bounds, double resolution) {
  const Eigen::Vector3d lo = (bounds->min() / resolution).array().floor() * resolution;
  const Eigen::Vector3d hi = (bounds->max() / resolution).array().ceil() * resolution;
  const Eigen::Vector3d cells = ((hi - lo) / resolution).array().round().max(1.0);
  // Every voxel carries 5 bytes of evidence and marks besides the world: the cap keeps that near 2 GB.
  constexpr double kMaxVoxels = 4e8;
  if (!(cells.prod() <= kMaxVoxels))
    throw InputError("--bounds", 0, "bounds",
                     quote_number(cells.x()) + " x " + quote_number(cells.y()) + " x " + quote_number(cells.z()) +
                         " voxels at --resolution " + quote_number(resolution),
                     "a map of at most 400 million voxels (a smaller --bounds or a coarser --resolution)");
  return World(lo, resolution, cells.cast<int>(), Cell::unknown());
}

// Files and folders a run writes besides the map (--record, --video, --images) go to temporary names first and
// take their own names only when the run ends well, so that an error leaves none of them behind.
class PendingOutputs {
 public:
  // A temporary name beside `path` for it, keeping its extension (FFmpeg picks the container by it).
  std::string add(const std::string& path) {
    const fs::path final_path(path);
    const fs::path temporary = final_path.parent_path() / (final_path.stem().string() + ".partial-" +
                                                           std::to_string(::getpid()) + final_path.extension().string());
    pending_.push_back({temporary, final_path});
    return temporary.string();
  }
  void commit() {
    for (const auto& [temporary, final_path] : pending_) {
      std::error_code error;
      if (fs::is_directory(temporary) && fs::is_directory(final_path)) {
        // --images into an existing folder: the files move in.
        for (const auto& entry : fs::directory_iterator(temporary)) fs::rename(entry.path(), final_path / entry.path().filename());
        fs::remove(temporary, error);
      } else {
        fs::rename(temporary, final_path);
      }
    }
    pending_.clear();
  }
  ~PendingOutputs() {
    std::error_code error;
    for (const auto& entry : pending_) fs::remove_all(entry.first, error);
  }

 private:
  std::vector<std::pair<fs::path, fs::path>> pending_;
};

void make_folder(const std::string& path, const std::string& option) {
  std::error_code error;
  fs::create_directories(path, error);
  if (error) throw InputError(option, 0, option.substr(2), path, "a folder that can be made (" + error.message() + ")");
}

Eigen::AlignedBox3d parse_bounds(const std::string& text) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    values.push_back(parse_finite_number(text.substr(start, comma - start), "--bounds", 0, "bounds"));
    start = comma + 1;
  }
  if (values.size() != 6) throw InputError("--bounds", 0, "bounds", text, "xmin,ymin,zmin,xmax,ymax,zmax");
  const Eigen::Vector3d lo(values[0], values[1], values[2]), hi(values[3], values[4], values[5]);
  if (!(lo.array() < hi.array()).all()) throw InputError("--bounds", 0, "bounds", text, "each min below its max");
  return {lo, hi};
}

struct ParsedSource {
  std::string kind, rest;
};
ParsedSource parse_source(const std::string& spec) {
  const std::size_t colon = spec.find(':');
  const std::string kind = colon == std::string::npos ? spec : spec.substr(0, colon);
  if (colon == std::string::npos || colon + 1 == spec.size() || (kind != "recorded" && kind != "live" && kind != "sim"))
    throw InputError("--source", 0, "source", spec, "recorded:DIR, live:LEFT,RIGHT, live:SIDE_BY_SIDE or sim:SCENE");
  return {kind, spec.substr(colon + 1)};
}

void run_map(const MapOptions& options) {
  const ParsedSource source = parse_source(options.source);
  if (!(options.resolution > 0 && std::isfinite(options.resolution)))
    throw InputError("--resolution", 0, "resolution", quote_number(options.resolution), "a voxel size > 0 m");
  if (!(options.fps > 0 && std::isfinite(options.fps)))
    throw InputError("--fps", 0, "fps", quote_number(options.fps), "a frame rate > 0");
  if (options.stride < 1) throw InputError("--stride", 0, "stride", std::to_string(options.stride), "a stride >= 1");
  if (lower_case_extension(options.out) != ".bt" && lower_case_extension(options.out) != ".ot")
    throw InputError("--out", 0, "out", options.out, "a file name ending in .bt or .ot");
  std::vector<std::string> videos;
  if (!options.video.empty()) {
    const std::size_t comma = options.video.find(',');
    if (comma == std::string::npos || comma == 0 || comma + 1 == options.video.size())
      throw InputError("--video", 0, "video", options.video, "LEFT.mkv,RIGHT.mkv");
    videos = {options.video.substr(0, comma), options.video.substr(comma + 1)};
  }
  if (!options.record.empty() && input_path_exists(options.record))
    throw InputError("--record", 0, "record", options.record, "a folder that does not exist yet (a new recording)");
  std::vector<std::pair<std::string, std::string>> inputs = {{"--robot", options.robot},
                                                             {"--trajectory", options.trajectory}};
  if (source.kind == "live") {
    std::size_t start = 0;
    for (std::size_t comma; (comma = source.rest.find(',', start)) != std::string::npos; start = comma + 1)
      inputs.emplace_back("--source", source.rest.substr(start, comma - start));
    inputs.emplace_back("--source", source.rest.substr(start));
  } else {
    inputs.emplace_back("--source", source.rest);
  }
  std::vector<std::pair<std::string, std::string>> outputs = {
      {"--out", options.out}, {"--report", options.report}, {"--record", options.record}, {"--images", options.images}};
  for (const std::string& video_path : videos) outputs.emplace_back("--video", video_path);
  refuse_clobbering(outputs, inputs);
  if (source.kind == "recorded" && !options.trajectory.empty())
    throw InputError("--trajectory", 0, "trajectory", options.trajectory,
                     "no --trajectory with recorded: (the recording's poses are DIR/trajectory.tum)");

  robots::RobotDescription robot = robots::load_robot(options.robot);
  robots::StereoHead& head = robot.stereo;
  std::optional<std::vector<StampedPose>> trajectory;
  if (!options.trajectory.empty()) trajectory = load_tum_trajectory(options.trajectory);
  std::optional<Eigen::AlignedBox3d> bounds;
  if (!options.bounds.empty()) bounds = parse_bounds(options.bounds);

  // The source, and the truth behind a simulated one.
  std::optional<World> truth;
  std::unique_ptr<Evaluator> truth_renderer;
  std::unique_ptr<robots::StereoSource> stream;
  std::optional<robots::StereoRectifier> rectifier;
  std::string calibration_path;  // the calibration raw pairs are rectified with, if any
  robots::SourceSettings settings;
  if (source.kind != "sim") {
    // Raw pairs: a recording carries its calibration (stereo.yaml), else the robot's camera file may be one; the
    // head then is the rectified one it describes.
    const fs::path recorded_calibration = fs::path(source.rest) / "stereo.yaml";
    calibration_path = source.kind == "recorded" && input_path_exists(recorded_calibration.string())
                           ? recorded_calibration.string()
                           : head.calibration_file;
    if (!calibration_path.empty()) {
      const robots::StereoCalibration calibration = robots::load_stereo_calibration(calibration_path);
      head.camera = robots::rectified_camera(calibration);
      head.camera.near = head.min_depth;
      head.camera.far = head.max_depth;
      head.baseline = robots::rectified_baseline(calibration);
      if (!(head.baseline > 0))
        throw InputError(calibration_path, 0, "right.projection_matrix", "baseline " + quote_number(head.baseline),
                         "a right camera to the right of the left one (P_right[0,3] < 0; left and right swapped?)");
      rectifier.emplace(calibration);
    }
    settings.image_size = {head.camera.width, head.camera.height};
  }
  if (source.kind == "recorded") {
    stream = robots::open_recorded_source(source.rest, settings);
    // Its poses size the map when --bounds is not given.
    const fs::path recorded_trajectory = fs::path(source.rest) / "trajectory.tum";
    const fs::path recorded_poses = fs::path(source.rest) / "trajectory.csv";
    if (input_path_exists(recorded_trajectory.string())) {
      trajectory = load_tum_trajectory(recorded_trajectory.string());
    } else if (input_path_exists(recorded_poses.string())) {
      trajectory.emplace();
      for (const Pose& pose : load_poses(recorded_poses.string())) trajectory->push_back({0, pose});
    }
  } else if (source.kind == "live") {
    stream = robots::open_live_source(source.rest, settings, trajectory);
  } else {
    truth = load_world_option(source.rest, "");
    truth_renderer = make_backend(options.backend, *truth);
    std::vector<Pose> poses;
    if (trajectory)
      for (const StampedPose& stamped : *trajectory) {
        // Both cameras, checked here where the file and line are known rather than when the frame is rendered.
        const std::pair<const char*, Pose> cameras[] = {{"left", stamped.pose},
                                                        {"right", robots::right_camera_of(head, stamped.pose)}};
        for (const auto& [side, pose] : cameras)
          if (const PoseStatus status = classify_pose(*truth, pose); status != PoseStatus::ok) {
            const Eigen::Vector3d p = pose.translation();
            throw InputError(options.trajectory, stamped.line, "pose",
                             quote_number(p.x()) + " " + quote_number(p.y()) + " " + quote_number(p.z()) + " (" +
                                 side + " camera " + to_string(status) + ")",
                             "both cameras in free voxels of the scene " + source.rest);
          }
        poses.push_back(stamped.pose);
      }
    else
      poses = turn_on_the_spot(*truth, head, robot.camera_heights.front());
    // The poses as a TUM file carries them (a quaternion, 17 digits), so that --record replays the very same bits.
    for (Pose& pose : poses) pose = parse_tum_trajectory(format_tum_line({0, pose}), "pose").front().pose;
    if (!bounds) bounds = truth->bounds();
    stream = std::make_unique<robots::RenderedStereoStream>(*truth_renderer, *truth, head, std::move(poses),
                                                            options.fps);
  }
  if (!bounds) {
    if (!trajectory && source.kind == "live")
      throw InputError("--bounds", 0, "bounds", "(none)", "--bounds or a --trajectory for a live source");
    // Every pose is known up front for a recording (its trajectory) and for a live source given --trajectory.
    Eigen::AlignedBox3d box;
    if (trajectory)
      for (const StampedPose& stamped : *trajectory) box.extend(stamped.pose.translation());
    if (box.isEmpty())
      throw InputError("--bounds", 0, "bounds", "(none)", "--bounds (the recording has no trajectory to size the map)");
    bounds = Eigen::AlignedBox3d(box.min().array() - head.max_depth, box.max().array() + head.max_depth);
  }
  robots::BeliefMap belief(empty_map(bounds, options.resolution), robots::SensorModel::log_odds, head.max_depth);
  PendingOutputs pending;
  std::unique_ptr<Evaluator> belief_renderer;
  std::string images_folder;
  if (!options.images.empty()) {
    make_folder(options.images, "--images");
    images_folder = pending.add(options.images);
    make_folder(images_folder, "--images");
    belief_renderer = make_backend(options.backend, belief.world());
  }
  std::optional<robots::StereoRecorder> recorder;
  std::string record_folder;
  if (!options.record.empty()) {
    record_folder = pending.add(options.record);
    make_folder(record_folder, "--record");
    recorder.emplace(record_folder);
  }
  std::optional<robots::StereoVideoWriter> video;
  if (!videos.empty()) {
    // The pairs as they come (raw where a calibration rectifies them): a live replay rectifies them again.
    const std::string left = pending.add(videos[0]), right = pending.add(videos[1]);
    try {
      video.emplace(left, right, settings.image_size.area() > 0 ? settings.image_size
                                                               : cv::Size(head.camera.width, head.camera.height),
                    options.fps);
    } catch (const std::runtime_error& error) {
      throw InputError("--video", 0, "video", options.video, "video files FFmpeg can write (" + std::string(error.what()) + ")");
    }
  }

  g_interrupted = false;
  const auto previous_handler = std::signal(SIGINT, on_interrupt);
  ProgressLine progress("map", "frames", stream->size(), options.progress);
  const auto start = std::chrono::steady_clock::now();
  std::size_t frames = 0, points = 0;
  double matching_s = 0, integration_s = 0;
  while (!g_interrupted && (options.max_frames == 0 || frames < options.max_frames)) {
    std::optional<StereoImages> images = stream->next();
    if (!images) break;
    if (!images->left_pose)
      throw InputError(options.source, 0, "pose", "frame " + images->name,
                       "a camera pose for every frame (a trajectory.tum in the recording, or --trajectory)");
    if (!belief.world().voxel_at(images->left_pose->translation()))
      throw InputError(options.source, 0, "pose",
                       "frame " + images->name + " at (" + quote_number(images->left_pose->translation().x()) + ", " +
                           quote_number(images->left_pose->translation().y()) + ", " +
                           quote_number(images->left_pose->translation().z()) + ")",
                       "a camera inside the map (--bounds)");
    // Recorded as they came, so that a replay with the same calibration rectifies them the same way.
    if (recorder) recorder->write(*images);
    if (video) video->write(*images);
    if (rectifier) {
      cv::Mat left, right;
      rectifier->rectify(images->left, images->right, left, right);
      images->left = left;
      images->right = right;
    }
    const auto matching_start = std::chrono::steady_clock::now();
    const cv::Mat disparity = robots::match_disparity(images->left, images->right, head.matching);
    const robots::StereoFrame frame = robots::frame_from_disparity(disparity, head, *images->left_pose, options.stride);
    const auto integration_start = std::chrono::steady_clock::now();
    belief.integrate(frame);
    const auto integration_end = std::chrono::steady_clock::now();
    matching_s += std::chrono::duration<double>(integration_start - matching_start).count();
    integration_s += std::chrono::duration<double>(integration_end - integration_start).count();
    points += frame.points.size();
    if (belief_renderer) {
      const std::string stem = (fs::path(images_folder) / ("frame_" + images->name)).string();
      cv::imwrite(stem + "_disparity.png", robots::disparity_picture(disparity, head.matching.num_disparities));
      write_label_png(belief_renderer->render(head.camera, *images->left_pose), stem + "_map.png",
                      LabelShading{head.camera, *images->left_pose});
    }
    ++frames;
    progress.update(frames, std::to_string(points) + " points");
  }
  std::signal(SIGINT, previous_handler);
  progress.finish();
  if (recorder) {
    recorder->finish();
    if (!calibration_path.empty()) fs::copy_file(calibration_path, fs::path(record_folder) / "stereo.yaml");
  }
  video.reset();  // closes the files
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  save_octomap(belief.world(), options.out);
  std::int64_t occupied = 0, free = 0;
  const World& map = belief.world();
  for (int z = 0; z < map.dims().z(); ++z)
    for (int y = 0; y < map.dims().y(); ++y)
      for (int x = 0; x < map.dims().x(); ++x) {
        const Cell cell = map.at({x, y, z});
        occupied += cell.is_solid();
        free += cell.is_free();
      }
  if (!options.report.empty()) {
    const nlohmann::json report = {{"frames", frames},
                                   {"points", points},
                                   {"seconds", elapsed},
                                   {"frames_per_second", frames / std::max(elapsed, 1e-9)},
                                   {"matching_seconds", matching_s},
                                   {"integration_seconds", integration_s},
                                   {"occupied_voxels", occupied},
                                   {"free_voxels", free},
                                   {"interrupted", bool(g_interrupted)}};
    write_file_atomically(options.report, report.dump(2) + "\n");
  }
  pending.commit();
  std::cout << (g_interrupted ? "stopped by Ctrl-C after " : "mapped ") << frames << " frame"
            << (frames == 1 ? "" : "s") << " (" << points << " points, " << std::fixed;
  std::cout.precision(1);
  std::cout << frames / std::max(elapsed, 1e-9) << " frames/s): " << occupied << " occupied and " << free
            << " free voxels in " << options.out << '\n';
  if (g_interrupted) throw CLI::RuntimeError("", 130);
}

}  // namespace

void add_map_command(CLI::App& app) {
  auto options = std::make_shared<MapOptions>();
  CLI::App* map = app.add_subcommand("map", "Build an occupancy map (OctoMap) from a stream of stereo pairs");
  map->add_option("--source", options->source,
                  "recorded:DIR (DIR/left, DIR/right, optional trajectory.tum and stereo.yaml), live:LEFT,RIGHT or "
                  "live:SIDE_BY_SIDE (devices, video files or streams), sim:SCENE (the scene rendered with texture)")
      ->required();
  map->add_option("--robot", options->robot, "Robot description (its stereo head and matcher settings)")->required();
  map->add_option("--out", options->out, "The map (.bt or .ot)")->required();
  map->add_option("--trajectory", options->trajectory,
                  "Left camera poses, TUM format (timestamp tx ty tz qx qy qz qw): live: by timestamp; sim: the "
                  "poses rendered, in order");
  map->add_option("--bounds", options->bounds, "Map region xmin,ymin,zmin,xmax,ymax,zmax (default: the scene's, or the "
                                               "trajectory's grown by the stereo range)");
  map->add_option("--resolution", options->resolution, "Voxel size (m)")->capture_default_str();
  map->add_option("--stride", options->stride, "Use every N-th pixel each way for the map")->capture_default_str();
  map->add_option("--fps", options->fps, "Frame rate of the simulated head and of --video")->capture_default_str();
  map->add_option("--max-frames", options->max_frames, "Stop after this many frames (0 = the whole stream)");
  map->add_option("--images", options->images, "Per-frame disparity and map label PNGs into this directory");
  map->add_option("--record", options->record, "Also write the pairs as a recording (for recorded:DIR)");
  map->add_option("--video", options->video, "Also write the pairs as lossless videos LEFT.mkv,RIGHT.mkv (for live:)");
  map->add_option("--report", options->report, "Frames, points, timings and voxel counts as JSON");
  add_progress_flag(*map, options->progress);
  add_backend_options(*map, options->backend);
  map->callback([options] { run_map(*options); });
}

}  // namespace vantage::cli
