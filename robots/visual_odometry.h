// Stereo visual odometry on image pairs, and a robot that localises itself with it.
//
// StereoVisualOdometry follows corners of the left image from frame to frame and estimates the camera's motion
// from them. Each frame it detects ORB corners, block-matches each one's disparity along its row
// (robots/stereo_matching.h: sparse_disparity) and keeps up to max_features of those with a disparity, spread over
// the image. In the next frame each kept corner is found again: with an expected motion (expect_motion: the
// robot's commands, as wheel odometry would give) by KLT started where that motion puts its 3-D point; without one
// by its ORB descriptor across the image (Lowe's ratio test), refined by KLT. OpenCV's solvePnPRansac and a
// Levenberg–Marquardt refinement on the inliers then give the motion, kept only when it leaves the inliers in front
// of the camera and is not a jump (the iterative fit from the last motion first, EPnP's fit where that one fails
// those gates). When the images give too few inliers (a textureless wall fills the view) the
// step fails: drift and failure come from this estimator, never from a model of it. The expected motion only says
// where to look; the estimate starts from the last estimated motion.
//
// VisualOdometryRobot wraps the robot that really moves (the simulated one over the ground truth, or a real one
// behind its driver) and reports the pose its visual odometry estimates: planners and the map see that pose only;
// the body's own account stays available to a simulation's scorer through body_state().
#pragma once

#include "robots/robot.h"

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <optional>
#include <vector>

namespace vantage::robots {

struct VisualOdometryOptions {
  // ORB corners detected per frame, and of those with a disparity max_features kept: many of the strongest
  // corners lie on the edges of walls against the background (no disparity), and a detector budget of 500 left
  // 74 usable corners where a 3° turn in vo_room had 336. The kept ones are taken in order of strength, up to
  // ⌈max_features / cells⌉ from each cell of feature_grid, until max_features; what is left of the budget then
  // goes to the strongest of the rest.
  int detected_corners = 1500;
  int max_features = 500;
  int feature_grid[2] = {8, 6};  // columns, rows
  int detector_border_px = 31;  // ORB finds no corner this near the image's edge (its edge threshold, its default)
  double match_ratio = 0.8;        // a match is kept when its distance is below this share of the second best
  // With an expected motion (expect_motion), each corner is followed by KLT from where the motion puts it and
  // kept within this radius of there (generous for a prior off by a few centimetres or a degree: 1° is 9 px at
  // f = 533) and below this mean absolute grey difference over KLT's window (the texture's spread is ~38 levels).
  double search_radius_px = 40;
  double max_track_error = 20;

  // m: corners deeper than this or than the head's stereo.max_depth are not lifted to 3-D (too little parallax)
  double max_depth = 12;
  // The tighter of the two values tried in vo_room's tuning runs (1.5 px gave the same largest step errors there,
  // ~9 cm, until the kept corners were spread over the image; 1.0 px is what the reported runs used).
  double ransac_reprojection_px = 1.0;
  int ransac_iterations = 200;
  int min_inliers = 15;  // fewer: the step fails (the robot has lost its localisation)
  // A motion longer than this between two frames fails too: a fit that jumps metres (as PnP on a few far, nearly
  // coplanar corners did in vo_room, 8.9 m for a 6 cm step) is a failure to report, not a pose to follow.
  double max_step_translation = 0.5;  // m
};

// A corner the odometry tracks in the latest left image, with its disparity there (px).
struct TrackedFeature {
  double u = 0, v = 0, disparity = 0;
};

struct OdometryStep {
  bool ok = false;            // the motion was estimated (false on the first frame and on failure)
  Pose motion = Pose::Identity();  // previous left camera → current one (previous_T_current), when ok
  int tracked = 0;            // corners of the previous frame matched in this one
  int inliers = 0;            // of those, PnP inliers
};

// The block size (px) of the odometry's sparse matching (sparse_disparity): the head's own, at least 5, or 9 where
// the head names none.
int odometry_matching_block(const StereoHead& head);

// The disparities StereoVisualOdometry measures at a corner (px): what sparse_disparity finds (never the first or
// last disparity of its search, and only with the matching window inside the right image) and usable() lifts to a
// 3-D point. A corner predicted outside them is one the odometry will drop (planners/mpc_exploration).
struct MeasurableDisparities {
  double min = 0, max = 0;
  double right_margin = 0;  // the corner's right-image column u − d is at least this (to within ½ px)
};
MeasurableDisparities measurable_disparities(const StereoHead& head, const VisualOdometryOptions& options = {});

class StereoVisualOdometry {
 public:
  StereoVisualOdometry(const StereoHead& head, VisualOdometryOptions options = {});
  // One frame: the rectified pair. Each corner's disparity is matched along its row (sparse_disparity).
  OdometryStep track(const cv::Mat& left_grey, const cv::Mat& right_grey);
  // The motion (previous_T_current) the next frame is expected to show, e.g. from the commands or the wheels:
  // track() then matches each corner near where that motion puts it, not across the whole image. The estimate
  // still comes from the images alone (PnP starts from the last estimated motion). Applies to the next frame only.
  void expect_motion(const Pose& previous_T_current) { expected_motion_ = previous_T_current; }
  // The corners with a valid disparity in the latest frame: what the next step will match.
  const std::vector<TrackedFeature>& features() const { return features_; }

 private:
  bool usable(float disparity) const;  // lifts to a 3-D point with enough parallax
  // previous_T_current by RANSAC PnP (`method` fits the inliers, from the last motion when from_velocity), refined
  // by Levenberg–Marquardt; nothing without enough inliers or with more than a tenth of them behind the camera.
  std::optional<Pose> solve_motion(const std::vector<cv::Point3f>& object, const std::vector<cv::Point2f>& image,
                                   int method, bool from_velocity, int& inlier_count) const;

  StereoHead head_;
  VisualOdometryOptions options_;
  cv::Ptr<cv::ORB> orb_;
  cv::Mat previous_left_;
  std::vector<TrackedFeature> features_;
  cv::Mat descriptors_;  // one row per feature
  Pose velocity_ = Pose::Identity();  // the last step's motion: where PnP starts the next one
  std::optional<Pose> expected_motion_;
};

// The planar pose (x, y, heading) of a head whose left camera is at `left_camera` (pan and tilt as in `like`).
HeadConfiguration head_from_left_camera(const RobotDescription& robot, const Pose& left_camera,
                                        const HeadConfiguration& like);

class VisualOdometryRobot : public Robot {
 public:
  // `body` must outlive this; the odometry starts from the body's pose at construction (a known start).
  VisualOdometryRobot(Robot& body, VisualOdometryOptions options = {});

  const RobotDescription& description() const override { return body_.description(); }
  RobotState state() const override;  // the estimated pose
  // The motion, given in the estimated frame, is made relative to where the robot believes it is and applied from
  // where the body really is (a velocity command executes from the true pose).
  MotionResult execute(const Motion& motion) override;
  // The body's frame, tracked by the odometry and re-expressed at the estimated pose (points, free rays, pose),
  // with the tracked features. Throws std::runtime_error when the body's frames carry no images.
  StereoFrame capture() override;

  RobotState body_state() const { return body_.state(); }  // the simulation's truth, for scoring only
  const OdometryStep& last_step() const { return last_; }
  bool lost() const { return lost_; }  // a step failed: the estimate no longer follows the body

 private:
  Robot& body_;
  StereoVisualOdometry odometry_;
  Pose estimate_;  // the left camera, as estimated
  HeadConfiguration estimated_head_;
  OdometryStep last_;
  bool lost_ = false;
  int frames_ = 0;
};

}  // namespace vantage::robots
