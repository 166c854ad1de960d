#include "planners/parameters.h"

#include "engine/error.h"
#include "engine/yaml_fields.h"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace vantage::planners {

namespace {

constexpr double kDeg = std::numbers::pi / 180;

std::string shortest(double v) { return quote_number(v); }

// A number as yaml-cpp reads it, finite only (".inf" and ".nan" are YAML numbers, never parameter values).
bool decode_number(const YAML::Node& node, double& value) {
  return node.IsScalar() && YAML::convert<double>::decode(node, value) && std::isfinite(value);
}

// An integer written as one: "3", "-2"; not "3.0" or "1e3" (yaml-cpp's integer decode is exact about that).
bool decode_integer(const YAML::Node& node, long long& value) {
  return node.IsScalar() && YAML::convert<long long>::decode(node, value);
}

std::string integer_rule(long long min, long long max, Parity parity, const std::string& unit) {
  std::string rule = parity == Parity::odd ? "an odd integer" : parity == Parity::even ? "an even integer" : "an integer";
  if (max == std::numeric_limits<long long>::max())
    rule += " >= " + std::to_string(min);
  else
    rule += " in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!unit.empty()) rule += " (" + unit + ")";
  return rule;
}

bool integer_ok(long long v, long long min, long long max, Parity parity) {
  if (v < min || v > max) return false;
  if (parity == Parity::odd) return v % 2 != 0;
  if (parity == Parity::even) return v % 2 == 0;
  return true;
}

std::string vector_text(const Eigen::Vector3d& v) {
  return "[" + shortest(v.x()) + ", " + shortest(v.y()) + ", " + shortest(v.z()) + "]";
}

ParameterSet::Parameter described(const std::string& name, const std::string& unit, const std::string& help,
                                  const std::string& rule) {
  ParameterSet::Parameter p;
  p.name = name;
  p.unit = unit;
  p.help = help;
  p.rule = rule;
  return p;
}

}  // namespace

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (min_open ? !(v > min) : !(v >= min)) return false;
  if (max_open ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string Range::describe(const std::string& unit) const {
  std::string text;
  const bool low = std::isfinite(min), high = std::isfinite(max);
  if (low && high)
    text = "a number in " + std::string(min_open ? "(" : "[") + shortest(min) + ", " + shortest(max) + (max_open ? ")" : "]");
  else if (low)
    text = "a number " + std::string(min_open ? "> " : ">= ") + shortest(min);
  else if (high)
    text = "a number " + std::string(max_open ? "< " : "<= ") + shortest(max);
  else
    text = "a finite number";
  if (!unit.empty()) text += " (" + unit + ")";
  return text;
}

struct ParameterSet::Data {
  std::string owner;
  std::vector<Parameter> parameters;
  std::vector<std::pair<std::string, std::function<std::string()>>> rules;
};

ParameterSet::ParameterSet(std::string owner) : data_(std::make_unique<Data>()) { data_->owner = std::move(owner); }
ParameterSet::ParameterSet(ParameterSet&&) noexcept = default;
ParameterSet& ParameterSet::operator=(ParameterSet&&) noexcept = default;
ParameterSet::~ParameterSet() = default;

const std::vector<ParameterSet::Parameter>& ParameterSet::parameters() const { return data_->parameters; }

const ParameterSet::Parameter* ParameterSet::find(const std::string& name) const {
  for (const Parameter& p : data_->parameters)
    if (p.name == name) return &p;
  return nullptr;
}

ParameterSet& ParameterSet::add(Parameter parameter) {
  if (find(parameter.name)) throw std::logic_error("ParameterSet: '" + parameter.name + "' declared twice");
  data_->parameters.push_back(std::move(parameter));
  return *this;
}

ParameterSet& ParameterSet::number(const std::string& name, double& value, Range range, const std::string& unit,
                                   const std::string& help) {
  Parameter p = described(name, unit, help, range.describe(unit));
  p.set = [&value, range, name, rule = p.rule](const YAML::Node& node, const std::string& source, int line) {
    double v = 0;
    if (!decode_number(node, v) || !range.contains(v)) throw InputError(source, line, name, yaml_text(node), rule);
    value = v;
  };
  p.text = [&value] { return shortest(value); };
  p.holds = [&value, range] { return range.contains(value); };
  p.json = [&value] { return nlohmann::json(value); };
  return add(std::move(p));
}

ParameterSet& ParameterSet::angle(const std::string& name, double& radians, Range range_deg, const std::string& help) {
  Parameter p = described(name, "deg", help, range_deg.describe("deg"));
  p.set = [&radians, range_deg, name, rule = p.rule](const YAML::Node& node, const std::string& source, int line) {
    double v = 0;
    if (!decode_number(node, v) || !range_deg.contains(v)) throw InputError(source, line, name, yaml_text(node), rule);
    radians = v * kDeg;
  };
  p.text = [&radians] { return shortest(radians / kDeg); };
  // Values set in code are radians: the check converts them, with a little slack for the round trip.
  p.holds = [&radians, range_deg] {
    Range slack = range_deg;
    slack.min -= 1e-9;
    slack.max += 1e-9;
    return slack.contains(radians / kDeg);
  };
  p.json = [&radians] { return nlohmann::json(radians / kDeg); };
  return add(std::move(p));
}

ParameterSet& ParameterSet::integer(const std::string& name, int& value, long long min, long long max,
                                    const std::string& unit, const std::string& help, Parity parity) {
  max = std::min<long long>(max, std::numeric_limits<int>::max());
  Parameter p = described(name, unit, help, integer_rule(min, max, parity, unit));
  p.set = [&value, min, max, parity, name, rule = p.rule](const YAML::Node& node, const std::string& source, int line) {
    long long v = 0;
    if (!decode_integer(node, v) || !integer_ok(v, min, max, parity))
      throw InputError(source, line, name, yaml_text(node), rule);
    value = int(v);
  };
  p.text = [&value] { return std::to_string(value); };
  p.holds = [&value, min, max, parity] { return integer_ok(value, min, max, parity); };
  p.json = [&value] { return nlohmann::json(value); };
  return add(std::move(p));
}

ParameterSet& ParameterSet::count(const std::string& name, std::size_t& value, std::size_t min, std::size_t max,
                                  const std::string& unit, const std::string& help) {
  const long long hi = (long long)std::min<std::size_t>(max, std::size_t(std::numeric_limits<long long>::max()));
  Parameter p = described(name, unit, help, integer_rule((long long)min, hi, Parity::any, unit));
  p.set = [&value, min, hi, name, rule = p.rule](const YAML::Node& node, const std::string& source, int line) {
    long long v = 0;
    if (!decode_integer(node, v) || v < (long long)min || v > hi) throw InputError(source, line, name, yaml_text(node), rule);
    value = std::size_t(v);
  };
  p.text = [&value] { return std::to_string(value); };
  p.holds = [&value, min, max] { return value >= min && value <= max; };
  p.json = [&value] { return nlohmann::json(value); };
  return add(std::move(p));
}

ParameterSet& ParameterSet::seed(const std::string& name, std::uint64_t& value, const std::string& help) {
  Parameter p = described(name, "", help, "an integer in [0, 18446744073709551615]");
  p.set = [&value, name, rule = p.rule](const YAML::Node& node, const std::string& source, int line) {
    // Digits only: a leading '-' or '+' would otherwise wrap around or pass unnoticed.
    const std::string text = node.IsScalar() ? node.Scalar() : "";
    std::uint64_t v = 0;
    if (text.empty() || !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
        !YAML::convert<std::uint64_t>::decode(node, v))
      throw InputError(source, line, name, yaml_text(node), rule);
    value = v;
  };
  p.text = [&value] { return std::to_string(value); };
  p.holds = [] { return true; };
  p.json = [&value] { return nlohmann::json(value); };
  return add(std::move(p));
}

ParameterSet& ParameterSet::flag(const std::string& name, bool& value, const std::string& help) {
  Parameter p = described(name, "", help, "true or false");
  p.is_flag = true;
  p.set = [&value, name, rule = p.rule](const YAML::Node& node, const std::string& source, int line) {
    bool v = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, v)) throw InputError(source, line, name, yaml_text(node), rule);
    value = v;
  };
  p.text = [&value] { return std::string(value ? "true" : "false"); };
  p.holds = [] { return true; };
  p.json = [&value] { return nlohmann::json(value); };
  return add(std::move(p));
}

