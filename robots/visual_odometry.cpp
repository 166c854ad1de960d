#include "robots/visual_odometry.h"

#include "robots/stereo_matching.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vantage::robots {

namespace {

cv::Mat camera_matrix(const Camera& camera) {
  return (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
}

// Pyramidal KLT of the corners at `from` in `previous` into `current`, each started at its entry of `to`, which
// receives where it converged; `found` and `error` (the mean absolute grey difference over the window) per corner.
// `max_level` is OpenCV's: 0 works on the full image only, 2 on three levels.
void follow_corners(const cv::Mat& previous, const cv::Mat& current, const std::vector<cv::Point2f>& from,
                    std::vector<cv::Point2f>& to, int window, int max_level, std::vector<std::uint8_t>& found,
                    std::vector<float>& error) {
  cv::calcOpticalFlowPyrLK(previous, current, from, to, found, error, cv::Size(window, window), max_level,
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01),
                           cv::OPTFLOW_USE_INITIAL_FLOW);
}

double deepest_usable_depth(const StereoHead& head, const VisualOdometryOptions& options) {
  return std::min(options.max_depth, head.max_depth);
}

}  // namespace

StereoVisualOdometry::StereoVisualOdometry(const StereoHead& head, VisualOdometryOptions options)
    : head_(head), options_(options), orb_(cv::ORB::create(options.detected_corners, 1.2f, 8, options.detector_border_px)) {}

int odometry_matching_block(const StereoHead& head) {
  return head.matching.block_size > 1 ? std::max(5, head.matching.block_size) : 9;
}

MeasurableDisparities measurable_disparities(const StereoHead& head, const VisualOdometryOptions& options) {
  // sparse_disparity keeps a whole-pixel minimum in [1, top − 1], top = min(num_disparities − 1,
  // round(u) − block/2), refined by at most ½: a disparity up to num_disparities − 1.5 has its minimum at
  // num_disparities − 2 at most.
  // The window's rule, round(u) − round(d) ≥ block/2 + 1, is a staircase in (u, d) whose midline is
  // u − d = block/2 + ½ (exact for whole disparities, off by up to ½ px between them).
  const int half_block = odometry_matching_block(head) / 2;
  MeasurableDisparities m;
  m.min = std::max(0.5, head.camera.fx * head.baseline / deepest_usable_depth(head, options));
  m.max = head.matching.num_disparities - 1.5;
  m.right_margin = half_block + 0.5;
  return m;
}

bool StereoVisualOdometry::usable(float d) const {
  // A disparity of zero or NaN lifts to no point; too small a one to a point with too little parallax.
  return d > 0.0f && head_.camera.fx * head_.baseline / d <= deepest_usable_depth(head_, options_);
}

std::optional<Pose> StereoVisualOdometry::solve_motion(const std::vector<cv::Point3f>& object,
                                                       const std::vector<cv::Point2f>& image, int method,
                                                       bool from_velocity, int& inlier_count) const {
  const cv::Mat intrinsics = camera_matrix(head_.camera);
  const Pose guess = velocity_.inverse();
  cv::Mat rotation_guess, rvec, tvec;
  cv::eigen2cv(Eigen::Matrix3d(guess.linear()), rotation_guess);
  cv::Rodrigues(rotation_guess, rvec);
  cv::eigen2cv(Eigen::Vector3d(guess.translation()), tvec);
  std::vector<int> inliers;
  const bool solved = cv::solvePnPRansac(object, image, intrinsics, cv::noArray(), rvec, tvec, from_velocity,
                                         options_.ransac_iterations, float(options_.ransac_reprojection_px), 0.999,
                                         inliers, method);
  if (!solved || int(inliers.size()) < options_.min_inliers) return std::nullopt;
  std::vector<cv::Point3f> object_in;
  std::vector<cv::Point2f> image_in;
  for (const int n : inliers) {
    object_in.push_back(object[std::size_t(n)]);
    image_in.push_back(image[std::size_t(n)]);
  }
  cv::solvePnPRefineLM(object_in, image_in, intrinsics, cv::noArray(), rvec, tvec);
  cv::Mat rotation;
  cv::Rodrigues(rvec, rotation);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  cv::cv2eigen(rotation, r);
  cv::cv2eigen(tvec, t);
  Pose current_T_previous = Pose::Identity();
  current_T_previous.linear() = r;
  current_T_previous.translation() = t;
  if (!current_T_previous.matrix().allFinite()) return std::nullopt;
  // Cheirality: the mirror solution puts (nearly) every inlier behind the camera; a stray inlier or two behind
  // it does not make a motion wrong.
  std::size_t behind = 0;
  for (const cv::Point3f& o : object_in) behind += (current_T_previous * Eigen::Vector3d(o.x, o.y, o.z)).z() <= 0;
  if (behind * 10 > object_in.size()) return std::nullopt;
  if (current_T_previous.translation().norm() > options_.max_step_translation) return std::nullopt;
  inlier_count = int(inliers.size());
  return current_T_previous.inverse();
}

