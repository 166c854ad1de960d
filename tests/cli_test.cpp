// The `vantage` command end to end on the shipped assets: outputs that add up, and bad input that fails with
// exit status 2, one line on stderr naming the file and field, and no output file.
#include "engine/surface_texture.h"
#include "tests/backend_test_support.h"
#include "tests/png_test_reader.h"
#include "tests/test_folder.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string kSource = VANTAGE_SOURCE_DIR;
const std::string kRoom = kSource + "/assets/scenes/search_room.yaml";
const std::string kCamera = kSource + "/assets/cameras/default.yaml";
const std::string kPosesCsv = kSource + "/assets/poses/search_room_poses.csv";
const std::string kPosesJson = kSource + "/assets/poses/search_room_poses.json";
// assets/cameras/default.yaml is 160 × 120.
constexpr std::uint64_t kDefaultCameraPixels = 160 * 120;

using vantage::CliRun;
using vantage::read_text;

class CliFolder : public vantage::TestFolder {
 public:
  // Files in the folder other than the inputs the test wrote and the captured streams.
  std::vector<std::string> outputs(std::initializer_list<std::string> inputs = {}) const {
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(path())) {
      const std::string name = entry.path().filename().string();
      if (name == "stdout.txt" || name == "stderr.txt" || entry.is_directory()) continue;
      if (std::find(inputs.begin(), inputs.end(), entry.path().string()) != inputs.end()) continue;
      found.push_back(name);
    }
    return found;
  }
};

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) {
    std::vector<std::string> cells;
    std::istringstream cells_stream(line);
    for (std::string cell; std::getline(cells_stream, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

std::size_t pose_rows_in(const std::string& csv_path) {
  return parse_csv(read_text(csv_path)).size() - 1;  // minus the header
}

// The one-line error contract: status 2, a single "vantage: error:" line naming every `needle`.
void expect_one_line_error(const CliRun& run, std::initializer_list<std::string> needles) {
  EXPECT_EQ(run.status, 2) << run.err;
  const auto lines = run.err_lines();
  ASSERT_EQ(lines.size(), 1u) << run.err;
  EXPECT_EQ(lines[0].rfind("vantage: error: ", 0), 0u) << lines[0];
  for (const auto& needle : needles) EXPECT_NE(lines[0].find(needle), std::string::npos) << needle << " in: " << lines[0];
}

TEST(Cli, ScoreCsvOnStdoutAddsUpPerPose) {
  CliFolder folder;
  const auto run = folder.run({"score", "--world", kRoom, "--camera", kCamera, "--poses", kPosesCsv});
  ASSERT_EQ(run.status, 0) << run.err;
  const auto rows = parse_csv(run.out);
  ASSERT_FALSE(rows.empty());
  const std::vector<std::string> header = {"index",         "status",         "unknown_px",     "occupied_px",
                                           "landmark_px",   "background_px",  "out_of_range_px",
                                           "distinct_landmarks", "unknown_voxels", "weighted_sum"};
  EXPECT_EQ(rows[0], header);
  ASSERT_EQ(rows.size() - 1, pose_rows_in(kPosesCsv));
  std::size_t ok_rows = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), header.size());
    EXPECT_EQ(rows[k][0], std::to_string(k - 1));
    std::uint64_t pixels = 0;
    for (int column = 2; column <= 6; ++column) pixels += std::stoull(rows[k][std::size_t(column)]);
    if (rows[k][1] == "ok") {
      ++ok_rows;
      EXPECT_EQ(pixels, kDefaultCameraPixels) << "row " << k;
    } else {
      EXPECT_EQ(pixels, 0u) << "row " << k;
    }
  }
  EXPECT_GT(ok_rows, 0u);
}

TEST(Cli, ScoreJsonFileMatchesCsvAndListsLandmarks) {
  CliFolder folder;
  const auto json_path = folder.file("scores.json");
  const auto csv_path = folder.file("scores.csv");
  ASSERT_EQ(folder.run({"score", "--world", kRoom, "--camera", kCamera, "--poses", kPosesJson, "--out", json_path,
                        "--backend", "reference"}).status, 0);
  ASSERT_EQ(folder.run({"score", "--world", kRoom, "--camera", kCamera, "--poses", kPosesCsv, "--out", csv_path,
                        "--backend", "reference"}).status, 0);
  const auto document = nlohmann::json::parse(read_text(json_path));
  EXPECT_EQ(document["backend"]["name"], "reference");
  EXPECT_TRUE(document["backend"]["description"].is_string());
  const auto csv = parse_csv(read_text(csv_path));
  const auto& poses = document["poses"];
  // The shipped JSON and CSV pose sets hold the same poses, so both formats must report the same counts.
  ASSERT_EQ(poses.size(), csv.size() - 1);
  bool saw_landmark = false;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const auto& pose = poses[k];
    EXPECT_EQ(pose["index"], k);
    EXPECT_EQ(pose["status"], csv[k + 1][1]);
    EXPECT_EQ(std::to_string(pose["occupied_px"].get<std::uint64_t>()), csv[k + 1][3]);
    std::uint64_t by_id = 0;
    for (const auto& [id, px] : pose["landmarks"].items()) by_id += px.get<std::uint64_t>();
    EXPECT_EQ(by_id, pose["landmark_px"].get<std::uint64_t>());
    saw_landmark = saw_landmark || by_id > 0;
    if (pose["status"] == "ok") {
      EXPECT_EQ(pose["unknown_px"].get<std::uint64_t>() + pose["occupied_px"].get<std::uint64_t>() +
                    pose["landmark_px"].get<std::uint64_t>() + pose["background_px"].get<std::uint64_t>() +
                    pose["out_of_range_px"].get<std::uint64_t>(),
                kDefaultCameraPixels);
    }
  }
  EXPECT_TRUE(saw_landmark) << "the shipped pose set should see the room's target from somewhere";
}

TEST(Cli, PoseThatCannotBeScoredIsNotAnError) {
  CliFolder folder;
  // Inside the west wall (x in [0, 0.1]) and outside the 6 × 4 × 1.5 m room.
  const auto poses = folder.write("odd.csv", "x,y,z,pan_deg,tilt_deg\n0.05,2,0.5,0,0\n10,2,1,0,0\n1,2,1.3,0,15\n");
  const auto run = folder.run({"score", "--world", kRoom, "--camera", kCamera, "--poses", poses});
  ASSERT_EQ(run.status, 0) << run.err;
  const auto rows = parse_csv(run.out);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[1][1], "inside_occupied");
  EXPECT_EQ(rows[2][1], "outside_world");
  EXPECT_EQ(rows[3][1], "ok");
  for (int column = 2; column < 10; ++column) EXPECT_EQ(std::stod(rows[1][std::size_t(column)]), 0.0);
}

