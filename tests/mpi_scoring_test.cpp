// `vantage score --mpi` under Open MPI's mpirun (oversubscribed on this machine): the output is byte-identical
// to one process, a setup failure is one line with exit 2, and killing a rank ends the job within seconds with
// one line and no output. Skipped with the reason where mpirun is missing (the set-up installs it).
#include <Eigen/Core>
#include "tests/test_folder.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>
#include <string>
#include <thread>

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kSource = VANTAGE_SOURCE_DIR;
const std::string kCli = VANTAGE_CLI_PATH;
// mpirun refuses to run as root without these (CI runs as root); they change nothing for other users.
const std::string kMpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -q --oversubscribe";

bool have_mpirun() { return std::system("command -v mpirun > /dev/null 2>&1") == 0; }

struct ShellRun {
  int status = -1;
  std::string err;
};

ShellRun shell(const std::string& command, const fs::path& err) {
  const int raw = std::system((command + " 2> '" + err.string() + "'").c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, read_text(err)};
}

class MpiScoring : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun is not installed (scripts/setup.sh installs openmpi-bin)";
    dir_ = fs::temp_directory_path() / ("vantage_mpi_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `count` poses (pan/tilt form) in the box [lo, hi], from a seeded generator: enough for many chunks of 32.
  std::string write_poses(const std::string& name, int count, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> unit(0, 1);
    const std::string path = (dir_ / name).string();
    std::ofstream out(path);
    out << "x,y,z,pan_deg,tilt_deg\n";
    for (int k = 0; k < count; ++k) {
      char line[160];
      std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%.3f,%.3f\n", lo.x() + (hi.x() - lo.x()) * unit(rng),
                    lo.y() + (hi.y() - lo.y()) * unit(rng), lo.z() + (hi.z() - lo.z()) * unit(rng), 360 * unit(rng) - 180,
                    75 * unit(rng) - 30);
      out << line;
    }
    return path;
  }

  // The single process's output and the MPI job's on 2 and 4 ranks, byte for byte.
  void expect_identical(const std::string& arguments, const std::string& extension) {
    const fs::path single = dir_ / ("single" + extension);
    ASSERT_EQ(shell("'" + kCli + "' score " + arguments + " --threads 1 --out '" + single.string() + "'", dir_ / "err").status, 0)
        << read_text(dir_ / "err");
    const std::string expected = read_text(single);
    ASSERT_GT(expected.size(), 100u);
    for (const int ranks : {2, 4}) {
      const fs::path out = dir_ / ("mpi" + std::to_string(ranks) + extension);
      const ShellRun run = shell(kMpirun + " -np " + std::to_string(ranks) + " '" + kCli + "' score " + arguments +
                                " --threads 1 --mpi --out '" + out.string() + "'",
                            dir_ / "err");
      ASSERT_EQ(run.status, 0) << run.err;
      EXPECT_EQ(read_text(out), expected) << ranks << " ranks: " << arguments;
      EXPECT_NE(run.err.find("vantage: mpi: " + std::to_string(ranks) + " ranks"), std::string::npos) << run.err;
    }
  }

  fs::path dir_;
};

TEST_F(MpiScoring, ShippedScenesGiveTheSingleProcessOutputByteForByte) {
  const std::string camera = kSource + "/assets/cameras/default.yaml";
  const std::string room = kSource + "/assets/scenes/search_room.yaml";
  expect_identical("--world '" + room + "' --camera '" + camera + "' --poses '" + kSource +
                       "/assets/poses/search_room_poses.csv'",
                   ".csv");
  // 600 poses: 19 chunks spread over the ranks in whatever order they finish, with every status.
  const std::string many = write_poses("room.csv", 600, {-0.5, -0.5, 0.2}, {6.5, 4.5, 2.0});
  expect_identical("--world '" + room + "' --camera '" + camera + "' --poses '" + many + "'", ".csv");
  expect_identical("--world '" + room + "' --camera '" + camera + "' --poses '" + many + "' --range-weighting gaussian",
                   ".json");
  expect_identical("--world '" + kSource + "/assets/scenes/corridor.yaml' --camera '" + camera + "' --poses '" + many +
                       "' --backend reference",
                   ".csv");
}

TEST_F(MpiScoring, ALargeGeneratedWorldGivesTheSingleProcessOutputByteForByte) {
  // The benchmarks' 40 × 30 × 3 m storey at 5 cm, loaded by every rank itself.
  const std::string poses = write_poses("storey.csv", 300, {1, 1, 0.8}, {39, 29, 1.8});
  expect_identical("--world generated:7 --camera '" + kSource + "/assets/cameras/default.yaml' --poses '" + poses + "'",
                   ".csv");
}

