// Resumable batches (`vantage score --resume`): a run killed at any point leaves the chunks it finished in
// OUT.partial, and --resume completes the very file an uninterrupted run writes; a log of another job is refused,
// a torn last record is scored again, and a run without --resume starts afresh.
#include "tests/test_folder.h"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <thread>

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kSource = VANTAGE_SOURCE_DIR;

class Resume : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vantage_resume_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::mt19937_64 rng(19);
    std::uniform_real_distribution<double> unit(0, 1);
    poses_ = (dir_ / "poses.csv").string();
    std::ofstream out(poses_);
    out << "x,y,z,pan_deg,tilt_deg\n";
    for (int k = 0; k < 6000; ++k) {
      char line[128];
      std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%.3f,%.3f\n", 0.3 + 5.4 * unit(rng), 0.3 + 3.4 * unit(rng),
                    0.8 + 0.8 * unit(rng), 360 * unit(rng) - 180, 75 * unit(rng) - 30);
      out << line;
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> arguments(const fs::path& out, bool resume) const {
    std::vector<std::string> a{VANTAGE_CLI_PATH, "score", "--world", kSource + "/assets/scenes/search_room.yaml", "--camera",
                               kSource + "/assets/cameras/default.yaml", "--poses", poses_, "--threads", "1", "--out",
                               out.string()};
    if (resume) a.push_back("--resume");
    return a;
  }

  // Runs the command; with `kill_after` (seconds), SIGKILLs it then, or once `kill_when` holds. Returns the exit
  // status (-9 when killed), stderr in `err`.
  int run(const std::vector<std::string>& a, double kill_after = -1, std::string* err = nullptr,
          const std::function<bool()>& kill_when = {}) const {
    const fs::path err_file = dir_ / "err";
    const pid_t child = ::fork();
    if (child == 0) {
      std::freopen(err_file.c_str(), "w", stderr);
      std::freopen("/dev/null", "w", stdout);
      std::vector<char*> argv;
      for (const std::string& s : a) argv.push_back(const_cast<char*>(s.c_str()));
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    int status = 0;
    if (kill_after >= 0) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(kill_after);
      while (kill_when ? !kill_when() : std::chrono::steady_clock::now() < until)
        if (::waitpid(child, &status, WNOHANG) == child) return WEXITSTATUS(status);  // finished first
        else std::this_thread::sleep_for(std::chrono::milliseconds(2));
      ::kill(child, SIGKILL);
    }
    ::waitpid(child, &status, 0);
    if (err) *err = read_text(err_file);
    return WIFSIGNALED(status) ? -WTERMSIG(status) : WEXITSTATUS(status);
  }

  fs::path dir_;
  std::string poses_;
};

TEST_F(Resume, AKilledRunResumedAtSeveralPointsWritesTheUninterruptedFile) {
  const fs::path whole = dir_ / "whole.csv";
  ASSERT_EQ(run(arguments(whole, false)), 0);
  const std::string expected = read_text(whole);
  // Kill points spread over the run (seeded), one resumed run after each; also a resume of a resume. A kill point
  // is a share of the log's chunks written, not of the time, so that a loaded machine (slower start-up) still
  // kills mid-run: 6000 poses are 94 chunks of 64 of some 4,500 bytes each.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> when(0.1, 0.6);
  int killed = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const fs::path out = dir_ / ("out" + std::to_string(trial) + ".csv");
    const fs::path partial = out.string() + ".partial";
    const double kill_at_bytes = when(rng) * 94 * 4500;
    const auto far_enough = [&] { return fs::exists(partial) && double(fs::file_size(partial)) > kill_at_bytes; };
    if (run(arguments(out, false), 0, nullptr, far_enough) != -SIGKILL) continue;  // it finished first: no kill
    ++killed;
    EXPECT_FALSE(fs::exists(out));
    ASSERT_TRUE(fs::exists(out.string() + ".partial"));
    if (trial == 3) {  // killed again while resuming, once it has appended a few more chunks (whatever the load)
      const fs::path log = out.string() + ".partial";
      const auto before = fs::file_size(log);
      const auto grew = [&] { return fs::exists(log) && fs::file_size(log) > before + 3 * 4500; };
      if (run(arguments(out, true), 0, nullptr, grew) == -SIGKILL) {
        ASSERT_FALSE(fs::exists(out));
      }
    }
    ASSERT_EQ(run(arguments(out, true)), 0);
    EXPECT_TRUE(read_text(out) == expected) << "trial " << trial;
    EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  }
  EXPECT_GE(killed, 2);
}

TEST_F(Resume, ATornLastRecordIsScoredAgain) {
  const fs::path whole = dir_ / "whole.json", out = dir_ / "out.json";
  ASSERT_EQ(run(arguments(whole, false)), 0);
  const fs::path log = out.string() + ".partial";
  // Killed once a few chunks are logged (a time would depend on the machine's load).
  ASSERT_EQ(run(arguments(out, false), 0, nullptr, [&] { return fs::exists(log) && fs::file_size(log) > 5 * 4500; }),
            -SIGKILL);
  ASSERT_TRUE(fs::exists(log));
  fs::resize_file(log, fs::file_size(log) - 5);  // the last record loses its checksum's bytes
  ASSERT_EQ(run(arguments(out, true)), 0);
  EXPECT_TRUE(read_text(out) == read_text(whole));  // JSON too: the same backend description
}

TEST_F(Resume, ALogOfAnotherJobIsRefusedAndAFreshRunDiscardsIt) {
  const fs::path out = dir_ / "out.csv", log = out.string() + ".partial";
  // Killed once a chunk is logged (half a second was too early on a loaded machine).
  const auto logged = [&] {
    std::error_code error;  // the log can go between two looks (renamed into place at the end)
    const auto size = fs::file_size(log, error);
    return !error && size > 4500;
  };
  ASSERT_EQ(run(arguments(out, false), 0, nullptr, logged), -SIGKILL);
  ASSERT_TRUE(fs::exists(log));
  std::ofstream(poses_, std::ios::app) << "1,1,1,0,0\n";  // the poses changed since
  std::string err;
  EXPECT_EQ(run(arguments(out, true), -1, &err), 2);
  EXPECT_EQ(err.rfind("vantage: error: --resume: field 'resume'", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(out));
  // Without --resume the old chunks are dropped (and it says so), and the run completes.
  EXPECT_EQ(run(arguments(out, false), -1, &err), 0);
  EXPECT_NE(err.find("discarded"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

TEST_F(Resume, ResumeNeedsAnOutputFile) {
  std::vector<std::string> a = arguments(dir_ / "x.csv", true);
  a.erase(a.end() - 3, a.end() - 1);  // drop --out and its value
  std::string err;
  EXPECT_EQ(run(a, -1, &err), 2);
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
}

}  // namespace
}  // namespace vantage
