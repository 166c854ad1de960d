// The subcommands of `vantage`, one registration function each, so that each lives in its own file.
//
// A registration adds a subcommand to `app` with a callback that does the work. CLI11 runs the callback inside
// App::parse, so whatever it throws reaches run_app (cli/run_app.cpp): a vantage::InputError becomes one line
// "vantage: error: <message>" and exit status 2. A callback that must end with another non-zero status throws
// CLI::RuntimeError(message, status); an empty message when it has already said why on stderr.
#pragma once

#include <CLI/CLI.hpp>

namespace vantage::cli {

void add_score_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_bench_command(CLI::App& app);  // cli/bench_command.cpp
void add_search_command(CLI::App& app);  // cli/search_command.cpp
void add_model_command(CLI::App& app);  // cli/model_command.cpp
void add_map_command(CLI::App& app);  // cli/map_command.cpp
void add_calibrate_command(CLI::App& app);  // cli/calibrate_command.cpp
void add_explore_command(CLI::App& app);  // cli/explore_command.cpp
void add_convert_command(CLI::App& app);  // cli/convert_command.cpp
void add_classify_command(CLI::App& app);  // cli/classify_command.cpp

// Gives `app` the programs' --version flag, requires one subcommand, parses the command line and runs the chosen
// subcommand under the error policy above; returns the exit status.
int run_app(CLI::App& app, int argc, char** argv);  // cli/run_app.cpp

}  // namespace vantage::cli