OdometryStep StereoVisualOdometry::track(const cv::Mat& left_grey, const cv::Mat& right_grey) {
  if (left_grey.empty() || left_grey.type() != CV_8UC1 || right_grey.type() != CV_8UC1 ||
      right_grey.size() != left_grey.size())
    throw std::invalid_argument("StereoVisualOdometry::track: needs two 8-bit rectified images of one size");
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  orb_->detectAndCompute(left_grey, cv::noArray(), keypoints, descriptors);
  std::vector<cv::Point2f> corners;
  for (const cv::KeyPoint& keypoint : keypoints) corners.push_back(keypoint.pt);
  const std::vector<float> disparity =
      sparse_disparity(left_grey, right_grey, corners, head_.matching.num_disparities, odometry_matching_block(head_));

  OdometryStep step;
  if (!features_.empty()) {
    std::vector<cv::Point3f> object;  // previous camera frame
    std::vector<cv::Point2f> image;   // current pixels
    std::vector<int> previous_of;     // the feature each came from
    const Camera& k = head_.camera;
    const auto point_of = [&](const TrackedFeature& f) {
      const double z = k.fx * head_.baseline / f.disparity;
      return Eigen::Vector3d(z * (f.u - k.cx) / k.fx, z * (f.v - k.cy) / k.fy, z);
    };
    const auto add = [&](int previous, const cv::Point2f& here) {
      const Eigen::Vector3d p = point_of(features_[std::size_t(previous)]);
      object.emplace_back(float(p.x()), float(p.y()), float(p.z()));
      image.push_back(here);
      previous_of.push_back(previous);
    };
    if (expected_motion_) {
      // Guided by the expected motion: each corner of the previous frame is followed by KLT (three pyramid levels)
      // from where that motion puts its 3-D point, and kept where it converges within search_radius_px of there
      // with a small patch difference. Matching ORB descriptors instead, even within that radius, kept 60 % of the
      // corners that stayed in view (the noise texture's corners look alike, and ORB finds each one again only now
      // and then); KLT so seeded keeps 88 % (vo_room, seed 1, the first 50 steps).
      const Pose current_T_previous = expected_motion_->inverse();
      std::vector<cv::Point2f> before, predicted;
      std::vector<int> which;
      for (std::size_t q = 0; q < features_.size(); ++q) {
        const Eigen::Vector3d p = current_T_previous * point_of(features_[q]);
        if (p.z() <= 0) continue;
        const double u = k.fx * p.x() / p.z() + k.cx, v = k.fy * p.y() / p.z() + k.cy;
        if (!(u >= 0 && v >= 0 && u <= k.width - 1 && v <= k.height - 1)) continue;
        before.emplace_back(float(features_[q].u), float(features_[q].v));
        predicted.emplace_back(float(u), float(v));
        which.push_back(int(q));
      }
      if (!before.empty()) {
        std::vector<cv::Point2f> found_at = predicted;
        std::vector<std::uint8_t> found;
        std::vector<float> error;
        follow_corners(previous_left_, left_grey, before, found_at, 21, 2, found, error);
        for (std::size_t n = 0; n < before.size(); ++n)
          if (found[n] && cv::norm(found_at[n] - predicted[n]) < options_.search_radius_px &&
              error[n] < options_.max_track_error)
            add(which[n], found_at[n]);
      }
    } else {
      // Each corner of the previous frame (with its 3-D point) to its nearest descriptor here, kept when clearly
      // nearer than the second nearest (Lowe's ratio test).
      std::vector<std::vector<cv::DMatch>> matches;
      if (!descriptors.empty()) cv::BFMatcher(cv::NORM_HAMMING).knnMatch(descriptors_, descriptors, matches, 2);
      for (const std::vector<cv::DMatch>& m : matches) {
        if (m.size() < 2 || m[0].distance > options_.match_ratio * m[1].distance) continue;
        add(m[0].queryIdx, keypoints[std::size_t(m[0].trainIdx)].pt);
      }
      // ORB places corners found on its coarser octaves to a pixel or worse; KLT over two pyramid levels (max level
      // 1) from each match aligns the previous corner's patch to a sub-pixel position here (PnP on 6 m far walls
      // needs it: the first step of vo_room's start was 14 cm off with the ORB positions, ~1 cm with the refined
      // ones).
      if (!image.empty()) {
        std::vector<cv::Point2f> before;
        for (const int q : previous_of)
          before.emplace_back(float(features_[std::size_t(q)].u), float(features_[std::size_t(q)].v));
        std::vector<cv::Point2f> refined = image;
        std::vector<std::uint8_t> found;
        std::vector<float> error;
        follow_corners(previous_left_, left_grey, before, refined, 15, 1, found, error);
        std::size_t kept = 0;
        for (std::size_t n = 0; n < image.size(); ++n) {
          if (!found[n] || cv::norm(refined[n] - image[n]) > 3.0) continue;  // KLT wandered off the match
          object[kept] = object[n];
          image[kept] = refined[n];
          previous_of[kept] = previous_of[n];
          ++kept;
        }
        object.resize(kept);
        image.resize(kept);
        previous_of.resize(kept);
      }
    }
    step.tracked = int(image.size());
    if (step.tracked >= options_.min_inliers) {
      // OpenCV's RANSAC makes its hypotheses with EPnP; the final fit on the inliers is iterative PnP started from
      // the last step's motion (constant velocity), which keeps it off the mirror solution of a far, nearly
      // planar scene (through the plane, rolled by 180°). Where that fit fails the gates (it can run off to a
      // motion of a metre with a tenth of the inliers behind the camera while turning in place), EPnP's own fit
      // on RANSAC's inliers is tried under the same gates; failing both, the step fails. (SQPnP's global fit in
      // that place gave steps metres off in vo_room: a failure is better reported than guessed.)
      std::optional<Pose> motion = solve_motion(object, image, cv::SOLVEPNP_ITERATIVE, true, step.inliers);
      if (!motion) motion = solve_motion(object, image, cv::SOLVEPNP_EPNP, false, step.inliers);
      if (motion) {
        step.ok = true;
        step.motion = *motion;
      } else {
        step.inliers = 0;
      }
    }
  }
  velocity_ = step.ok ? step.motion : Pose::Identity();
  expected_motion_.reset();
  // This frame's corners with a disparity, max_features of them, are what the next frame is matched against:
  // first the strongest few of each cell of a grid over the image, then the strongest of the rest. The strongest
  // alone all lay on the far walls (compressed texture has the sharpest corners) and none on the floor nearer than
  // 4 m, and far points alone cannot tell a sideways step from a turn (9 cm steps went wrong so in vo_room).
  features_.clear();
  descriptors_ = cv::Mat();
  std::vector<std::size_t> order;
  for (std::size_t n = 0; n < keypoints.size(); ++n)
    if (usable(disparity[n])) order.push_back(n);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return keypoints[a].response > keypoints[b].response; });
  const int columns = options_.feature_grid[0], rows = options_.feature_grid[1];
  const int per_cell = (options_.max_features + columns * rows - 1) / (columns * rows);
  std::vector<int> in_cell(std::size_t(columns * rows), 0);
  std::vector<std::uint8_t> taken(keypoints.size(), 0);
  const auto take = [&](std::size_t n) {
    features_.push_back({keypoints[n].pt.x, keypoints[n].pt.y, double(disparity[n])});
    descriptors_.push_back(descriptors.row(int(n)));
    taken[n] = 1;
  };
  for (const std::size_t n : order) {
    if (int(features_.size()) >= options_.max_features) break;
    const int column = std::clamp(int(keypoints[n].pt.x * columns / head_.camera.width), 0, columns - 1);
    const int row = std::clamp(int(keypoints[n].pt.y * rows / head_.camera.height), 0, rows - 1);
    if (in_cell[std::size_t(row * columns + column)]++ < per_cell) take(n);
  }
  for (const std::size_t n : order) {
    if (int(features_.size()) >= options_.max_features) break;
    if (!taken[n]) take(n);
  }
  previous_left_ = left_grey.clone();
  return step;
}

