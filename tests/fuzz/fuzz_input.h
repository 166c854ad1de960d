// What every fuzz target of tests/fuzz checks: a reader given any bytes either returns or throws one InputError
// whose message is a single printable line naming the file; any other exception, a crash, a sanitizer report,
// a hang (libFuzzer's -timeout) or an allocation over -malloc_limit_mb is a finding.
//
// The readers take paths, so the bytes go to a file first: the file checks (regular file, size limit) and the
// extension dispatch are then exercised too, the way `vantage` reads its inputs.
#pragma once

#include "engine/error.h"
#include "engine/memory_budget.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

namespace vantage::fuzz {

// `name` (with the extension the reader dispatches on) in a scratch folder of this process.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& name) {
  static const std::filesystem::path folder = [] {
    // In memory where the system has it: a file is written for every execution, millions of them.
    const std::filesystem::path shm = "/dev/shm";
    const auto base = std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path();
    auto path = base / ("vantage_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
    return path;
  }();
  const std::string path = (folder / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

// A budget of 8 MiB for every world and image the readers build: a mutated header that asks for the largest
// world the readers allow is then refused at once (an InputError, as the command's --max-memory would give), and
// the refusal path is fuzzed too. (At 256 MiB, worlds of millions of bricks were still built and filled brick by
// brick: the OctoMap and scene targets fell to about a thousand executions a second as their corpora grew; at 8 MiB
// the .ot target ran 17 times faster on the same corpus. Every shipped scene at 25 cm and every seed fits.)
inline const bool kBudgetSet = [] {
  set_memory_budget({std::uint64_t(8) << 20, "the fuzz targets' limit"});
  return true;
}();

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

// Runs read(): returning is fine, so is an InputError of one printable line that names `path`.
template <class Read>
void expect_answer_or_input_error(const std::string& path, Read read) {
  try {
    read();
  } catch (const InputError& error) {
    const std::string message = error.what();
    for (const char c : message)
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) == 0x7f)
        finding("an error message with a control byte: " + message);
    if (message.find(path) == std::string::npos) finding("an error message that does not name the file: " + message);
  } catch (const std::exception& error) {
    finding(std::string("an exception other than InputError: ") + error.what());
  }
}

}  // namespace vantage::fuzz
