// `vantage`: score, render, info (and bench, cli/bench_command.cpp). Every subcommand registers itself through
// cli/commands.h; the error policy (one line on stderr, exit status 2 for bad input) is cli/run_app.cpp's.
#include "cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app("Vantage: renders candidate camera views of a labelled voxel world and counts what each sees",
               "vantage");
  vantage::cli::add_score_command(app);
  vantage::cli::add_render_command(app);
  vantage::cli::add_info_command(app);
  vantage::cli::add_convert_command(app);
  vantage::cli::add_bench_command(app);
  vantage::cli::add_search_command(app);
  vantage::cli::add_model_command(app);
  vantage::cli::add_map_command(app);
  vantage::cli::add_calibrate_command(app);
  vantage::cli::add_explore_command(app);
  vantage::cli::add_classify_command(app);
  return vantage::cli::run_app(app, argc, argv);
}
