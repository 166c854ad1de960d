#include "engine/pose_io.h"

#include "engine/error.h"
#include "engine/input_file.h"
#include "engine/json_limits.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <vector>
#include <set>
#include <optional>

namespace vantage {

namespace {

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

const std::vector<std::string> kQuaternionFields = {"x", "y", "z", "qw", "qx", "qy", "qz"};
const std::vector<std::string> kPanTiltFields = {"x", "y", "z", "pan_deg", "tilt_deg"};
const std::vector<std::string> kPanTiltRollFields = {"x", "y", "z", "pan_deg", "tilt_deg", "roll_deg"};

const char* kHeaderChoices =
    "a header naming x,y,z and either qw,qx,qy,qz or pan_deg,tilt_deg[,roll_deg], in any order (other columns are "
    "carried through)";

std::string_view trim(std::string_view text) {
  const auto is_blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!text.empty() && is_blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_blank(text.back())) text.remove_suffix(1);
  return text;
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

std::string join(const std::vector<std::string>& names) {
  std::string joined;
  for (const auto& name : names) joined += (joined.empty() ? "" : ",") + name;
  return joined;
}

// `values` in the order of `fields`, which is one of the three accepted field sets.
Pose pose_from_fields(const std::vector<std::string>& fields, const std::vector<double>& values,
                      const std::string& file, int line, const std::string& field_prefix) {
  const Eigen::Vector3d position(values[0], values[1], values[2]);
  if (fields == kQuaternionFields)
    return pose_from_quaternion(position, values[3], values[4], values[5], values[6], file, line,
                                field_prefix + "qw,qx,qy,qz");
  const double roll_deg = values.size() == 6 ? values[5] : 0.0;
  return pose_from_pan_tilt(position, values[3] * kRadiansPerDegree, values[4] * kRadiansPerDegree,
                            roll_deg * kRadiansPerDegree);
}

std::string read_whole_file(const std::string& path) { return read_input_file(path, "pose file", kMaxTextInputBytes); }

bool ends_with(std::string_view text, std::string_view suffix) {
  if (text.size() < suffix.size()) return false;
  return std::equal(suffix.rbegin(), suffix.rend(), text.rbegin(),
                    [](char a, char b) { return std::tolower((unsigned char)a) == std::tolower((unsigned char)b); });
}

// Calls visit(line number from 1, the line without its surrounding blanks) for every line of `text`.
template <typename Visit>
void for_each_line(std::string_view text, Visit&& visit) {
  int line_number = 0;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t newline = text.find('\n', start);
    if (newline == std::string_view::npos) newline = text.size();
    visit(++line_number, trim(text.substr(start, newline - start)));
    start = newline + 1;
  }
}

// A TUM line's values are separated by blanks or commas.
bool is_tum_separator(char c) { return c == ' ' || c == '\t' || c == ','; }

// The first value of a TUM line without surrounding blanks (its timestamp).
std::string_view first_tum_value(std::string_view line) {
  return line.substr(0, std::size_t(std::find_if(line.begin(), line.end(), is_tum_separator) - line.begin()));
}

int line_of_byte(std::string_view text, std::size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + int(std::count(text.begin(), text.begin() + std::ptrdiff_t(byte), '\n'));
}

}  // namespace

double parse_finite_number(std::string_view text, const std::string& file, int line, const std::string& field) {
  const std::string_view number = trim(text);
  double value = 0.0;
  // from_chars rejects a leading '+'; accept it, as CSV writers produce it.
  std::string_view digits = number;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (number.empty() || error != std::errc() || end != digits.data() + digits.size())
    throw InputError(file, line, field, std::string(number), "a number");
  if (!std::isfinite(value)) throw InputError(file, line, field, std::string(number), "a finite number");
  return value;
}

Pose pose_from_quaternion(const Eigen::Vector3d& position, double qw, double qx, double qy, double qz,
                          const std::string& file, int line, const std::string& field) {
  const Eigen::Quaterniond quaternion(qw, qx, qy, qz);
  const double norm = quaternion.norm();
  const std::string value = "(" + quote_number(qw) + ", " + quote_number(qx) + ", " + quote_number(qy) + ", " +
                            quote_number(qz) + "), norm " + quote_number(norm);
  if (!std::isfinite(norm)) throw InputError(file, line, field, value, "a finite quaternion");
  if (norm == 0.0) throw InputError(file, line, field, value, "a non-zero unit quaternion");
  if (std::abs(norm - 1.0) > kUnitQuaternionTolerance)
    throw InputError(file, line, field, value,
                     "a unit quaternion (norm within " + quote_number(kUnitQuaternionTolerance) + " of 1)");
  Pose pose = Pose::Identity();
  pose.linear() = quaternion.normalized().toRotationMatrix();
  pose.translation() = position;
  return pose;
}

