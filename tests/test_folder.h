// What the suites that work with files share: a fresh folder per test, removed afterwards, the `vantage` command
// run in it with its streams captured, reading a file whole, and catching the InputError a bad file must give.
#pragma once

#include "engine/error.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace vantage {

// Runs `action` and returns the InputError it must throw (a test failure, and an empty error, when it throws none).
inline InputError expect_input_error(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "expected an InputError";
  return InputError("", 0, "", "", "");
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream stream(path, std::ios::binary);
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

struct CliRun {
  int status = -1;
  std::string out, err;
  std::vector<std::string> err_lines() const {
    std::vector<std::string> lines;
    std::istringstream stream(err);
    for (std::string line; std::getline(stream, line);) lines.push_back(line);
    return lines;
  }
};

// Named after the test and the process (ctest runs each test in a process of its own, so none share one); short,
// since error messages quote paths only up to a length.
class TestFolder {
 public:
  TestFolder() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("vantage_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    // Parameterised tests are named Test/parameter: keep the folder one level deep.
    std::string name = path_.filename().string();
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = path_.parent_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TestFolder() { std::filesystem::remove_all(path_); }
  TestFolder(const TestFolder&) = delete;
  TestFolder& operator=(const TestFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& contents) const {
    std::ofstream(file(name), std::ios::binary) << contents;
    return file(name);
  }

  // `vantage ARGUMENTS` with stdout and stderr captured (through stdout.txt and stderr.txt here, removed again).
  // `environment`: NAME=value settings for this run only, over an environment without the GL variables.
  // `address_space_kb` > 0: the run's virtual memory is limited to that (ulimit -v), to provoke allocation failures.
  // `stdin_file`: what the run reads on standard input (default: this process's).
  CliRun run(const std::vector<std::string>& arguments, const std::vector<std::string>& environment = {},
             long address_space_kb = 0, const std::string& stdin_file = "") const {
    return run_program(VANTAGE_CLI_PATH, arguments, environment, address_space_kb, stdin_file);
  }
  // The same for another program of the build (e.g. vantage_engine_bench, beside `vantage`).
  CliRun run_program(const std::string& program, const std::vector<std::string>& arguments,
                     const std::vector<std::string>& environment = {}, long address_space_kb = 0,
                     const std::string& stdin_file = "") const {
    std::string command = address_space_kb > 0 ? "ulimit -v " + std::to_string(address_space_kb) + "; " : "";
    if (!environment.empty()) {
      command += "env -u VANTAGE_EGL_DEVICE -u VANTAGE_REQUIRE_GPU";
      for (const auto& setting : environment) command += " '" + setting + "'";
      command += " ";
    }
    command += "'" + program + "'";
    for (const auto& argument : arguments) command += " '" + argument + "'";
    const auto out = path_ / "stdout.txt", err = path_ / "stderr.txt";
    command += " > '" + out.string() + "' 2> '" + err.string() + "'";
    if (!stdin_file.empty()) command += " < '" + stdin_file + "'";
    CliRun result;
    const int raw = std::system(command.c_str());
    result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    result.out = read_text(out);
    result.err = read_text(err);
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return result;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace vantage