ParameterSet& ParameterSet::point(const std::string& name, Eigen::Vector3d& value, const std::string& unit,
                                  const std::string& help) {
  Parameter p = described(name, unit, help, "[x, y, z]" + (unit.empty() ? std::string() : " (" + unit + ")"));
  p.set = [&value, name, rule = p.rule](const YAML::Node& node, const std::string& source, int line) {
    Eigen::Vector3d v;
    if (!node.IsSequence() || node.size() != 3) throw InputError(source, line, name, yaml_text(node), rule);
    for (int i = 0; i < 3; ++i)
      if (!decode_number(node[i], v[i]))
        throw InputError(source, line, name + "[" + std::to_string(i) + "]", yaml_text(node[i]), "a finite number");
    value = v;
  };
  p.text = [&value] { return vector_text(value); };
  p.holds = [&value] { return value.allFinite(); };
  p.json = [&value] { return nlohmann::json::array({value.x(), value.y(), value.z()}); };
  return add(std::move(p));
}

ParameterSet& ParameterSet::points(const std::string& name, std::vector<Eigen::Vector3d>& values,
                                   const std::string& unit, const std::string& help) {
  Parameter p = described(name, unit, help, "a list of [x, y, z]" + (unit.empty() ? std::string() : " (" + unit + ")"));
  p.set = [&values, name, rule = p.rule](const YAML::Node& node, const std::string& source, int line) {
    if (!node.IsSequence()) throw InputError(source, line, name, yaml_text(node), rule);
    std::vector<Eigen::Vector3d> read;
    for (std::size_t k = 0; k < node.size(); ++k) {
      const YAML::Node item = node[k];
      const std::string field = name + "[" + std::to_string(k) + "]";
      if (!item.IsSequence() || item.size() != 3) throw InputError(source, line, field, yaml_text(item), "[x, y, z]");
      Eigen::Vector3d v;
      for (int i = 0; i < 3; ++i)
        if (!decode_number(item[i], v[i]))
          throw InputError(source, line, field + "[" + std::to_string(i) + "]", yaml_text(item[i]), "a finite number");
      read.push_back(v);
    }
    values = std::move(read);
  };
  p.text = [&values] {
    std::string text = "[";
    for (const Eigen::Vector3d& v : values) text += (text.size() > 1 ? ", " : "") + vector_text(v);
    return text + "]";
  };
  p.holds = [&values] { return std::all_of(values.begin(), values.end(), [](const Eigen::Vector3d& v) { return v.allFinite(); }); };
  p.json = [&values] {
    nlohmann::json list = nlohmann::json::array();
    for (const Eigen::Vector3d& v : values) list.push_back({v.x(), v.y(), v.z()});
    return list;
  };
  return add(std::move(p));
}