TEST_F(MpiScoring, ASetupFailureIsOneLineWithExit2AndNoOutput) {
  const fs::path out = dir_ / "never.csv";
  const ShellRun run = shell(kMpirun + " -np 3 '" + kCli + "' score --world '" + kSource +
                            "/assets/scenes/search_room.yaml' --camera '" + (dir_ / "missing.yaml").string() +
                            "' --poses '" + kSource + "/assets/poses/search_room_poses.csv' --mpi --out '" + out.string() + "'",
                        dir_ / "err");
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_EQ(run.err.rfind("vantage: error: rank 0: ", 0), 0u) << run.err;
  EXPECT_NE(run.err.find("missing.yaml"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(MpiScoring, KillingARankEndsTheJobWithinSecondsWithOneLineAndNoOutput) {
  // Enough poses to keep 3 ranks busy well past the kill (~6 s on this machine), not so many that the resumed run
  // and the single process that checks it take long.
  const std::string poses = write_poses("long.csv", 30000, {0.3, 0.3, 0.8}, {5.7, 3.7, 1.6});
  const fs::path out = dir_ / "killed.csv", pid_file = dir_ / "mpirun.pid";
  const std::string job = kMpirun + " -np 3 '" + kCli + "' score --world '" + kSource +
                          "/assets/scenes/search_room.yaml' --camera '" + kSource + "/assets/cameras/default.yaml' --poses '" +
                          poses + "' --threads 1 --mpi --out '" + out.string() + "'";
  std::system(("(" + job + " 2> '" + (dir_ / "err").string() + "'; echo $? > '" + (dir_ / "status").string() +
               "') & echo $! > '" + pid_file.string() + "'")
                  .c_str());
  // Wait for the ranks to run, then kill one that is not rank 0 (Open MPI tells each its rank in the environment).
  std::string victim;
  for (int attempt = 0; attempt < 100 && victim.empty(); ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (const auto& entry : fs::directory_iterator("/proc")) {
      const std::string environment = read_text(entry.path() / "environ");
      const std::string cmdline = read_text(entry.path() / "cmdline");
      if (cmdline.find(out.string()) == std::string::npos || cmdline.find("mpirun") != std::string::npos) continue;
      if (environment.find(std::string("OMPI_COMM_WORLD_RANK=1") + '\0') != std::string::npos) victim = entry.path().filename();
    }
  }
  ASSERT_FALSE(victim.empty()) << "rank 1 never started";
  // Well into the scoring: once the ranks have logged a chunk (a fixed 1.5 s was before it on a loaded
  // machine, and the job then ended with no line and no log).
  const fs::path log = out.string() + ".partial";
  for (int wait = 0; wait < 600 && !fs::exists(dir_ / "status"); ++wait) {
    std::error_code error;
    const auto size = fs::file_size(log, error);
    if (!error && size > 4500) break;  // past the header: a chunk of 64 poses is some 4,500 bytes
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(fs::exists(dir_ / "status")) << "the job ended before the kill: " << read_text(dir_ / "err");
  const auto killed = std::chrono::steady_clock::now();
  std::system(("kill -9 " + victim).c_str());
  while (!fs::exists(dir_ / "status") && std::chrono::steady_clock::now() - killed < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the status file's contents
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  ASSERT_TRUE(fs::exists(dir_ / "status")) << "the job outlived a killed rank by 30 s";
  EXPECT_LT(seconds, 10.0);
  EXPECT_NE(std::stoi(read_text(dir_ / "status")), 0);
  // The job says why on one line: rank 0's, when SIGTERM or a failed MPI call reaches it first. Open MPI's
  // shared-memory transport may instead end rank 0 itself, after its own line about the dead peer ("[host:pid]
  // Read -1, expected …", seen under load); that line may also come beside ours. So: one or two lines, at most one
  // of them vantage's, and that one the right one.
  const std::string err = read_text(dir_ / "err");
  std::vector<std::string> lines, ours;
  std::istringstream stream(err);
  for (std::string line; std::getline(stream, line);) {
    lines.push_back(line);
    if (line.rfind("vantage:", 0) == 0) ours.push_back(line);
  }
  EXPECT_GE(lines.size(), 1u) << err;
  EXPECT_LE(lines.size(), 2u) << err;
  ASSERT_LE(ours.size(), 1u) << err;
  if (!ours.empty()) {
    EXPECT_EQ(ours[0].rfind("vantage: error: rank 0: the MPI job ", 0), 0u) << err;
  }
  EXPECT_FALSE(fs::exists(out));
  // What the ranks finished before the kill is kept: --resume on two ranks completes the same file one process
  // writes.
  ASSERT_TRUE(fs::exists(out.string() + ".partial"));
  const fs::path single = dir_ / "single.csv";
  ASSERT_EQ(shell("'" + kCli + "' score --world '" + kSource + "/assets/scenes/search_room.yaml' --camera '" + kSource +
                      "/assets/cameras/default.yaml' --poses '" + poses + "' --threads 1 --out '" + single.string() + "'",
                  dir_ / "err")
                .status,
            0);
  const ShellRun resumed = shell(kMpirun + " -np 2 '" + kCli + "' score --world '" + kSource +
                                     "/assets/scenes/search_room.yaml' --camera '" + kSource +
                                     "/assets/cameras/default.yaml' --poses '" + poses + "' --threads 1 --mpi --resume --out '" +
                                     out.string() + "'",
                                 dir_ / "err");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_TRUE(read_text(out) == read_text(single));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

}  // namespace
}  // namespace vantage