TEST(Cli, RankOrdersTheRowsByAColumnAndRenderBestDrawsTheFirst) {
  CliFolder folder;
  const std::string world = kSource + "/assets/scenes/search_room_unknown.yaml";
  const std::string candidates = kSource + "/assets/poses/search_room_start_candidates.csv";
  const auto plain = folder.run({"score", "--world", world, "--camera", kCamera, "--poses", candidates});
  ASSERT_EQ(plain.status, 0) << plain.err;
  const auto ranked_csv = folder.file("ranked.csv"), best_png = folder.file("best.png");
  const auto ranked = folder.run({"score", "--world", world, "--camera", kCamera, "--poses", candidates, "--rank",
                                  "unknown_voxels", "--out", ranked_csv, "--render-best", best_png});
  ASSERT_EQ(ranked.status, 0) << ranked.err;
  const auto in_file_order = parse_csv(plain.out), by_rank = parse_csv(read_text(ranked_csv));
  ASSERT_EQ(by_rank.size(), in_file_order.size());
  // The same rows, each under its index in the pose file, in the order of a sort done here: ok rows first, then
  // unknown_voxels descending, ties by index.
  std::vector<std::vector<std::string>> expected(in_file_order.begin() + 1, in_file_order.end());
  std::stable_sort(expected.begin(), expected.end(), [](const auto& a, const auto& b) {
    if ((a[1] == "ok") != (b[1] == "ok")) return a[1] == "ok";
    return std::stoull(a[8]) > std::stoull(b[8]);
  });
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_EQ(by_rank[k + 1], expected[k]) << "rank " << k;
  // The line names the first pose, and the PNG is what `vantage render` draws of it.
  const std::size_t best = std::stoul(expected.front()[0]);
  // With the results on stdout as CSV, the line goes to stderr (it would break the CSV).
  const auto on_stdout = folder.run({"score", "--world", world, "--camera", kCamera, "--poses", candidates, "--rank",
                                     "unknown_voxels", "--render-best", folder.file("best2.png")});
  ASSERT_EQ(on_stdout.status, 0) << on_stdout.err;
  EXPECT_EQ(parse_csv(on_stdout.out), by_rank);
  EXPECT_NE(on_stdout.err.find("best of "), std::string::npos) << on_stdout.err;
  EXPECT_NE(ranked.out.find("best of " + std::to_string(expected.size()) + " poses by unknown_voxels: pose " +
                            std::to_string(best) + " at "),
            std::string::npos)
      << ranked.out;
  const auto pose_row = parse_csv(read_text(candidates))[best + 1];
  std::string pose_text;
  for (const auto& cell : pose_row) pose_text += (pose_text.empty() ? "" : ",") + cell;
  const auto rendered = folder.file("rendered.png");
  const auto render = folder.run({"render", "--world", world, "--camera", kCamera, "--pose", pose_text, "--out", rendered});
  ASSERT_EQ(render.status, 0) << render.err;
  EXPECT_EQ(read_text(best_png), read_text(rendered));

  expect_one_line_error(folder.run({"score", "--world", world, "--camera", kCamera, "--poses", candidates, "--rank",
                                    "unknown"}),
                        {"--rank", "unknown", "unknown_voxels"});
  expect_one_line_error(folder.run({"score", "--world", world, "--camera", kCamera, "--poses", candidates,
                                    "--no-volumetric", "--rank", "weighted_sum"}),
                        {"--rank", "weighted_sum", "--no-volumetric"});
  expect_one_line_error(folder.run({"score", "--world", world, "--camera", kCamera, "--poses", candidates,
                                    "--render-best", folder.file("best.jpg")}),
                        {"--render-best", "best.jpg", ".png"});
}

TEST(Cli, SeenScoresEachPoseByWhatItAddsToViewsAlreadyTaken) {
  // Two views A and B of the room with unknown space: what B adds to A and what A adds to B must make up the same
  // union (inclusion–exclusion: |A| + |B \ A| = |B| + |A \ B|), and a view adds nothing to itself.
  CliFolder folder;
  const std::string world = kSource + "/assets/scenes/search_room_unknown.yaml";
  const std::string header = "x,y,z,pan_deg,tilt_deg\n", a = "0.5,1.5,1.3,0,15\n", b = "0.5,1.5,1.3,30,15\n";
  const std::string both = folder.file("both.csv"), seen_a = folder.file("seen_a.csv"), seen_b = folder.file("seen_b.csv");
  std::ofstream(both) << header << a << b;
  std::ofstream(seen_a) << header << a;
  std::ofstream(seen_b) << header << b;
  const auto full = folder.run({"score", "--world", world, "--camera", kCamera, "--poses", both});
  const auto given_a = folder.run({"score", "--world", world, "--camera", kCamera, "--poses", both, "--seen", seen_a});
  const auto given_b = folder.run({"score", "--world", world, "--camera", kCamera, "--poses", both, "--seen", seen_b});
  ASSERT_EQ(full.status, 0) << full.err;
  ASSERT_EQ(given_a.status, 0) << given_a.err;
  ASSERT_EQ(given_b.status, 0) << given_b.err;
  const auto column = [](const CliRun& run, std::size_t row) { return std::stoull(parse_csv(run.out)[row + 1][8]); };
  const std::uint64_t count_a = column(full, 0), count_b = column(full, 1);
  EXPECT_GT(count_a, 1000u);
  EXPECT_EQ(column(given_a, 0), 0u);
  EXPECT_EQ(column(given_b, 1), 0u);
  const std::uint64_t b_adds = column(given_a, 1), a_adds = column(given_b, 0);
  EXPECT_LT(b_adds, count_b);  // the two views overlap (30 deg apart, 33 deg wide)
  EXPECT_GT(b_adds, 0u);
  EXPECT_EQ(count_a + b_adds, count_b + a_adds);
  EXPECT_NE(given_a.err.find("--seen: 1 poses see " + std::to_string(count_a) + " voxels"), std::string::npos) << given_a.err;
  // The pixel counts are not marginal.
  EXPECT_EQ(parse_csv(given_a.out)[1][2], parse_csv(full.out)[1][2]);

  const std::string outside = folder.file("outside.csv");
  std::ofstream(outside) << header << a << "-50,1.5,1.3,0,15\n";
  expect_one_line_error(folder.run({"score", "--world", world, "--camera", kCamera, "--poses", both, "--seen", outside}),
                        {"outside.csv", "pose 1", "outside_world"});
  expect_one_line_error(
      folder.run({"score", "--world", world, "--camera", kCamera, "--poses", both, "--seen", seen_a, "--no-volumetric"}),
      {"--seen", "seen_a.csv", "--no-volumetric"});
  expect_one_line_error(
      folder.run({"score", "--world", world, "--camera", kCamera, "--poses", both, "--seen", seen_a, "--out", seen_a}),
      {"--out", "seen_a.csv"});
}

TEST(Cli, GreedyPicksWhatAddsMostToThePicksBeforeIt) {
  // --greedy 2 over the start candidates: the first pick is the pose a plain score ranks first by unknown_voxels
  // (ties to the lower index), the second the one that --seen with the first pick scores highest, with that gain.
  CliFolder folder;
  const std::string world = kSource + "/assets/scenes/search_room_unknown.yaml";
  const std::string candidates = kSource + "/assets/poses/search_room_start_candidates.csv";
  const auto argmax = [](const std::vector<std::vector<std::string>>& rows) {
    std::size_t best = 1;
    for (std::size_t r = 2; r < rows.size(); ++r)
      if (rows[r][1] == "ok" && std::stoull(rows[r][8]) > std::stoull(rows[best][8])) best = r;
    return best;
  };
  const auto plain = folder.run({"score", "--world", world, "--camera", kCamera, "--poses", candidates});
  const auto greedy = folder.run({"score", "--world", world, "--camera", kCamera, "--poses", candidates, "--greedy", "2"});
  ASSERT_EQ(plain.status, 0) << plain.err;
  ASSERT_EQ(greedy.status, 0) << greedy.err;
  const auto plain_rows = parse_csv(plain.out), picks = parse_csv(greedy.out);
  ASSERT_EQ(picks.size(), 3u);  // header and two picks
  const std::size_t first = argmax(plain_rows);
  EXPECT_EQ(picks[1], plain_rows[first]);  // the whole row: nothing was seen before the first pick
  const auto candidate_rows = parse_csv(read_text(candidates));
  std::string first_pose;
  for (const auto& cell : candidate_rows[first]) first_pose += (first_pose.empty() ? "" : ",") + cell;
  const std::string seen = folder.write("first.csv", "x,y,z,pan_deg,tilt_deg\n" + first_pose + "\n");
  const auto given_first = folder.run({"score", "--world", world, "--camera", kCamera, "--poses", candidates, "--seen", seen});
  ASSERT_EQ(given_first.status, 0) << given_first.err;
  const auto marginal = parse_csv(given_first.out);
  const std::size_t second = argmax(marginal);
  EXPECT_EQ(picks[2][0], marginal[second][0]);
  EXPECT_EQ(picks[2][8], marginal[second][8]);
  EXPECT_LT(std::stoull(picks[2][8]), std::stoull(plain_rows[second][8]));  // it overlaps the first

  expect_one_line_error(folder.run({"score", "--world", world, "--camera", kCamera, "--poses", candidates, "--greedy", "0"}),
                        {"--greedy", "0"});
  expect_one_line_error(folder.run({"score", "--world", world, "--camera", kCamera, "--poses", candidates, "--greedy", "2",
                                    "--rank", "unknown_px"}),
                        {"--rank", "unknown_px", "--greedy"});
}

