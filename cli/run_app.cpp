// The error policy of the `vantage` programs: one line on stderr, exit status 2 for bad input (cli/commands.h).
#include "cli/commands.h"

#include "engine/error.h"
#include "engine/evaluator.h"

#include <exception>
#include <iostream>
#include <new>

namespace {

int report(const std::string& message, int status) {
  std::cerr << "vantage: error: " << message << '\n';
  return status;
}

}  // namespace

namespace vantage::cli {

int run_app(CLI::App& app, int argc, char** argv) {
  app.set_version_flag("--version", std::string(VANTAGE_VERSION));
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
    return 0;
  } catch (const CLI::CallForHelp& request) {
    return app.exit(request);
  } catch (const CLI::CallForAllHelp& request) {
    return app.exit(request);
  } catch (const CLI::CallForVersion& request) {
    return app.exit(request);
  } catch (const CLI::RuntimeError& stop) {
    // Thrown by a subcommand that has already reported; see cli/commands.h.
    if (std::string(stop.what()).empty() || stop.get_exit_code() == 0) return stop.get_exit_code();
    return report(stop.what(), stop.get_exit_code());
  } catch (const CLI::ParseError& error) {
    return report(error.what(), 2);
  } catch (const vantage::InputError& error) {
    return report(error.what(), 2);
  } catch (const vantage::BackendUnavailable& error) {
    // The --backend named cannot run here: an unusable option, so the same status as bad input.
    return report(error.what(), 2);
  } catch (const vantage::BackendFailure& error) {
    // The backend named failed while it ran (its message says which and how): no output was written.
    return report(error.what(), 1);
  } catch (const std::bad_alloc&) {
    return report("out of memory", 1);
  } catch (const std::exception& error) {
    return report(std::string("internal: ") + error.what(), 1);
  }
}

}  // namespace vantage::cli
