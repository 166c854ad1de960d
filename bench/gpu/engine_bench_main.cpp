// `vantage_engine_bench`: the `info` and `bench` subcommands of `vantage` alone, linked against the engine only
// (no planners, robots, MPI or OpenCV modules beyond core and imgproc). Its shared libraries are a fraction of
// `vantage`'s, so bench/gpu_bundle.sh can pack it small enough to carry to a machine that has a GPU but none of
// our Debian packages. Same options, output and exit statuses as `vantage info` and `vantage bench`.
#include "cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app("Vantage's rendering benchmarks (vantage info, vantage bench) without the planners",
               "vantage_engine_bench");
  vantage::cli::add_info_command(app);
  vantage::cli::add_bench_command(app);
  return vantage::cli::run_app(app, argc, argv);
}