HeadConfiguration head_from_left_camera(const RobotDescription& robot, const Pose& left_camera,
                                        const HeadConfiguration& like) {
  HeadConfiguration head = like;
  const Eigen::Vector3d centre = (left_camera * Eigen::Translation3d(robot.stereo.baseline / 2, 0, 0)).translation();
  const Eigen::Vector3d axis = left_camera.linear().col(2);
  head.x = centre.x();
  head.y = centre.y();
  head.waist = wrap_angle(std::atan2(axis.y(), axis.x()) - like.pan);
  return head;
}

VisualOdometryRobot::VisualOdometryRobot(Robot& body, VisualOdometryOptions options)
    : body_(body), odometry_(body.description().stereo, options) {
  const RobotState start = body_.state();
  estimate_ = start.left_camera;
  estimated_head_ = start.head;
}

RobotState VisualOdometryRobot::state() const {
  RobotState state = body_.state();
  state.head = estimated_head_;
  state.left_camera = estimate_;
  state.localised = !lost_;
  return state;
}

MotionResult VisualOdometryRobot::execute(const Motion& motion) {
  // The planar motion the robot believes it is asked to make, from its estimated pose ...
  const auto planar = [](const HeadConfiguration& h) {
    return Eigen::Translation2d(h.x, h.y) * Eigen::Rotation2Dd(h.waist);
  };
  const Eigen::Isometry2d relative(planar(estimated_head_).inverse() * planar(motion.head));
  // ... made from where the body really is.
  const HeadConfiguration from = body_.state().head;
  const Eigen::Isometry2d target(planar(from) * relative);
  Motion command = motion;
  command.head = from;
  command.head.x = target.translation().x();
  command.head.y = target.translation().y();
  command.head.waist = wrap_angle(Eigen::Rotation2Dd(target.rotation()).angle());
  command.head.pan = motion.head.pan;
  command.head.tilt = motion.head.tilt;
  command.path.clear();
  if (motion.path.size() > 1) command.path = {{from.x, from.y}, target.translation()};
  // The motion it commands is what the odometry expects to see (a wheel-odometry prior): where to look for each
  // corner, not the estimate.
  odometry_.expect_motion(estimate_.inverse() * left_camera_pose(description(), motion.head));
  return body_.execute(command);
}