// The counts columns of a score CSV (index to weighted_sum), without what a row carries beside them.
std::vector<std::vector<std::string>> count_columns(const std::string& csv) {
  auto rows = parse_csv(csv);
  for (auto& row : rows) row.resize(std::min<std::size_t>(row.size(), 10));
  return rows;
}

TEST(Cli, PosesFromStdinTumAndReorderedColumnsGiveTheCanonicalCounts) {
  CliFolder folder;
  const std::vector<std::string> scene{"score", "--world", kRoom, "--camera", kCamera, "--poses"};
  const auto with = [&](std::vector<std::string> arguments, std::initializer_list<std::string> more) {
    arguments.insert(arguments.end(), more);
    return arguments;
  };
  const auto canonical = folder.run(with(scene, {kPosesCsv}));
  ASSERT_EQ(canonical.status, 0) << canonical.err;
  // The same rows rewritten here: columns reversed with an id and a note beside them; a TUM trajectory
  // (timestamp tx ty tz qx qy qz qw, blank-separated, a comment line) of the same quaternions.
  const auto rows = parse_csv(read_text(kPosesCsv));  // x,y,z,qw,qx,qy,qz
  ASSERT_EQ(rows[0], (std::vector<std::string>{"x", "y", "z", "qw", "qx", "qy", "qz"}));
  std::string reordered = "id,qz,qy,qx,note,qw,z,y,x\n", tum = "# timestamp tx ty tz qx qy qz qw\n";
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto& r = rows[k];
    reordered += "view" + std::to_string(k) + "," + r[6] + "," + r[5] + "," + r[4] + ",n" + std::to_string(k) + "," +
                 r[3] + "," + r[2] + "," + r[1] + "," + r[0] + "\n";
    tum += std::to_string(10 + k) + ".50 " + r[0] + " " + r[1] + " " + r[2] + " " + r[4] + " " + r[5] + " " + r[6] +
           " " + r[3] + "\n";
  }
  const auto reordered_file = folder.write("reordered.csv", reordered), tum_file = folder.write("poses.txt", tum);
  const auto from_reordered = folder.run(with(scene, {reordered_file}));
  ASSERT_EQ(from_reordered.status, 0) << from_reordered.err;
  EXPECT_EQ(count_columns(from_reordered.out), count_columns(canonical.out));
  const auto reordered_rows = parse_csv(from_reordered.out);
  EXPECT_EQ(reordered_rows[0].back(), "note");
  EXPECT_EQ(reordered_rows[1][10], "view1");
  EXPECT_EQ(reordered_rows[1][11], "n1");
  const auto from_tum = folder.run(with(scene, {tum_file}));
  ASSERT_EQ(from_tum.status, 0) << from_tum.err;
  EXPECT_EQ(count_columns(from_tum.out), count_columns(canonical.out));
  EXPECT_EQ(parse_csv(from_tum.out)[2].back(), "12.50");  // the timestamp, carried through as written
  // Standard input, in each of the three formats, told apart by the text.
  for (const std::string& file : {kPosesCsv, kPosesJson, tum_file}) {
    const auto from_stdin = folder.run(with(scene, {"-"}), {}, 0, file);
    ASSERT_EQ(from_stdin.status, 0) << file << ": " << from_stdin.err;
    EXPECT_EQ(count_columns(from_stdin.out), count_columns(canonical.out)) << file;
  }
  // --with-poses: the pose columns read back as the poses scored (the quaternion up to sign, qw >= 0 here).
  const auto with_poses = folder.run(with(scene, {kPosesCsv, "--with-poses"}));
  ASSERT_EQ(with_poses.status, 0) << with_poses.err;
  const auto posed = parse_csv(with_poses.out);
  ASSERT_EQ(posed[0].size(), 17u);
  EXPECT_EQ(posed[0][10], "x");
  EXPECT_EQ(posed[0][16], "qz");
  for (std::size_t k = 1; k < rows.size(); ++k)
    for (std::size_t c = 0; c < 7; ++c) EXPECT_NEAR(std::stod(posed[k][10 + c]), std::stod(rows[k][c]), 1e-8) << k;
  // A carried column may not take an output column's name, and a header needs a whole pose.
  expect_one_line_error(folder.run(with(scene, {folder.write("clash.csv", "x,y,z,pan_deg,tilt_deg,status\n1,2,1.3,0,0,a\n")})),
                        {"clash.csv", "header", "status"});
  expect_one_line_error(folder.run(with(scene, {folder.write("half.csv", "x,y,z,qw,pan_deg,tilt_deg\n1,2,1.3,1,0,0\n")})),
                        {"half.csv", "header", "not both orientations"});
  expect_one_line_error(folder.run(with(scene, {folder.write("twice.csv", "x,y,z,pan_deg,tilt_deg,x\n1,2,1.3,0,0,1\n")})),
                        {"twice.csv", "header", "'x' is there twice"});
  expect_one_line_error(folder.run(with(scene, {folder.write("keys.csv", "x,y,z,pan_deg,tilt_deg,landmarks\n1,2,1.3,0,0,a\n")})),
                        {"keys.csv", "header", "landmarks"});
  // Text JSON cannot carry (Latin-1, not UTF-8) is refused before scoring when the output is JSON; CSV carries it.
  const auto latin1 = folder.write("latin1.csv", "x,y,z,pan_deg,tilt_deg,id\n1,2,1.3,0,0,caf\xe9\n");
  expect_one_line_error(folder.run(with(scene, {latin1, "--format", "json"})), {"latin1.csv", "id", "UTF-8"});
  EXPECT_EQ(folder.run(with(scene, {latin1})).status, 0);
  // Standard input that is the --out file would be overwritten: refused, the file kept.
  const auto own = folder.write("own.csv", read_text(kPosesCsv));
  expect_one_line_error(folder.run(with(scene, {"-", "--out", own}), {}, 0, own), {"--out", "standard input"});
  EXPECT_EQ(read_text(own), read_text(kPosesCsv));
}

TEST(Cli, ProgressLinesGoToALogOnlyWhenAskedAndCountTheWholeBatch) {
  CliFolder folder;
  const std::vector<std::string> score{"score", "--world", kRoom, "--camera", kCamera, "--poses", kPosesCsv};
  const auto quiet = folder.run(score);  // stderr is a file here, not a terminal
  ASSERT_EQ(quiet.status, 0) << quiet.err;
  EXPECT_EQ(quiet.err, "");
  std::vector<std::string> asked = score;
  asked.push_back("--progress");
  const auto logged = folder.run(asked);
  ASSERT_EQ(logged.status, 0) << logged.err;
  EXPECT_EQ(logged.out, quiet.out);  // the results do not change
  const auto lines = logged.err_lines();
  ASSERT_FALSE(lines.empty());
  const std::string total = std::to_string(pose_rows_in(kPosesCsv));
  EXPECT_EQ(lines.back().rfind("vantage score: " + total + " / " + total + " poses, ", 0), 0u) << lines.back();
  for (const auto& line : lines) EXPECT_EQ(line.find('\r'), std::string::npos) << "a log gets whole lines: " << line;

  // bench counts its cells: 2 backends x 2 sizes x 2 batches, whatever each cell measured.
  const auto bench = folder.run({"bench", "--backends", "reference", "embree", "--sizes", "32x24", "64x48", "--batches",
                                 "1", "4", "--repeats", "1", "--target-s", "0.02", "--poses", "50", "--progress"});
  ASSERT_EQ(bench.status, 0) << bench.err;
  ASSERT_FALSE(bench.err_lines().empty());
  EXPECT_EQ(bench.err_lines().back().rfind("bench: 8 / 8 cells, ", 0), 0u) << bench.err;
}

