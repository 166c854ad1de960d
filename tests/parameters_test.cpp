// The parameter declaration (planners/parameters.h): one declaration reads files and command-line text,
// checks values set in code, and records them; every error names source, line, parameter, value and rule.
#include "engine/error.h"
#include "planners/parameters.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

namespace vantage::planners {
namespace {

enum class Shape { round, square };

struct Toy {
  double weight = 1.5, step = 0.1, heading = 0.25;  // heading in radians
  int window = 3;
  bool verbose = false;
  Shape shape = Shape::round;
  Eigen::Vector3d corner{0, 0, 0};
  double lo = 0, hi = 1;
};

ParameterSet declare(Toy& t) {
  ParameterSet s("toy");
  s.number("weight", t.weight, Range::at_least(0), "", "a weight")
      .number("nested.step", t.step, Range::left_open(0, 1), "m", "a step")
      .angle("heading_deg", t.heading, Range::closed(-180, 180), "a heading")
      .integer("window", t.window, 1, 99, "cells", "a window", Parity::odd)
      .flag("verbose", t.verbose, "talk")
      .choice("shape", t.shape, {{"round", Shape::round}, {"square", Shape::square}}, "a shape")
      .point("nested.corner", t.corner, "m", "a corner")
      .number("range.lo", t.lo, Range::any(), "", "low")
      .number("range.hi", t.hi, Range::any(), "", "high");
  s.rule("range.hi", [&t] { return t.lo < t.hi ? std::string() : "above range.lo"; });
  return s;
}

class Parameters : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    std::ofstream(path_) << text;
    return path_;
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::string path_ = (std::filesystem::temp_directory_path() / ("vantage_parameters_" + std::to_string(::getpid()) + ".yaml")).string();
};

InputError error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  return InputError("none", 0, "none", "none", "no error");
}

TEST_F(Parameters, TextSetsValuesAndTheDegreesBecomeRadians) {
  Toy t;
  ParameterSet s = declare(t);
  s.set_text("weight", "2.5", "--weight");
  s.set_text("heading_deg", "90", "--heading-deg");
  s.set_text("window", "5", "--window");
  s.set_text("verbose", "true", "--verbose");
  s.set_text("shape", "square", "--shape");
  s.set_text("nested.corner", "[1, -2, 0.5]", "--nested.corner");
  EXPECT_EQ(t.weight, 2.5);
  EXPECT_NEAR(t.heading, std::numbers::pi / 2, 1e-15);
  EXPECT_EQ(t.window, 5);
  EXPECT_TRUE(t.verbose);
  EXPECT_EQ(t.shape, Shape::square);
  EXPECT_EQ(t.corner, Eigen::Vector3d(1, -2, 0.5));
  const nlohmann::json j = s.to_json();
  EXPECT_EQ(j.at("heading_deg").get<double>(), 90.0);
  EXPECT_EQ(j.at("shape"), "square");
  EXPECT_EQ(j.at("nested.corner"), nlohmann::json::array({1.0, -2.0, 0.5}));
}

TEST_F(Parameters, BadTextNamesTheFlagParameterValueAndRule) {
  Toy t;
  ParameterSet s = declare(t);
  struct Case {
    const char *name, *text, *rule;
  };
  for (const Case& c : {Case{"weight", "-1", "a number >= 0"}, Case{"weight", "nan", "a number >= 0"},
                        Case{"weight", "1.5x", "a number >= 0"}, Case{"nested.step", "0", "a number in (0, 1] (m)"},
                        Case{"window", "4", "an odd integer in [1, 99] (cells)"}, Case{"window", "3.0", "an odd integer"},
                        Case{"verbose", "sometimes", "true or false"}, Case{"shape", "oval", "round | square"},
                        Case{"nested.corner", "[1, 2]", "[x, y, z] (m)"}, Case{"heading_deg", "200", "[-180, 180]"}}) {
    const InputError e = error_of([&] { s.set_text(c.name, c.text, std::string("--") + c.name); });
    EXPECT_EQ(e.file(), std::string("--") + c.name) << e.what();
    EXPECT_EQ(e.field(), c.name) << e.what();
    EXPECT_EQ(e.value(), c.text) << e.what();
    EXPECT_NE(e.expected().find(c.rule), std::string::npos) << e.what();
  }
  EXPECT_EQ(t.weight, 1.5);  // nothing was set by the rejected values
  EXPECT_EQ(t.window, 3);
}

TEST_F(Parameters, FilesNestAtTheDotsAndNameFileAndLine) {
  Toy t;
  ParameterSet s = declare(t);
  s.read_file(write("weight: 4\nnested:\n  step: 0.5\n  corner: [1, 2, 3]\nrange: {lo: -1, hi: 2}\n"));
  EXPECT_EQ(t.weight, 4);
  EXPECT_EQ(t.step, 0.5);
  EXPECT_EQ(t.corner, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(t.lo, -1);
  s.check();
  InputError e = error_of([&] { s.read_file(write("weight: 1\nnested:\n  stpe: 0.5\n")); });
  EXPECT_EQ(e.file(), path_);
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.field(), "nested.stpe");
  EXPECT_EQ(e.expected(), "one of step | corner");
  e = error_of([&] { s.read_file(write("weight: 1\nweight: 2\n")); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.expected(), "each key at most once");
  e = error_of([&] { s.read_file(write("nested: 3\n")); });
  EXPECT_EQ(e.field(), "nested");
  EXPECT_EQ(e.expected(), "a mapping with keys among step | corner");
  e = error_of([&] { s.read_file(write("window: [1\n")); });
  EXPECT_EQ(e.field(), "document");
  e = error_of([&] { s.read_file(path_ + ".missing"); });
  EXPECT_EQ(e.field(), "file");
}

TEST_F(Parameters, RulesBetweenParametersAndValuesSetInCodeAreChecked) {
  Toy t;
  ParameterSet s = declare(t);
  s.read_file(write("range:\n  lo: 5\n"));
  // lo = 5 above the default hi = 1: the rule names hi, with the value and source where hi came from (none:
  // the declaration's owner).
  InputError e = error_of([&] { s.check(); });
  EXPECT_EQ(e.field(), "range.hi");
  EXPECT_EQ(e.file(), "toy");
  EXPECT_EQ(e.expected(), "above range.lo");
  s.set_text("range.hi", "6", "--range.hi");
  s.check();
  t.window = 8;  // set in code, against the rule
  e = error_of([&] { s.check(); });
  EXPECT_EQ(e.field(), "window");
  EXPECT_EQ(e.value(), "8");
}

TEST_F(Parameters, AnErrorRaisedLaterIsAttributedToWhereTheValueCameFrom) {
  Toy t;
  ParameterSet s = declare(t);
  s.read_file(write("weight: 3\n"));
  const InputError later("", 0, "weight", "3", "a weight the scene allows");
  const InputError attributed = s.attribute(later);
  EXPECT_EQ(attributed.file(), path_);
  EXPECT_EQ(attributed.line(), 1);
  s.set_text("weight", "7", "--weight");
  EXPECT_EQ(s.attribute(later).file(), "--weight");
  EXPECT_EQ(s.attribute(InputError("", 0, "window", "3", "x")).file(), "toy");  // a default: the owner
  EXPECT_EQ(s.attribute(InputError("scene.yaml", 4, "weight", "3", "x")).file(), "scene.yaml");  // not ours
}

}  // namespace
}  // namespace vantage::planners