PoseTable parse_pose_csv_table(std::string_view text, const std::string& source) {
  std::vector<std::string> names;
  std::vector<std::string> fields;              // the pose's field set, in the order pose_from_fields takes
  std::vector<std::size_t> field_columns;       // where each of them is in a row
  std::vector<std::size_t> extra_columns;       // the other columns
  int header_line = 0;
  PoseTable table;
  for_each_line(text, [&](int line_number, std::string_view line) {
    // Blank lines carry nothing (a trailing newline, a spacer); they are not rows with zero fields.
    if (line.empty()) return;
    const auto cells = split_commas(line);
    if (header_line == 0) {
      header_line = line_number;
      table.header_line = line_number;
      names.assign(cells.begin(), cells.end());
      for (std::size_t k = 0; k < names.size(); ++k) {
        if (names[k].empty())
          throw InputError(source, line_number, "header", std::string(line), "a name for every column (column " +
                                                                                 std::to_string(k + 1) + " has none)");
        if (std::find(names.begin(), names.begin() + std::ptrdiff_t(k), names[k]) != names.begin() + std::ptrdiff_t(k))
          throw InputError(source, line_number, "header", std::string(line), "each column once ('" + names[k] +
                                                                                 "' is there twice)");
      }
      const auto has = [&](const std::string& name) { return std::find(names.begin(), names.end(), name) != names.end(); };
      const bool quaternion = has("qw") || has("qx") || has("qy") || has("qz");
      const bool pan_tilt = has("pan_deg") || has("tilt_deg") || has("roll_deg");
      if (quaternion && pan_tilt)
        throw InputError(source, line_number, "header", std::string(line),
                         std::string(kHeaderChoices) + ", not both orientations");
      fields = quaternion ? kQuaternionFields : has("roll_deg") ? kPanTiltRollFields : kPanTiltFields;
      for (const std::string& field : fields) {
        if (!has(field)) throw InputError(source, line_number, "header", std::string(line), kHeaderChoices);
        field_columns.push_back(std::size_t(std::find(names.begin(), names.end(), field) - names.begin()));
      }
      for (std::size_t k = 0; k < names.size(); ++k)
        if (std::find(fields.begin(), fields.end(), names[k]) == fields.end()) {
          extra_columns.push_back(k);
          table.extra_columns.push_back(names[k]);
        }
      return;
    }
    if (cells.size() != names.size())
      throw InputError(source, line_number, "row", std::string(line),
                       std::to_string(names.size()) + " comma-separated values (" + join(names) + "), found " +
                           std::to_string(cells.size()));
    std::vector<double> values;
    for (std::size_t k = 0; k < fields.size(); ++k)
      values.push_back(parse_finite_number(cells[field_columns[k]], source, line_number, fields[k]));
    table.poses.push_back(pose_from_fields(fields, values, source, line_number, ""));
    std::vector<std::string> extra;
    for (const std::size_t k : extra_columns) extra.emplace_back(cells[k]);
    table.extra_values.push_back(std::move(extra));
  });
  if (header_line == 0) throw InputError(source, 0, "header", "", std::string(kHeaderChoices) + " (the file is empty)");
  if (table.poses.empty()) throw InputError(source, header_line, "rows", "none", "at least one pose after the header");
  return table;
}

std::vector<Pose> parse_pose_csv(std::string_view text, const std::string& source) {
  return parse_pose_csv_table(text, source).poses;
}

