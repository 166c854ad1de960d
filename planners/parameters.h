// Planner parameters declared once (as OMPL's ParamSet and Ceres' option checks do): each parameter has a name,
// a unit, the values it allows, a help line, and a binding to the field of the planner's parameter struct that
// holds it. The one declaration then serves every way a value arrives or leaves:
//   - parameter files (YAML; nested mappings give dotted names: `objective: {p: 16}` is `objective.p`),
//   - text as a user types it (the command line's flags are made from the declaration),
//   - values set in code by a library caller (check()),
//   - the help listing (unit, rule, default) and the run record (to_json(), run.json).
// Every rejected value is one InputError naming where it came from (file:line or the flag), the parameter, the
// value as written and the rule.
//
// Angles are held in radians and given in degrees under a name ending in _deg (the project's convention).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace YAML {
class Node;
}

namespace vantage {
class InputError;
}

namespace vantage::planners {

// The allowed interval of a real-valued parameter; either end may be open or infinite.
struct Range {
  double min = -std::numeric_limits<double>::infinity(), max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;
  static Range any() { return {}; }
  static Range at_least(double v) { return {v, std::numeric_limits<double>::infinity(), false, false}; }
  static Range above(double v) { return {v, std::numeric_limits<double>::infinity(), true, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range half_open(double lo, double hi) { return {lo, hi, false, true}; }  // [lo, hi)
  static Range left_open(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
  bool contains(double v) const;
  std::string describe(const std::string& unit) const;  // "a number >= 0 (m)", "a number in [0, 1]"
};

enum class Parity { any, odd, even };

class ParameterSet {
 public:
  struct Parameter {
    std::string name;  // the file key path ("objective.p")
    std::string unit;  // "m", "deg", "px", "1/m", ... or "" for a plain number
    std::string help;
    std::string rule;        // the values allowed, in words
    bool is_flag = false;    // a bool: the CLI gives it as a flag
    std::function<void(const YAML::Node&, const std::string& source, int line)> set;  // throws InputError
    std::function<std::string()> text;                                             // current value as written
    std::function<bool()> holds;  // the bound value obeys the rule (for values set in code)
    std::function<nlohmann::json()> json;
    std::string source;  // where the current value came from ("" = the default or code)
    int line = 0;
  };

  // `owner` names values that come from no file or flag (set in code): it is the "file" of their errors.
  explicit ParameterSet(std::string owner = "parameters");
  ParameterSet(ParameterSet&&) noexcept;
  ParameterSet& operator=(ParameterSet&&) noexcept;
  ~ParameterSet();

  ParameterSet& number(const std::string& name, double& value, Range range, const std::string& unit, const std::string& help);
  // An angle held in radians and written in degrees; `name` ends in _deg and `range_deg` is in degrees.
  ParameterSet& angle(const std::string& name, double& radians, Range range_deg, const std::string& help);
  ParameterSet& integer(const std::string& name, int& value, long long min, long long max, const std::string& unit,
                        const std::string& help, Parity parity = Parity::any);
  ParameterSet& count(const std::string& name, std::size_t& value, std::size_t min, std::size_t max,
                      const std::string& unit, const std::string& help);
  ParameterSet& seed(const std::string& name, std::uint64_t& value, const std::string& help);
  ParameterSet& flag(const std::string& name, bool& value, const std::string& help);
  ParameterSet& point(const std::string& name, Eigen::Vector3d& value, const std::string& unit, const std::string& help);
  ParameterSet& points(const std::string& name, std::vector<Eigen::Vector3d>& values, const std::string& unit,
                       const std::string& help);
  // A non-empty list of angles held in radians, written in degrees (`name` ends in _deg).
  ParameterSet& angles(const std::string& name, std::vector<double>& radians, const std::string& help);
  // One of a fixed set of names, stored as the enum value each stands for.
  template <typename E>
  ParameterSet& choice(const std::string& name, E& value, const std::vector<std::pair<std::string, E>>& choices,
                       const std::string& help) {
    std::vector<std::string> names;
    for (const auto& [n, e] : choices) names.push_back(n);
    return choice_by_index(
        name, names,
        [&value, choices] {
          for (std::size_t i = 0; i < choices.size(); ++i)
            if (choices[i].second == value) return i;
          return choices.size();
        },
        [&value, choices](std::size_t i) { value = choices[i].second; }, help);
  }
  // A rule between parameters, checked after every change: `violation` returns what is wrong ("" when the rule
  // holds); the error names `parameter`, its value and that text.
  ParameterSet& rule(const std::string& parameter, std::function<std::string()> violation);

  // Sets one parameter from text as a user writes it (a YAML scalar or flow sequence: "0.5", "true", "[1, 2, 3]").
  void set_text(const std::string& name, const std::string& text, const std::string& source);
  // Reads a parameter file: every key must be declared (nested mappings for dotted names); keys left out keep
  // their values. Throws InputError naming file:line, the parameter, the value and the rule.
  void read_file(const std::string& path);
  // Every bound value against its rule and every rule between parameters (library callers that set fields in code).
  void check() const;
  // An error the planner raised about a parameter (file "" or the owner, field = its name), restated with where
  // that parameter's value came from. Other errors are returned unchanged.
  InputError attribute(const InputError& error) const;

  const std::vector<Parameter>& parameters() const;
  const Parameter* find(const std::string& name) const;
  nlohmann::json to_json() const;  // {name: value} for every parameter

 private:
  ParameterSet& choice_by_index(const std::string& name, const std::vector<std::string>& names,
                                std::function<std::size_t()> get, std::function<void(std::size_t)> set,
                                const std::string& help);
  ParameterSet& add(Parameter parameter);
  void check_rules() const;
  struct Data;
  std::unique_ptr<Data> data_;
};

}  // namespace vantage::planners
