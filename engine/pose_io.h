// Pose files and poses given on the command line.
//
// CSV: a header naming the columns of one of
//   x,y,z,qw,qx,qy,qz                 (world_T_camera rotation as a unit quaternion)
//   x,y,z,pan_deg,tilt_deg            (see pose_from_pan_tilt; angles in degrees)
//   x,y,z,pan_deg,tilt_deg,roll_deg
// in any order, with any other columns beside them (carried through as text: PoseTable), then one pose per row.
// JSON: an array of objects, each with exactly one of those key sets. TUM trajectories: see load_tum_trajectory.
// Positions are metres in the world frame. Every value must be a finite number; a quaternion must be unit
// length within kUnitQuaternionTolerance (it is normalised only within that tolerance, never rescued).
#pragma once

#include "engine/camera.h"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vantage {

// The poses of a pose file (see read_pose_text for the formats). Throws InputError (file, line, field, value,
// expected) for a missing or empty file, a header without a pose's columns or key set, a row with the wrong number
// of fields, a value that is not a finite number, and a zero or non-unit quaternion.
std::vector<Pose> load_poses(const std::string& path);

// A pose file's poses with the columns it holds beyond them (a CSV file's other columns, e.g. id; a TUM
// trajectory's timestamp), for outputs that carry them through row by row.
struct PoseTable {
  std::vector<Pose> poses;
  std::vector<std::string> extra_columns;              // names, in file order
  std::vector<std::vector<std::string>> extra_values;  // per pose, one text per extra column
  int header_line = 0;                                 // a CSV file's header line (0: none)
};
enum class PoseFormat { csv, json, tum };
struct PoseText {
  std::string source;  // the path, or "stdin"
  std::string text;
  PoseFormat format = PoseFormat::csv;
};
// The text of a pose file and its format: by extension (.csv, .json, .txt or .tum for a TUM trajectory), or for
// `-` the whole of standard input, told by its text (JSON opens with '[', a TUM trajectory's first line that is
// not a comment with a number, CSV with its header). Throws InputError for an unknown extension, a file that
// cannot be read and input over kMaxTextInputBytes.
PoseText read_pose_text(const std::string& path);
PoseTable parse_pose_table(const PoseText& input);
PoseTable parse_pose_csv_table(std::string_view text, const std::string& source);

// Same rules, for text already in memory; `source` names it in errors.
std::vector<Pose> parse_pose_csv(std::string_view text, const std::string& source);
std::vector<Pose> parse_pose_json(std::string_view text, const std::string& source);

// One pose: "x,y,z,qw,qx,qy,qz" (7 numbers) or "x,y,z,pan_deg,tilt_deg[,roll_deg]" (5 or 6 numbers).
// `source` names it in errors (e.g. "--pose").
Pose parse_pose(std::string_view text, const std::string& source = "--pose");

// The whole of `text` (surrounding blanks allowed) as a finite double, or InputError(file, line, field, text).
double parse_finite_number(std::string_view text, const std::string& file, int line, const std::string& field);

// A pose from a position and a quaternion (w, x, y, z); throws InputError naming `field` for a zero, non-finite
// or non-unit quaternion.
Pose pose_from_quaternion(const Eigen::Vector3d& position, double qw, double qx, double qy, double qz,
                          const std::string& file, int line, const std::string& field);

// A TUM trajectory (the TUM RGB-D benchmark's format): one pose per line, `timestamp tx ty tz qx qy qz qw`
// separated by blanks, `#` comment lines allowed, timestamps in seconds and strictly increasing. Each pose is
// world_T_camera in Vantage's camera frame (OpenCV's: x right, y down, z forward), so the identity pose looks along
// world +z with image x along world +x.
struct StampedPose {
  double stamp = 0;  // s
  Pose pose = Pose::Identity();
  int line = 0;  // the line of the file it was read from, for errors about it later (0: a pose made in code)
};
// Throws InputError (file, line, field, value, expected) for a missing or empty file, a line without 8 numbers,
// a non-finite value, a non-unit quaternion, and a timestamp not above the previous one.
std::vector<StampedPose> load_tum_trajectory(const std::string& path);
std::vector<StampedPose> parse_tum_trajectory(std::string_view text, const std::string& source);
// One line of a TUM file (no newline): the pose with enough digits to read the same doubles back, the stamp to the
// microsecond.
std::string format_tum_line(const StampedPose& stamped);
// The trajectory's pose nearest to `stamp`, when one lies within `tolerance` seconds.
std::optional<Pose> pose_at(const std::vector<StampedPose>& trajectory, double stamp, double tolerance);

}  // namespace vantage