ParameterSet& ParameterSet::angles(const std::string& name, std::vector<double>& radians, const std::string& help) {
  Parameter p = described(name, "deg", help, "a non-empty list of angles (deg)");
  p.set = [&radians, name, rule = p.rule](const YAML::Node& node, const std::string& source, int line) {
    if (!node.IsSequence() || node.size() == 0) throw InputError(source, line, name, yaml_text(node), rule);
    std::vector<double> read;
    for (std::size_t k = 0; k < node.size(); ++k) {
      double v = 0;
      if (!decode_number(node[k], v))
        throw InputError(source, line, name + "[" + std::to_string(k) + "]", yaml_text(node[k]), "a finite angle (deg)");
      read.push_back(v * kDeg);
    }
    radians = std::move(read);
  };
  p.text = [&radians] {
    std::string text = "[";
    for (double r : radians) text += (text.size() > 1 ? ", " : "") + shortest(r / kDeg);
    return text + "]";
  };
  p.holds = [&radians] {
    return !radians.empty() && std::all_of(radians.begin(), radians.end(), [](double r) { return std::isfinite(r); });
  };
  p.json = [&radians] {
    nlohmann::json list = nlohmann::json::array();
    for (double r : radians) list.push_back(r / kDeg);
    return list;
  };
  return add(std::move(p));
}

