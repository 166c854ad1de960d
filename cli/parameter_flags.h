// Command-line flags made from a planner's parameter declaration (planners/parameters.h): one flag per
// parameter, --name with '_' turned into '-' (nested names keep their dots: --objective.lambda-z), its help line
// carrying the unit, the rule and the default; plus --parameters FILE. No default is typed twice: the help shows
// what the declaration holds.
#pragma once

#include "planners/parameters.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

namespace vantage::cli {

class ParameterFlags {
 public:
  // `declared` must outlive this; `default_asset`, when not empty, is the file of the shipped assets
  // (engine/assets.h, e.g. "modelling/default.yaml") read when --parameters is not given.
  ParameterFlags(CLI::App& command, planners::ParameterSet& declared, std::string default_asset = "");
  ParameterFlags(const ParameterFlags&) = delete;  // CLI11 holds references to the members
  ParameterFlags& operator=(const ParameterFlags&) = delete;
  // After parsing: the parameter file, then the flags given (each naming itself in its errors), then the rules
  // between parameters. Throws InputError.
  void apply();
  // The parameter file read: --parameters, else the default asset (empty when there is neither).
  std::string file() const;

 private:
  planners::ParameterSet& declared_;
  std::string file_, default_asset_;
  struct Given {
    std::string name, flag;
    CLI::Option* option = nullptr;
    std::unique_ptr<std::string> text;
  };
  std::vector<Given> flags_;
};

// The flag of a parameter name.
std::string flag_of(const std::string& parameter);

}  // namespace vantage::cli