StereoFrame VisualOdometryRobot::capture() {
  StereoFrame frame = body_.capture();
  if (frame.left_grey.empty() || frame.right_grey.empty())
    throw std::runtime_error("visual odometry needs the stereo images: the robot's stereo.simulation must be "
                             "rendered_images (or a source with images)");
  last_ = odometry_.track(frame.left_grey, frame.right_grey);
  if (frames_++ > 0) {
    if (last_.ok) estimate_ = estimate_ * last_.motion;
    else lost_ = true;
  }
  estimated_head_ = head_from_left_camera(description(), estimate_, body_.state().head);
  // The base drives on the floor: of the estimated motion only the planar part (x, y, heading) is kept, the height,
  // pitch and roll come from the head's kinematics. Left free, a pitch drift of 2° raised the floor 9 cm at 2.5 m
  // into the obstacle band of the robot's map.
  estimate_ = left_camera_pose(description(), estimated_head_);
  // Re-express what the body saw at the estimated pose: the map is built where the robot believes it was.
  const Pose estimated_T_true = estimate_ * frame.left_pose.inverse();
  for (Eigen::Vector3d& p : frame.points) p = estimated_T_true * p;
  for (Eigen::Vector3d& d : frame.free_directions) d = estimated_T_true.linear() * d;
  if (frame.depth_pose) frame.depth_pose = estimated_T_true * *frame.depth_pose;
  frame.left_pose = estimate_;
  for (const TrackedFeature& f : odometry_.features()) frame.tracked_features.emplace_back(f.u, f.v, f.disparity);
  return frame;
}

}  // namespace vantage::robots