ParameterSet& ParameterSet::choice_by_index(const std::string& name, const std::vector<std::string>& names,
                                            std::function<std::size_t()> get, std::function<void(std::size_t)> set,
                                            const std::string& help) {
  std::string rule;
  for (const std::string& n : names) rule += (rule.empty() ? "" : " | ") + n;
  Parameter p = described(name, "", help, rule);
  p.set = [names, set, name, rule](const YAML::Node& node, const std::string& source, int line) {
    const std::string text = node.IsScalar() ? node.Scalar() : yaml_text(node);
    const auto it = std::find(names.begin(), names.end(), text);
    if (!node.IsScalar() || it == names.end()) throw InputError(source, line, name, text, rule);
    set(std::size_t(it - names.begin()));
  };
  p.text = [names, get] {
    const std::size_t i = get();
    return i < names.size() ? names[i] : std::string("?");
  };
  p.holds = [names, get] { return get() < names.size(); };
  p.json = [text = p.text] { return nlohmann::json(text()); };
  return add(std::move(p));
}

ParameterSet& ParameterSet::rule(const std::string& parameter, std::function<std::string()> violation) {
  if (!find(parameter)) throw std::logic_error("ParameterSet: a rule for undeclared '" + parameter + "'");
  data_->rules.emplace_back(parameter, std::move(violation));
  return *this;
}

void ParameterSet::set_text(const std::string& name, const std::string& text, const std::string& source) {
  auto it = std::find_if(data_->parameters.begin(), data_->parameters.end(), [&](const Parameter& p) { return p.name == name; });
  if (it == data_->parameters.end()) throw std::logic_error("ParameterSet: no parameter '" + name + "'");
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception&) {
    throw InputError(source, 0, name, text, it->rule);
  }
  if (!node || node.IsNull()) throw InputError(source, 0, name, text, it->rule);
  it->set(node, source, 0);
  it->source = source;
  it->line = 0;
}

void ParameterSet::read_file(const std::string& path) {
  const YamlValue document = load_yaml_file(path, "parameter file");
  // Walks the mappings: a key is a declared parameter, or a prefix of some (a nested mapping); the allowed keys
  // of each level come from the declaration, so an unknown key's error lists what may stand there.
  const std::function<void(const YamlValue&, const std::string&)> walk = [&](const YamlValue& node, const std::string& prefix) {
    std::vector<std::string> allowed;
    for (const Parameter& p : data_->parameters) {
      if (p.name.rfind(prefix, 0) != 0) continue;
      const std::string rest = p.name.substr(prefix.size());
      const std::string first = rest.substr(0, rest.find('.'));
      if (std::find(allowed.begin(), allowed.end(), first) == allowed.end()) allowed.push_back(first);
    }
    const YamlMap map = node.mapping(std::vector<std::string_view>(allowed.begin(), allowed.end()));
    for (const auto& [key, value] : map.entries()) {
      const std::string name = prefix + key;
      auto it = std::find_if(data_->parameters.begin(), data_->parameters.end(), [&](const Parameter& p) { return p.name == name; });
      if (it == data_->parameters.end()) {
        walk(value, name + ".");  // a prefix: the allowed list said so
        continue;
      }
      it->set(value.node(), path, value.line());
      it->source = path;
      it->line = value.line();
    }
  };
  walk(document, "");
}

void ParameterSet::check_rules() const {
  for (const auto& [name, violation] : data_->rules) {
    const std::string wrong = violation();
    if (wrong.empty()) continue;
    const Parameter& p = *find(name);
    throw InputError(p.source.empty() ? data_->owner : p.source, p.line, name, p.text(), wrong);
  }
}

void ParameterSet::check() const {
  for (const Parameter& p : data_->parameters)
    if (!p.holds()) throw InputError(p.source.empty() ? data_->owner : p.source, p.line, p.name, p.text(), p.rule);
  check_rules();
}

InputError ParameterSet::attribute(const InputError& error) const {
  if (!error.file().empty() && error.file() != data_->owner) return error;
  const Parameter* p = find(error.field());
  if (!p || p->source.empty()) return error.file().empty() ? InputError(data_->owner, 0, error.field(), error.value(), error.expected()) : error;
  return InputError(p->source, p->line, error.field(), error.value(), error.expected());
}

nlohmann::json ParameterSet::to_json() const {
  nlohmann::json object = nlohmann::json::object();
  for (const Parameter& p : data_->parameters) object[p.name] = p.json();
  return object;
}

}  // namespace vantage::planners