std::vector<Pose> parse_pose_json(std::string_view text, const std::string& source) {
  const JsonNesting nesting = json_nesting(text);
  if (nesting.first_too_deep != std::string_view::npos)
    throw InputError(source, line_of_byte(text, nesting.first_too_deep), "document",
                     "nested " + std::to_string(nesting.depth) + " deep",
                     "JSON nested at most " + std::to_string(kMaxJsonNesting) + " deep (an array of pose objects)");
  nlohmann::json document;
  // One rule for repeated keys in every file (the YAML readers refuse them too): nlohmann keeps the last copy.
  std::vector<std::set<std::string>> keys_of_open_objects;
  std::optional<std::string> repeated_key;
  const auto watch_keys = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    if (event == nlohmann::json::parse_event_t::object_start) keys_of_open_objects.emplace_back();
    if (event == nlohmann::json::parse_event_t::object_end && !keys_of_open_objects.empty()) keys_of_open_objects.pop_back();
    if (event == nlohmann::json::parse_event_t::key && !keys_of_open_objects.empty() &&
        !keys_of_open_objects.back().insert(parsed.get<std::string>()).second && !repeated_key)
      repeated_key = parsed.get<std::string>();
    return true;
  };
  try {
    document = nlohmann::json::parse(text.begin(), text.end(), watch_keys);
  } catch (const nlohmann::json::parse_error& error) {
    if (trim(text).empty()) throw InputError(source, 0, "document", "", "a JSON array of poses (the file is empty)");
    throw InputError(source, line_of_byte(text, error.byte == 0 ? 0 : error.byte - 1), "document", error.what(),
                     "well-formed JSON");
  } catch (const nlohmann::json::exception& error) {
    // Numbers beyond double's range (1e999) end up here rather than as inf.
    throw InputError(source, 0, "document", error.what(), "JSON numbers within double range");
  }
  if (repeated_key) throw InputError(source, 0, "key", *repeated_key, "each key at most once in an object");
  if (!document.is_array())
    throw InputError(source, 0, "document", std::string(document.type_name()), "a JSON array of pose objects");
  if (document.empty()) throw InputError(source, 0, "document", "[]", "at least one pose");
  // nlohmann::json does not keep source positions, so errors point at the element by index (line 0).
  std::vector<Pose> poses;
  for (std::size_t index = 0; index < document.size(); ++index) {
    const auto& element = document[index];
    const std::string where = "[" + std::to_string(index) + "]";
    if (!element.is_object())
      throw InputError(source, 0, where, element.dump(), "an object with keys x,y,z and qw,qx,qy,qz or pan_deg,tilt_deg");
    std::vector<std::string> keys;
    for (const auto& item : element.items()) keys.push_back(item.key());
    const std::vector<std::string>* fields = nullptr;
    for (const auto* candidate : {&kQuaternionFields, &kPanTiltFields, &kPanTiltRollFields}) {
      auto sorted_candidate = *candidate;
      std::sort(sorted_candidate.begin(), sorted_candidate.end());
      if (keys == sorted_candidate) fields = candidate;  // items() iterates keys in sorted order
    }
    if (fields == nullptr)
      throw InputError(source, 0, where, join(keys),
                       "exactly the keys {x,y,z,qw,qx,qy,qz}, {x,y,z,pan_deg,tilt_deg} or "
                       "{x,y,z,pan_deg,tilt_deg,roll_deg}");
    std::vector<double> values;
    for (const auto& name : *fields) {
      const auto& value = element.at(name);
      if (!value.is_number()) throw InputError(source, 0, where + "." + name, value.dump(), "a number");
      const double number = value.get<double>();
      if (!std::isfinite(number)) throw InputError(source, 0, where + "." + name, value.dump(), "a finite number");
      values.push_back(number);
    }
    poses.push_back(pose_from_fields(*fields, values, source, 0, where + "."));
  }
  return poses;
}

PoseText read_pose_text(const std::string& path) {
  if (path != "-") {
    PoseFormat format = PoseFormat::csv;
    if (ends_with(path, ".json")) format = PoseFormat::json;
    else if (ends_with(path, ".txt") || ends_with(path, ".tum")) format = PoseFormat::tum;
    else if (!ends_with(path, ".csv"))
      throw InputError(path, 0, "extension", path,
                       "a pose file ending in .csv, .json, or .txt or .tum (a TUM trajectory); - for standard input");
    return {path, read_whole_file(path), format};
  }
  // Standard input, to its end (bounded like a file); the format is told by the text.
  PoseText input{"stdin", "", PoseFormat::csv};
  char buffer[1 << 16];
  for (std::size_t got; (got = std::fread(buffer, 1, sizeof buffer, stdin)) > 0;) {
    input.text.append(buffer, got);
    if (input.text.size() > kMaxTextInputBytes)
      throw InputError("stdin", 0, "size", "more than " + std::to_string(kMaxTextInputBytes) + " bytes",
                       "pose text of at most " + std::to_string(kMaxTextInputBytes) + " bytes");
  }
  if (std::ferror(stdin)) throw InputError("stdin", 0, "input", "a read error", "standard input that can be read");
  // JSON opens with '['; a TUM trajectory's first line that is not a comment opens with its timestamp; a CSV
  // file with its header.
  const std::size_t first = input.text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && input.text[first] == '[') {
    input.format = PoseFormat::json;
    return input;
  }
  bool decided = false;
  for_each_line(input.text, [&](int, std::string_view line) {
    if (decided || line.empty() || line.front() == '#') return;
    decided = true;
    const std::string_view cell = first_tum_value(line);
    double number = 0;
    const auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), number);
    if (error == std::errc() && end == cell.data() + cell.size()) input.format = PoseFormat::tum;
  });
  return input;
}