TEST(Cli, ADistortedRos2CameraScoresTheSameOnTheCpuRayCastersAndTheRasterBackendRefusesIt) {
  CliFolder folder;
  const std::string camera = std::string(VANTAGE_SOURCE_DIR) + "/assets/cameras/wide_plumb_bob_ros2.yaml";
  const auto score = [&](const std::string& backend) {
    return folder.run({"score", "--world", kRoom, "--camera", camera, "--poses", kPosesCsv, "--backend", backend});
  };
  const auto reference = score("reference"), embree = score("embree");
  ASSERT_EQ(reference.status, 0) << reference.err;
  ASSERT_EQ(embree.status, 0) << embree.err;
  EXPECT_EQ(embree.out, reference.out);  // pixel and volumetric counts are exact: the same in both
  // The lens matters: the rectified pinhole of the same file (its p) scores differently.
  std::string rectified = read_text(camera);
  rectified.replace(rectified.find("image: raw"), 10, "image: rectified");
  const auto pinhole = folder.run({"score", "--world", kRoom, "--camera", folder.write("rectified.yaml", rectified),
                                   "--poses", kPosesCsv, "--backend", "embree"});
  ASSERT_EQ(pinhole.status, 0) << pinhole.err;
  EXPECT_NE(pinhole.out, embree.out);
  // egl-compute traces the same rays in float on the GPU: the volumetric counts are exact and equal, the pixel
  // counts within the 0.1 % of float rays (backend_conformance_test.cpp).
  const auto gpu = score("egl-compute");
  ASSERT_EQ(gpu.status, 0) << gpu.err;
  const auto expected = parse_csv(reference.out), actual = parse_csv(gpu.out);
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t row = 1; row < expected.size(); ++row) {
    EXPECT_EQ(actual[row][8], expected[row][8]) << "unknown_voxels of row " << row;
    for (std::size_t column = 2; column <= 6; ++column) {
      const double a = std::stod(actual[row][column]), b = std::stod(expected[row][column]);
      EXPECT_LE(std::abs(a - b), std::max(1.0, 0.001 * b)) << expected[0][column] << " of row " << row;
    }
  }
  // The raster backend cannot bend its projection: it refuses, naming the file and the backends that take it.
  const auto refused = score("egl");
  expect_one_line_error(refused, {"wide_plumb_bob_ros2.yaml", "distortion_model", "plumb_bob", "embree", "egl-compute"});
  EXPECT_EQ(refused.out, "");
}

TEST(Cli, ConvertWritesASceneAsAnOctomapThatScoresTheSameWithItsLandmarks) {
  CliFolder folder;
  const std::string map = folder.file("room.bt");
  const auto converted = folder.run({"convert", kRoom, "--out", map});
  ASSERT_EQ(converted.status, 0) << converted.err;
  EXPECT_NE(converted.out.find("landmark"), std::string::npos) << converted.out;
  EXPECT_EQ(converted.err, "");  // liboctomap's own " done." is held back
  const auto from_scene = folder.run({"score", "--world", kRoom, "--camera", kCamera, "--poses", kPosesCsv});
  const auto from_map = folder.run({"score", "--world", map, "--camera", kCamera, "--poses", kPosesCsv});
  ASSERT_EQ(from_map.status, 0) << from_map.err;
  EXPECT_EQ(from_map.out, from_scene.out);
  std::uint64_t landmark_px = 0;  // column 4 of the score CSV
  for (const auto& row : parse_csv(from_scene.out))
    if (row.size() > 4 && row[0] != "index") landmark_px += std::stoull(row[4]);
  EXPECT_GT(landmark_px, 0u) << "the room's object must be in view";

  const auto bad = folder.run({"convert", kRoom, "--out", folder.file("room.pcd")});
  expect_one_line_error(bad, {"--out", ".bt (binary)"});
  EXPECT_FALSE(fs::exists(folder.file("room.pcd")));
}

TEST(Cli, RenderWritesThePngs) {
  CliFolder folder;
  const auto view = folder.file("view.png"), depth = folder.file("depth.png"), labels = folder.file("labels.png");
  const auto run = folder.run({"render", "--world", kRoom, "--camera", kCamera, "--pose", "1,2,1.3,0,15", "--out",
                               view, "--depth", depth, "--labels", labels});
  ASSERT_EQ(run.status, 0) << run.err;
  const auto view_png = vantage::test::read_png(view);
  const auto depth_png = vantage::test::read_png(depth);
  const auto labels_png = vantage::test::read_png(labels);
  ASSERT_TRUE(view_png.ok && depth_png.ok && labels_png.ok);
  EXPECT_GE(view_png.width, 160);
  EXPECT_GT(view_png.height, 120);  // view plus legend
  EXPECT_EQ(depth_png.width, 160);
  EXPECT_EQ(depth_png.height, 120);
  EXPECT_EQ(depth_png.bit_depth, 16);
  EXPECT_EQ(labels_png.width, 160);
  EXPECT_EQ(labels_png.height, 120);
  // From (1, 2, 1.3) looking along +x, 15° down, the ray of pixel (80, 60) has world direction
  // forward + (0.5/140)(right + down) with forward = (cos 15°, 0, −sin 15°), right = (0, −1, 0),
  // down = (−sin 15°, 0, −cos 15°). It meets the west face of the large obstacle (x = 3.8, a voxel face at 5 cm;
  // y in [1.25, 2.75], z in [0.05, 1.25]) at depth t = 2.8 / (cos 15° − (0.5/140) sin 15°) = 2.90155 m, where
  // z = 1.3 − t (sin 15° + (0.5/140) cos 15°) = 0.539 and y = 2 − t·0.5/140 = 1.990: inside the face.
  const double degree = 3.14159265358979323846 / 180.0, offset = 0.5 / 140.0;
  const double expected_depth_m = 2.8 / (std::cos(15 * degree) - offset * std::sin(15 * degree));
  EXPECT_EQ(labels_png.sample(80, 60, 0), 2u);  // occupied
  EXPECT_NEAR(double(depth_png.sample(80, 60, 0)), expected_depth_m * 1000.0, 2.0);
}

TEST(Cli, RenderWritesTheGreyImage) {
  CliFolder folder;
  const auto view = folder.file("view.png"), grey = folder.file("grey.png");
  const auto run = folder.run({"render", "--world", kRoom, "--camera", kCamera, "--pose", "1,2,1.3,0,15", "--out",
                               view, "--grey", grey});
  ASSERT_EQ(run.status, 0) << run.err;
  const auto grey_png = vantage::test::read_png(grey);
  ASSERT_TRUE(grey_png.ok);
  EXPECT_EQ(grey_png.width, 160);
  EXPECT_EQ(grey_png.height, 120);
  EXPECT_EQ(grey_png.bit_depth, 8);
  EXPECT_EQ(grey_png.colour_type, PNG_COLOR_TYPE_GRAY);
  // Pixel (80, 60) sees the west face of the large obstacle at the point worked out in RenderWritesThePngs.
  // Its grey is the texture there averaged over the pixel's footprint: the longer side of the patch between the
  // points the neighbouring pixels' rays meet (the same worked-out intersection at i ± h, j ± h).
  const double degree = 3.14159265358979323846 / 180.0;
  const auto on_face = [&](double i, double j) {
    const double across = (i - 79.5) / 140.0, down = (j - 59.5) / 140.0;
    const double t = 2.8 / (std::cos(15 * degree) - down * std::sin(15 * degree));
    return Eigen::Vector3d(3.8, 2 - t * across, 1.3 - t * (std::sin(15 * degree) + down * std::cos(15 * degree)));
  };
  const Eigen::Vector3d point = on_face(80, 60);
  const double h = 1e-3;
  const double footprint =
      std::max((on_face(80 + h, 60) - on_face(80 - h, 60)).norm(), (on_face(80, 60 + h) - on_face(80, 60 - h)).norm()) / (2 * h);
  EXPECT_NEAR(footprint, 0.0214, 0.0002);  // ≈ t / f / cos 15°, worked by hand
  EXPECT_LE(std::abs(int(grey_png.sample(80, 60, 0)) - int(vantage::noise_grey(point, vantage::Face::neg_x, footprint))), 1);
  // Textured: many levels, not a few constants.
  std::vector<bool> seen(256, false);
  for (int y = 0; y < grey_png.height; ++y)
    for (int x = 0; x < grey_png.width; ++x) seen[grey_png.sample(x, y, 0)] = true;
  EXPECT_GT(std::count(seen.begin(), seen.end(), true), 100);

  expect_one_line_error(folder.run({"render", "--world", kRoom, "--camera", kCamera, "--pose", "1,2,1.3,0,15",
                                    "--out", view, "--grey", folder.file("grey.pgm")}),
                        {"--grey", "grey.pgm", ".png"});
  expect_one_line_error(folder.run({"render", "--world", kRoom, "--camera", kCamera, "--pose", "1,2,1.3,0,15",
                                    "--out", view, "--grey", view}),
                        {"--grey", "other than --out's"});
}

