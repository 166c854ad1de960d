// libFuzzer target: planner parameter files (YAML), read into the declarations of the object search (000), the
// next-best-view modelling (001) and the MPC exploration (003) in turn: every key must be declared, every value
// obey its rule and every rule between parameters hold (see tests/fuzz/fuzz_input.h for what counts as a finding).
#include "tests/fuzz/fuzz_input.h"

#include "planners/mpc_exploration/exploration_parameters.h"
#include "planners/nbv_modelling/modelling_parameters.h"
#include "planners/visibility_map/search_parameters.h"

namespace planners = vantage::planners;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = vantage::fuzz::write_input(data, size, "parameters.yaml");
  vantage::fuzz::expect_answer_or_input_error(path, [&] {
    planners::visibility_map::SearchParameters search;
    planners::visibility_map::declare_parameters(search).read_file(path);
  });
  vantage::fuzz::expect_answer_or_input_error(path, [&] {
    planners::nbv_modelling::ModellingParameters modelling;
    planners::nbv_modelling::declare_parameters(modelling).read_file(path);
  });
  vantage::fuzz::expect_answer_or_input_error(path, [&] {
    planners::mpc_exploration::ExplorationParameters exploration;
    planners::mpc_exploration::declare_parameters(exploration).read_file(path);
  });
  return 0;
}