PoseTable parse_pose_table(const PoseText& input) {
  switch (input.format) {
    case PoseFormat::csv: return parse_pose_csv_table(input.text, input.source);
    case PoseFormat::json: return {parse_pose_json(input.text, input.source), {}, {}};
    case PoseFormat::tum: break;
  }
  // The timestamps are carried through as a column, as written (first token of the pose's line).
  std::vector<std::string_view> lines;
  for_each_line(input.text, [&](int, std::string_view line) { lines.push_back(line); });
  PoseTable table;
  table.extra_columns = {"timestamp"};
  for (const StampedPose& stamped : parse_tum_trajectory(input.text, input.source)) {
    table.poses.push_back(stamped.pose);
    table.extra_values.push_back({std::string(first_tum_value(lines[std::size_t(stamped.line - 1)]))});
  }
  return table;
}

std::vector<Pose> load_poses(const std::string& path) { return parse_pose_table(read_pose_text(path)).poses; }

Pose parse_pose(std::string_view text, const std::string& source) {
  const auto cells = split_commas(text);
  const std::vector<std::string>* fields = cells.size() == 7   ? &kQuaternionFields
                                           : cells.size() == 5 ? &kPanTiltFields
                                           : cells.size() == 6 ? &kPanTiltRollFields
                                                               : nullptr;
  if (fields == nullptr)
    throw InputError(source, 0, "pose", std::string(text),
                     "7 numbers x,y,z,qw,qx,qy,qz or 5-6 numbers x,y,z,pan_deg,tilt_deg[,roll_deg]");
  std::vector<double> values;
  for (std::size_t k = 0; k < cells.size(); ++k) values.push_back(parse_finite_number(cells[k], source, 0, (*fields)[k]));
  return pose_from_fields(*fields, values, source, 0, "");
}

std::vector<StampedPose> parse_tum_trajectory(std::string_view text, const std::string& source) {
  static const char* const kFields[] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  std::vector<StampedPose> trajectory;
  for_each_line(text, [&](int line_number, std::string_view line) {
    if (line.empty() || line.front() == '#') return;
    std::vector<std::string_view> cells;
    for (std::size_t k = 0; k < line.size();) {
      while (k < line.size() && is_tum_separator(line[k])) ++k;
      const std::size_t begin = k;
      while (k < line.size() && !is_tum_separator(line[k])) ++k;
      if (k > begin) cells.push_back(line.substr(begin, k - begin));
    }
    if (cells.size() != 8)
      throw InputError(source, line_number, "row", std::string(line),
                       "8 values (timestamp tx ty tz qx qy qz qw), found " + std::to_string(cells.size()));
    double values[8];
    for (int k = 0; k < 8; ++k) values[k] = parse_finite_number(cells[std::size_t(k)], source, line_number, kFields[k]);
    if (!trajectory.empty() && !(values[0] > trajectory.back().stamp))
      throw InputError(source, line_number, "timestamp", std::string(cells[0]),
                       "a timestamp above the previous line's " + quote_number(trajectory.back().stamp));
    trajectory.push_back({values[0], pose_from_quaternion({values[1], values[2], values[3]}, values[7], values[4],
                                                          values[5], values[6], source, line_number, "qw,qx,qy,qz"),
                          line_number});
  });
  if (trajectory.empty())
    throw InputError(source, 0, "rows", "none", "at least one line `timestamp tx ty tz qx qy qz qw`");
  return trajectory;
}

std::vector<StampedPose> load_tum_trajectory(const std::string& path) {
  return parse_tum_trajectory(read_whole_file(path), path);
}

std::string format_tum_line(const StampedPose& stamped) {
  const Eigen::Quaterniond q(stamped.pose.linear());
  const Eigen::Vector3d& t = stamped.pose.translation();
  char line[256];
  std::snprintf(line, sizeof line, "%.6f %.17g %.17g %.17g %.17g %.17g %.17g %.17g", stamped.stamp, t.x(), t.y(),
                t.z(), q.x(), q.y(), q.z(), q.w());
  return line;
}

std::optional<Pose> pose_at(const std::vector<StampedPose>& trajectory, double stamp, double tolerance) {
  const auto after = std::lower_bound(trajectory.begin(), trajectory.end(), stamp,
                                      [](const StampedPose& p, double t) { return p.stamp < t; });
  const StampedPose* nearest = nullptr;
  if (after != trajectory.end()) nearest = &*after;
  if (after != trajectory.begin() && (!nearest || stamp - std::prev(after)->stamp < nearest->stamp - stamp))
    nearest = &*std::prev(after);
  if (!nearest || !(std::abs(nearest->stamp - stamp) <= tolerance)) return std::nullopt;
  return nearest->pose;
}

}  // namespace vantage