TEST(Cli, SearchRejectsBadOptionsWithExit2AndNoOutput) {
  CliFolder folder;
  const std::string robot = kSource + "/robots/hrp2.yaml", out = folder.file("search");
  const std::vector<std::string> common{"search", "--scene", kRoom, "--robot", robot, "--out", out};
  auto with = [&](std::initializer_list<std::string> extra) {
    std::vector<std::string> arguments = common;
    arguments.insert(arguments.end(), extra);
    return arguments;
  };
  // Flags name themselves, the parameter, the value and the rule.
  expect_one_line_error(folder.run(with({"--false-rate", "1.5"})), {"--false-rate", "field 'false_rate'", "value '1.5'", "[0, 1]"});
  expect_one_line_error(folder.run(with({"--lambda-mc", "-1"})), {"field 'lambda_mc'", "value '-1'", ">= 0"});
  expect_one_line_error(folder.run(with({"--translation-window", "2"})), {"field 'translation_window'", "value '2'", "odd"});
  expect_one_line_error(folder.run(with({"--seed", "-1"})), {"field 'seed'", "value '-1'"});
  expect_one_line_error(folder.run(with({"--xy-step", "1e-6"})), {"field 'xy_step'", "value '1e-6'"});
  expect_one_line_error(folder.run(with({"--keep-going=maybe"})), {"field 'keep_going'", "true or false"});
  // Found by the planner once the scene is known, still attributed to the flag that set the value.
  expect_one_line_error(folder.run(with({"--start-x", "9", "--start-y", "2"})),
                        {"--start-x", "field 'start_x'", "value '9'", "inside the scene bounds"});
  expect_one_line_error(folder.run(with({"--start-y", "9"})), {"--start-y", "field 'start_y'", "value '9'"});
  expect_one_line_error(folder.run(with({"--start-tilt-deg", "80"})), {"--start-tilt-deg", "field 'start_tilt_deg'", "limits"});
  // A parameter file: file, line, parameter, value, rule; unknown keys list what may stand there.
  const std::string bad = folder.write("bad.yaml", "lambda_dp: 10\nmax_views: 0\n");
  expect_one_line_error(folder.run(with({"--parameters", bad})), {bad + ":2", "field 'max_views'", "value '0'"});
  const std::string unknown = folder.write("unknown.yaml", "lamda_dp: 10\n");
  expect_one_line_error(folder.run(with({"--parameters", unknown})), {unknown + ":1", "field 'lamda_dp'", "lambda_dp"});
  const std::string twice = folder.write("twice.yaml", "lambda_dp: 10\nlambda_dp: 20\n");
  expect_one_line_error(folder.run(with({"--parameters", twice})), {twice + ":2", "each key at most once"});
  expect_one_line_error(folder.run(with({"--backend", "vulkan"})), {"--backend", "vulkan"});
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, SearchHelpListsEveryParameterWithUnitRuleAndDefault) {
  CliFolder folder;
  const CliRun help = folder.run({"search", "--help"});
  EXPECT_EQ(help.status, 0) << help.err;
  for (const char* needle : {"--lambda-mc", "--xy-step", "a number in [0.02, 2] (m)", "--start-yaw-deg", "[-360, 360] (deg)",
                             "an odd integer", "--parameters", "--backend", "--threads", "--keep-going"})
    EXPECT_NE(help.out.find(needle), std::string::npos) << needle << " in\n" << help.out;
  const CliRun model = folder.run({"model", "--help"});
  EXPECT_EQ(model.status, 0) << model.err;
  for (const char* needle : {"--objective.lambda-n", "--newuoa.rho-beg", "--stop.max-views", "--strategy",
                             "newuoa | circle | random", "--objective.tilt-min-deg", "modelling/default.yaml"})
    EXPECT_NE(model.out.find(needle), std::string::npos) << needle << " in\n" << model.out;
}

TEST(Cli, SearchWritesRunJsonWithEveryParameterAndTheOutcome) {
  CliFolder folder;
  const std::string out = folder.file("search");
  const std::string file = folder.write("p.yaml", "lambda_mc: 2.5\nmax_views: 2\n");
  const CliRun run = folder.run({"search", "--scene", kRoom, "--robot", kSource + "/robots/hrp2.yaml", "--out", out,
                                 "--parameters", file, "--max-views", "3", "--keep-going"});
  ASSERT_EQ(run.status, 0) << run.err;
  const nlohmann::json record = nlohmann::json::parse(read_text(fs::path(out) / "run.json"));
  EXPECT_EQ(record.at("format"), "vantage-run/1");
  EXPECT_EQ(record.at("command"), "search");
  EXPECT_EQ(record.at("backend").at("name"), "embree");
  // The file's value where no flag overrides it, the flag's where one does, the default elsewhere.
  EXPECT_EQ(record.at("parameters").at("lambda_mc").get<double>(), 2.5);
  EXPECT_EQ(record.at("parameters").at("max_views").get<int>(), 3);
  EXPECT_EQ(record.at("parameters").at("lambda_dp").get<double>(), 1000.0);
  EXPECT_EQ(record.at("parameters").at("keep_going").get<bool>(), true);
  EXPECT_EQ(record.at("views").size(), 3u);  // keep going: all three views
  EXPECT_EQ(record.at("outcome").at("views").get<int>(), 3);
  EXPECT_TRUE(record.at("outcome").at("truth").contains("found_at_truth"));
  EXPECT_EQ(parse_csv(read_text(fs::path(out) / "views.csv")).size(), 4u);  // header + 3 views
  // The revision is the checkout's commit at build time (looked up at every build, "-dirty" with uncommitted
  // changes), asked of git here independently.
  const std::string head_file = folder.file("head.txt");
  const std::string git = "git -C '" + kSource + "' rev-parse --short=7 HEAD > '" + head_file + "' 2>/dev/null";
  if (std::system(git.c_str()) == 0) {
    std::string head = read_text(head_file);
    head.erase(head.find_last_not_of("\n") + 1);
    ASSERT_TRUE(record.at("git_revision").is_string()) << record.at("git_revision");
    EXPECT_EQ(record.at("git_revision").get<std::string>().substr(0, head.size()), head)
        << "the binary was built at another commit than the checkout's HEAD: build again before testing";
  }
}

TEST(Cli, SearchInAGeneratedRoomWritesTheRoomItSearched) {
  CliFolder folder;
  const std::string robot = kSource + "/robots/hrp2.yaml", out = folder.file("search");
  expect_one_line_error(folder.run({"search", "--scene", "generated:two", "--robot", robot, "--out", out}),
                        {"--scene", "field 'scene'", "value 'generated:two'", "decimal"});
  EXPECT_FALSE(fs::exists(out));
  const CliRun run = folder.run({"search", "--scene", "generated:3", "--robot", robot, "--out", out, "--max-views", "1"});
  ASSERT_EQ(run.status, 0) << run.err;
  // The room written beside the results is the one searched: searching it as a file gives the same first view.
  const std::string again = folder.file("again");
  const CliRun rerun = folder.run({"search", "--scene", (fs::path(out) / "scene.yaml").string(), "--robot", robot,
                                   "--out", again, "--max-views", "1"});
  ASSERT_EQ(rerun.status, 0) << rerun.err;
  EXPECT_EQ(read_text(fs::path(out) / "views.csv"), read_text(fs::path(again) / "views.csv"));
  EXPECT_EQ(nlohmann::json::parse(read_text(fs::path(out) / "run.json")).at("inputs").at("scene"), "generated:3");
}

TEST(Cli, AnOutputThatIsAnInputOrAnotherOutputIsRefusedAndTheInputKept) {
  CliFolder folder;
  const std::string poses = folder.write("poses.csv", read_text(kPosesCsv));
  const CliRun score = folder.run({"score", "--world", kRoom, "--camera", kCamera, "--poses", poses, "--out", poses});
  expect_one_line_error(score, {"--out", "the input --poses"});
  EXPECT_EQ(read_text(poses), read_text(kPosesCsv));  // untouched
  // The same file by another name.
  const CliRun dotted = folder.run({"score", "--world", kRoom, "--camera", kCamera, "--poses", poses, "--out",
                                    fs::path(poses).parent_path().string() + "/./poses.csv"});
  expect_one_line_error(dotted, {"--out", "the input --poses"});
  const std::string both = folder.file("b.json");
  expect_one_line_error(folder.run({"bench", "--world", kRoom, "--poses", "4", "--out", both, "--csv", both}),
                        {"--csv", "other than --out's"});
  EXPECT_FALSE(fs::exists(both));
  const std::string png = folder.file("v.png");
  expect_one_line_error(folder.run({"render", "--world", kRoom, "--camera", kCamera, "--pose", "1,2,1.3,0,0", "--out", png,
                                    "--labels", png}),
                        {"--labels", "other than --out's"});
  EXPECT_FALSE(fs::exists(png));
}

// Issue 19: a world or camera too big for the memory budget is refused with the estimate and the limit (exit 2,
// no output), on every command that loads one; a malformed --max-memory is refused like any other option.
TEST(Cli, AWorldOrCameraOverMaxMemoryIsRefusedWithTheEstimateAndTheLimit) {
  CliFolder folder;
  // 1024^3 voxels at 1 cm: a 48 MiB brick table (2^21 bricks of 24 bytes), over a 16 MiB limit.
  const std::string scene = folder.write("big.yaml", "resolution: 0.01\nbounds: {min: [0, 0, 0], max: [10.24, 10.24, 10.24]}\n"
                                                      "objects: []\n");
  const std::string out = folder.file("counts.csv");
  const CliRun score = folder.run({"score", "--world", scene, "--camera", kCamera, "--poses", kPosesCsv, "--out", out,
                                   "--max-memory", "16M"});
  // The scene reader puts the blame on its bounds (line 2).
  expect_one_line_error(score, {scene + ":2", "field 'bounds'", "48.0 MiB", "at most 16.0 MiB", "--max-memory 16M"});
  EXPECT_FALSE(fs::exists(out));
  expect_one_line_error(folder.run({"render", "--world", scene, "--camera", kCamera, "--pose", "1,2,1.3,0,0", "--out",
                                    folder.file("v.png"), "--max-memory", "16M"}),
                        {scene + ":2", "at most 16.0 MiB"});
  // 16384 x 16384 pixels: embree's rays of a pinhole take 16 bytes a pixel (a double norm and the safe depth range
  // as two floats), 4 GiB.
  const std::string camera = folder.write("huge.yaml", "image_width: 16384\nimage_height: 16384\n"
                                                       "camera_matrix: {rows: 3, cols: 3, data: [8000, 0, 8192, 0, 8000, "
                                                       "8192, 0, 0, 1]}\n");
  expect_one_line_error(folder.run({"score", "--world", kRoom, "--camera", camera, "--poses", kPosesCsv, "--out", out,
                                    "--backend", "embree", "--max-memory", "1G"}),
                        {"field 'memory'", "4.00 GiB", "16384 x 16384"});
  EXPECT_FALSE(fs::exists(out));
  expect_one_line_error(folder.run({"score", "--world", kRoom, "--camera", kCamera, "--poses", kPosesCsv,
                                    "--max-memory", "lots"}),
                        {"--max-memory", "'lots'"});
}

// Issue 19, backends under faults: with the address space cut to amounts from "the libraries barely load" to
// "enough", the run either scores or ends in one line that says what failed (out of memory, or the backend named
// with what it was doing: an Embree device it could not create, a thread it could not start), exit status 1, and no
// output; never a signal. The GL backends are left out: Mesa's llvmpipe itself crashes inside eglCreateContext
// when its allocations fail (seen at 600 MB here), which no caller can catch.
TEST(Cli, ABackendThatRunsOutOfMemoryEndsInOneLineNamingItNeverASignal) {
  CliFolder folder;
  // Below some limit the shared libraries cannot even be loaded (a loader error, or a library's static
  // initialiser that dies of bad_alloc before main): start from the least limit at which `vantage --version` runs.
  long least_kb = 200000;
  while (least_kb < 2000000 && folder.run({"--version"}, {}, least_kb).status != 0) least_kb += 25000;
  ASSERT_LT(least_kb, 2000000) << "vantage --version never ran";
  for (const std::string backend : {"embree", "reference"}) {
    int failed = 0, scored = 0;
    for (long kb = least_kb; kb <= least_kb + 400000; kb += 25000) {
      const std::string out = folder.file("counts.csv");
      const CliRun run = folder.run({"score", "--world", "generated:1", "--camera", kCamera, "--poses", kPosesCsv,
                                     "--backend", backend, "--threads", "2", "--out", out},
                                    {}, kb);
      ASSERT_TRUE(run.status == 0 || run.status == 1) << backend << " at " << kb << " KB: " << run.status << run.err;
      if (run.status == 0) {
        ++scored;
        EXPECT_TRUE(fs::exists(out));
        fs::remove(out);
        continue;
      }
      ++failed;
      const auto lines = run.err_lines();
      ASSERT_EQ(lines.size(), 1u) << run.err;
      const bool says_what = lines[0].find("out of memory") != std::string::npos ||
                             lines[0].find("backend '" + backend + "' failed while") != std::string::npos;
      EXPECT_TRUE(says_what) << backend << " at " << kb << " KB: " << lines[0];
      EXPECT_EQ(lines[0].find("internal:"), std::string::npos) << lines[0];
      EXPECT_FALSE(fs::exists(out)) << "no output after a failure";
    }
    EXPECT_GT(failed, 0) << backend << ": the limits should provoke failures";
    EXPECT_GT(scored, 0) << backend << ": the largest limit should be enough";
  }
}

TEST(Cli, InfoListsBackends) {
  CliFolder folder;
  const auto run = folder.run({"info"});
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("embree"), std::string::npos);
  EXPECT_NE(run.out.find("reference"), std::string::npos);
  EXPECT_NE(run.out.find("threads"), std::string::npos);
}

// vantage_engine_bench (built beside `vantage`) is `info` and `bench` alone, for the GPU bundle: it must describe the
// same backends as `vantage info`, write the same benchmark JSON, and keep the error policy (one line, status 2).
TEST(Cli, EngineBenchIsInfoAndBenchOfVantageAlone) {
  CliFolder folder;
  const std::string program = (fs::path(VANTAGE_CLI_PATH).parent_path() / "vantage_engine_bench").string();
  const auto backend_lines = [](const std::string& info) {  // the lines between "backends:" and "libraries:"
    const std::size_t from = info.find("backends:"), to = info.find("libraries:");
    return from == std::string::npos || to == std::string::npos ? std::string() : info.substr(from, to - from);
  };
  const CliRun vantage_info = folder.run({"info"}), engine_info = folder.run_program(program, {"info"});
  ASSERT_EQ(engine_info.status, 0) << engine_info.err;
  ASSERT_FALSE(backend_lines(vantage_info.out).empty()) << vantage_info.out;
  EXPECT_EQ(backend_lines(engine_info.out), backend_lines(vantage_info.out));

  const auto bench_into = [&](const std::string& json) {
    return std::vector<std::string>{"bench", "--world", kRoom, "--backends", "reference", "--sizes", "16x12", "--batches",
                                    "1", "--poses", "4", "--repeats", "1", "--target-s", "0.01", "--out", folder.file(json)};
  };
  const CliRun bench = folder.run_program(program, bench_into("engine.json"));
  ASSERT_EQ(bench.status, 0) << bench.err;
  const CliRun reference = folder.run(bench_into("vantage.json"));
  ASSERT_EQ(reference.status, 0) << reference.err;
  const auto cells = [&](const std::string& name) {
    const auto json = nlohmann::json::parse(read_text(folder.file(name)));
    return std::pair(json.at("cells").size(), json.at("cells").at(0).at("views").get<long>() > 0);
  };
  EXPECT_EQ(cells("engine.json"), cells("vantage.json"));

  const CliRun bad = folder.run_program(program, {"bench", "--sizes", "0x12"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err.rfind("vantage: error: ", 0), 0u) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_EQ(folder.run_program(program, {"score"}).status, 2);  // not one of its subcommands
}

// ---- bad input, end to end ----

TEST(Cli, NanPoseFails) {
  CliFolder folder;
  const auto poses = folder.write("nan_poses.csv", "x,y,z,pan_deg,tilt_deg\n1,2,1.3,0,15\n1,nan,1.3,0,15\n");
  const auto out = folder.file("scores.csv");
  const auto run = folder.run({"score", "--world", kRoom, "--camera", kCamera, "--poses", poses, "--out", out});
  expect_one_line_error(run, {"nan_poses.csv:3", "'y'", "nan"});
  EXPECT_TRUE(folder.outputs({poses}).empty());
}

TEST(Cli, NonUnitQuaternionFails) {
  CliFolder folder;
  const auto out = folder.file("view.png");
  const auto run = folder.run({"render", "--world", kRoom, "--camera", kCamera, "--pose", "1,2,1.3,0.5,0.5,0.5,0.6",
                               "--out", out});
  expect_one_line_error(run, {"--pose", "qw,qx,qy,qz"});
  EXPECT_TRUE(folder.outputs().empty());
}

TEST(Cli, BadCameraFails) {
  CliFolder folder;
  const auto camera = folder.write("bad_fx.yaml", "image_width: 160\nimage_height: 120\ncamera_matrix: "
                                                  "{rows: 3, cols: 3, data: [0, 0, 79.5, 0, 140, 59.5, 0, 0, 1]}\n");
  const auto out = folder.file("scores.json");
  const auto run = folder.run({"score", "--world", kRoom, "--camera", camera, "--poses", kPosesCsv, "--out", out});
  expect_one_line_error(run, {"bad_fx.yaml:3", "fx"});
  EXPECT_TRUE(folder.outputs({camera}).empty());
}

TEST(Cli, MissingAndUnknownWorldFails) {
  CliFolder folder;
  const auto out = folder.file("scores.csv");
  const auto unknown = folder.write("world.obj", "o nothing\n");
  expect_one_line_error(folder.run({"score", "--world", unknown, "--camera", kCamera, "--poses", kPosesCsv, "--out",
                                    out}),
                        {"world.obj", "extension"});
  const auto missing = folder.file("no_such_world.yaml");
  expect_one_line_error(folder.run({"score", "--world", missing, "--camera", kCamera, "--poses", kPosesCsv, "--out",
                                    out}),
                        {"no_such_world.yaml"});
  EXPECT_TRUE(folder.outputs({unknown}).empty());
}

TEST(Cli, BadOptionsFail) {
  CliFolder folder;
  const std::vector<std::string> base = {"score", "--world", kRoom, "--camera", kCamera, "--poses", kPosesCsv};
  auto with = [&](std::initializer_list<std::string> extra, const std::string& out = "scores.csv") {
    auto arguments = base;
    arguments.insert(arguments.end(), extra);
    arguments.insert(arguments.end(), {"--out", folder.file(out)});
    return arguments;
  };
  expect_one_line_error(folder.run(with({"--backend", "vulkan"})), {"--backend", "vulkan"});
  expect_one_line_error(folder.run(with({"--range-weighting", "cubic"})), {"--range-weighting", "cubic"});
  expect_one_line_error(folder.run(with({"--bounds", "0,0,0,1,1"})), {"--bounds"});
  expect_one_line_error(folder.run(with({"--threads", "-3"})), {"threads", "-3"});
  expect_one_line_error(folder.run({"score", "--world", kRoom, "--camera", kCamera}), {"--poses"});
  expect_one_line_error(folder.run(with({}, "scores.txt")), {"scores.txt"});
  expect_one_line_error(folder.run(with({"--landmark-min-px", "-1"})), {"--landmark-min-px"});
  EXPECT_TRUE(folder.outputs().empty());
}

TEST(Cli, GaussianWeightingNeedsFiniteMaxRange) {
  CliFolder folder;
  const auto camera = folder.write("unlimited.yaml", "image_width: 160\nimage_height: 120\ncamera_matrix: "
                                                     "{rows: 3, cols: 3, data: [140, 0, 79.5, 0, 140, 59.5, 0, 0, 1]}\n"
                                                     "vantage: {max_range: .inf}\n");
  const auto out = folder.file("scores.csv");
  const auto run = folder.run({"score", "--world", kRoom, "--camera", camera, "--poses", kPosesCsv, "--out", out,
                               "--range-weighting", "gaussian"});
  expect_one_line_error(run, {"unlimited.yaml", "max_range"});
  EXPECT_TRUE(folder.outputs({camera}).empty());
}

TEST(Cli, RenderFailureLeavesNoneOfItsFiles) {
  CliFolder folder;
  // The depth image cannot be written (no such folder), so the view must not appear either.
  const auto view = folder.file("view.png");
  const auto depth = folder.file("missing_folder/depth.png");
  const auto run = folder.run({"render", "--world", kRoom, "--camera", kCamera, "--pose", "1,2,1.3,0,15", "--out",
                               view, "--depth", depth});
  expect_one_line_error(run, {"depth.png"});
  EXPECT_TRUE(folder.outputs().empty());
}

// --egl-device and --require-gpu reach the EGL context: a device that does not exist and a negative number are
// refused on one line with exit 2; --require-gpu either runs (a GPU renderer) or says the software renderer was
// refused, and leaves no output file.
TEST(Cli, GlDeviceOptionsAreHonouredOrRefusedOnOneLine) {
  CliFolder folder;
  const auto out = folder.file("scores.csv");
  auto with = [&](std::initializer_list<std::string> extra) {
    std::vector<std::string> arguments = {"score", "--world", kRoom, "--camera", kCamera, "--poses", kPosesCsv,
                                          "--backend", "egl-compute", "--out", out};
    arguments.insert(arguments.end(), extra);
    return arguments;
  };
  const CliRun plain = folder.run(with({}));
  if (plain.status != 0) VANTAGE_SKIP_UNAVAILABLE() << "no EGL context here: " << plain.err;
  fs::remove(out);
  expect_one_line_error(folder.run(with({"--egl-device", "57"})), {"EGL device 57"});
  expect_one_line_error(folder.run(with({"--egl-device", "-1"})), {"--egl-device", "-1"});
  EXPECT_TRUE(folder.outputs().empty());
  const CliRun gpu_only = folder.run(with({"--require-gpu"}));
  if (gpu_only.status != 0) {
    expect_one_line_error(gpu_only, {"GPU required"});
    EXPECT_TRUE(folder.outputs().empty());
  }
}

TEST(Cli, GlEnvironmentGivesTheDefaultsParsedStrictlyAndFlagsWin) {
  CliFolder folder;
  const auto out = folder.file("scores.csv");
  auto with = [&](const std::string& backend, std::initializer_list<std::string> extra = {}) {
    std::vector<std::string> arguments = {"score", "--world", kRoom, "--camera", kCamera, "--poses", kPosesCsv,
                                          "--backend", backend, "--out", out};
    arguments.insert(arguments.end(), extra);
    return arguments;
  };
  // Malformed variables are refused whichever backend runs: they would be silently ignored otherwise.
  expect_one_line_error(folder.run(with("embree"), {"VANTAGE_REQUIRE_GPU=yes"}), {"VANTAGE_REQUIRE_GPU", "'yes'", "0"});
  expect_one_line_error(folder.run(with("embree"), {"VANTAGE_REQUIRE_GPU="}), {"VANTAGE_REQUIRE_GPU", "''"});
  expect_one_line_error(folder.run(with("embree"), {"VANTAGE_EGL_DEVICE=1x"}), {"VANTAGE_EGL_DEVICE", "'1x'"});
  expect_one_line_error(folder.run(with("embree"), {"VANTAGE_EGL_DEVICE=-2"}), {"VANTAGE_EGL_DEVICE", "'-2'"});
  expect_one_line_error(folder.run({"info"}, {"VANTAGE_EGL_DEVICE=one"}), {"VANTAGE_EGL_DEVICE", "'one'"});
  EXPECT_TRUE(folder.outputs().empty());
  ASSERT_EQ(folder.run(with("embree"), {"VANTAGE_REQUIRE_GPU=0", "VANTAGE_EGL_DEVICE=3"}).status, 0);
  fs::remove(out);

  const CliRun plain = folder.run(with("egl-compute"), {"VANTAGE_REQUIRE_GPU=0"});
  if (plain.status != 0) VANTAGE_SKIP_UNAVAILABLE() << "no EGL context here: " << plain.err;
  fs::remove(out);
  // The variable is the default of the command and of `vantage info`...
  expect_one_line_error(folder.run(with("egl-compute"), {"VANTAGE_EGL_DEVICE=57"}), {"EGL device 57"});
  const CliRun info = folder.run({"info"}, {"VANTAGE_EGL_DEVICE=57"});
  EXPECT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("egl-compute: unavailable"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("EGL device 57"), std::string::npos) << info.out;
  EXPECT_TRUE(folder.outputs().empty());
  // ... and a flag given on the command line wins over it.
  const CliRun software = folder.run(with("egl-compute"), {"VANTAGE_REQUIRE_GPU=1"});
  if (software.status != 0) {  // a software renderer: refused by the variable, allowed by the flag
    expect_one_line_error(software, {"GPU required"});
    const CliRun allowed = folder.run(with("egl-compute", {"--require-gpu=0"}), {"VANTAGE_REQUIRE_GPU=1"});
    EXPECT_EQ(allowed.status, 0) << allowed.err;
  }
}

// ----------------------------------------------------------------------------------------------------------
// `vantage calibrate` on opencv-doc's sample stereo pairs (left01.jpg ... right14.jpg, no 10; 9x6 corners).

const std::string kStereoSamples = "/usr/share/doc/opencv-doc/examples/data";

::testing::AssertionResult stereo_samples_installed() {
  if (fs::exists(kStereoSamples + "/left01.jpg") && fs::exists(kStereoSamples + "/right14.jpg"))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "OpenCV's sample stereo images are missing from " << kStereoSamples
                                       << ": install opencv-doc (scripts/setup.sh does)";
}

TEST(Cli, CalibrateWritesACameraFileAndRectifiedPairs) {
  ASSERT_TRUE(stereo_samples_installed());
  CliFolder folder;
  const auto out = folder.file("stereo.yaml"), images = folder.file("rectified");
  const auto run = folder.run({"calibrate", "--left", kStereoSamples + "/left[0-9]*.jpg", "--right",
                               kStereoSamples + "/right[0-9]*.jpg", "--board", "9x6", "--square", "0.025", "--out",
                               out, "--images", images});
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_TRUE(run.err.empty()) << run.err;
  const std::vector<std::string> expected_lines = {
      "pair left01.jpg + right01.jpg: ", "pair left14.jpg + right14.jpg: ", "pairs used: 13 of 13",
      "rms reprojection error: ", "baseline: ", "median |vertical disparity| after rectification: ", "wrote " + out};
  for (const std::string& line : expected_lines)
    EXPECT_NE(run.out.find(line), std::string::npos) << line << " in:\n" << run.out;
  ASSERT_TRUE(fs::exists(out));
  std::size_t pngs = 0;
  for (const auto& entry : fs::directory_iterator(images)) {
    const auto png = vantage::test::read_png(entry.path().string());
    ASSERT_TRUE(png.ok) << entry.path();
    EXPECT_EQ(png.width, 2 * 640);  // side by side
    EXPECT_EQ(png.height, 480);
    ++pngs;
  }
  EXPECT_EQ(pngs, 13u);
  EXPECT_TRUE(fs::exists(images + "/rectified_01_left01.png"));

  // The file is a camera for every command: render sees through the rectified left camera, at its size.
  const auto view = folder.file("depth.png");
  const auto render = folder.run({"render", "--world", kRoom, "--camera", out, "--pose", "1,2,1.3,0,15", "--out",
                                  folder.file("view.png"), "--depth", view});
  ASSERT_EQ(render.status, 0) << render.err;
  const auto depth = vantage::test::read_png(view);
  ASSERT_TRUE(depth.ok);
  EXPECT_EQ(depth.width, 640);
  EXPECT_EQ(depth.height, 480);
}

TEST(Cli, CalibrateBadInputsFailOnOneLine) {
  ASSERT_TRUE(stereo_samples_installed());
  CliFolder folder;
  // Three sample pairs in folders of their own, so that files can be added and taken away.
  const auto left_dir = folder.file("left"), right_dir = folder.file("right");
  fs::create_directories(left_dir);
  fs::create_directories(right_dir);
  for (const char* number : {"01", "02", "03"}) {
    fs::copy_file(kStereoSamples + "/left" + number + ".jpg", left_dir + "/left" + number + ".jpg");
    fs::copy_file(kStereoSamples + "/right" + number + ".jpg", right_dir + "/right" + number + ".jpg");
  }
  const auto out = folder.file("stereo.yaml");
  const auto calibrate = [&](const std::string& left, const std::string& right, const std::string& board = "9x6") {
    return folder.run({"calibrate", "--left", left, "--right", right, "--board", board, "--square", "0.025", "--out",
                       out, "--images", folder.file("images")});
  };
  const std::string lefts = left_dir + "/*.jpg", rights = right_dir + "/*.jpg";

  expect_one_line_error(calibrate(left_dir + "/none*.jpg", rights), {"--left", "none*.jpg", "matches"});
  // The 7x5 corners of a 9x6 board are not a 7x5 board: never found, and the board size is named.
  expect_one_line_error(calibrate(lefts, rights, "7x5"), {"--board", "'7x5'", "found in none of the 3"});
  expect_one_line_error(calibrate(lefts, rights, "9by6"), {"--board", "'9by6'"});

  fs::copy_file(left_dir + "/left03.jpg", left_dir + "/left04.jpg");
  expect_one_line_error(calibrate(lefts, rights), {"--right", "'3 images'", "4 images"});
  fs::remove(left_dir + "/left04.jpg");

  // An unreadable image (garbage bytes named .jpg) and a right image of another size, each named by its path.
  const auto right02 = right_dir + "/right02.jpg";
  fs::rename(right02, folder.file("right02.jpg.saved"));
  std::ofstream(right02, std::ios::binary) << "not a JPEG at all";
  expect_one_line_error(calibrate(lefts, rights), {right02, "'image'", "decode"});
  cv::Mat small;
  cv::resize(cv::imread(folder.file("right02.jpg.saved"), cv::IMREAD_GRAYSCALE), small, cv::Size(320, 240));
  ASSERT_TRUE(cv::imwrite(right02, small, {cv::IMWRITE_JPEG_QUALITY, 95}));
  expect_one_line_error(calibrate(lefts, rights), {right02, "'320x240'", "640x480"});
  // Blank images: no board anywhere.
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(255));
  for (const char* number : {"01", "02", "03"}) {
    ASSERT_TRUE(cv::imwrite(left_dir + "/left" + number + ".jpg", blank));
    ASSERT_TRUE(cv::imwrite(right_dir + "/right" + number + ".jpg", blank));
  }
  expect_one_line_error(calibrate(lefts, rights), {"--board", "'9x6'", "found in none"});

  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(folder.file("images")));
}

}  // namespace
