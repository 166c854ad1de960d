// `vantage score`: counts per pose, as CSV or JSON.
#include "cli/commands.h"
#include "cli/common.h"
#include "cli/chunk_log.h"
#include "cli/count_wire.h"
#include "cli/mpi_scoring.h"
#include "cli/progress.h"

#include "engine/camera_io.h"
#include "engine/image_io.h"
#include "engine/error.h"
#include "engine/world_io.h"
#include "engine/output_file.h"
#include "engine/pose_io.h"
#include "engine/seen_voxels.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sys/stat.h>
#include <unistd.h>

namespace vantage::cli {

namespace {

struct ScoreOptions {
  std::string world, camera, poses, out, bounds, range_weighting = "none", format, rank, render_best, seen;
  BackendChoice backend;
  std::uint32_t landmark_min_px = 1;
  std::size_t greedy = 0;
  bool greedy_given = false;
  bool no_volumetric = false, mpi = false, resume = false, with_poses = false, progress = false;
};

constexpr std::size_t kChunkPoses = kScoreChunkPoses;

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// What names one scoring job for --resume: every input file's bytes (a generated world by its name) and every
// option that changes a count. Threads and the output format do not change a count. (A scene's meshes are read
// through the scene; a changed mesh with an unchanged scene file is not noticed.)
std::uint64_t job_fingerprint(const ScoreOptions& o, const EvaluateOptions& e, const std::string& pose_text) {
  std::uint64_t h = fnv1a("vantage score/1");
  h = fnv1a(pose_text, fnv1a(o.poses, h));
  h = fnv1a(file_bytes(o.camera), fnv1a(o.camera, h));
  h = fnv1a(std::filesystem::is_regular_file(o.world) ? file_bytes(o.world) : o.world, h);
  h = fnv1a(o.seen.empty() ? std::string() : file_bytes(o.seen), fnv1a(o.seen, h));
  const std::string options = o.bounds + "|" + o.backend.name + "|" + std::to_string(int(e.range_weighting)) + "|" +
                              std::to_string(e.landmark_min_px) + "|" + std::to_string(e.volumetric) + "|" +
                              std::to_string(kScoreChunkPoses);
  return fnv1a(options, h);
}

// The resumable log of a batch written to a file and longer than one chunk (a shorter one is redone whole).
std::unique_ptr<ChunkLog> open_chunk_log(const ScoreOptions& o, const EvaluateOptions& e, const std::string& pose_text,
                                         std::size_t poses) {
  if (o.out.empty() || poses <= kScoreChunkPoses) return nullptr;
  auto log = std::make_unique<ChunkLog>(o.out + ".partial", job_fingerprint(o, e, pose_text), o.resume);
  if (log->discarded())
    std::fprintf(stderr, "vantage: note: discarded the partial results of an earlier run in %s (--resume keeps those of "
                 "the same job)\n", log->path().c_str());
  return log;
}

const char* kCsvHeader =
    "index,status,unknown_px,occupied_px,landmark_px,background_px,out_of_range_px,distinct_landmarks,"
    "unknown_voxels,weighted_sum";

// The count columns --rank and --render-best order poses by, each with its value.
struct CountColumn {
  std::string name;
  double (*value)(const ViewCounts&);
};
const std::vector<CountColumn> kCountColumns{
    {"unknown_px", [](const ViewCounts& c) { return double(c.unknown_px); }},
    {"occupied_px", [](const ViewCounts& c) { return double(c.occupied_px); }},
    {"landmark_px", [](const ViewCounts& c) { return double(c.landmark_px); }},
    {"background_px", [](const ViewCounts& c) { return double(c.background_px); }},
    {"out_of_range_px", [](const ViewCounts& c) { return double(c.out_of_range_px); }},
    {"distinct_landmarks", [](const ViewCounts& c) { return double(c.distinct_landmarks); }},
    {"unknown_voxels", [](const ViewCounts& c) { return double(c.unknown_voxels); }},
    {"weighted_sum", [](const ViewCounts& c) { return c.weighted_sum; }}};

// The count column of that name, or nullptr.
const CountColumn* count_column(const std::string& name) {
  for (const CountColumn& column : kCountColumns)
    if (column.name == name) return &column;
  return nullptr;
}

// Row order: the input order, or with a column most first (poses that could not be scored last, ties in input
// order); the index column keeps each row's place in the pose file.
std::vector<std::size_t> row_order(const std::vector<ViewCounts>& results, const CountColumn* column) {
  std::vector<std::size_t> order(results.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (!column) return order;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const bool a_ok = results[a].status == PoseStatus::ok, b_ok = results[b].status == PoseStatus::ok;
    if (a_ok != b_ok) return a_ok;
    return column->value(results[a]) > column->value(results[b]);
  });
  return order;
}

// What a row carries beside the counts: the pose itself (--with-poses) and the pose file's other columns.
struct RowExtras {
  const std::vector<Pose>* poses = nullptr;  // null: no pose columns
  const PoseTable* table = nullptr;          // its extra columns
};

const std::vector<std::string> kPoseColumns{"x", "y", "z", "qw", "qx", "qy", "qz"};

// x, y, z, qw, qx, qy, qz of a pose (qw >= 0), in the order of kPoseColumns.
std::array<double, 7> pose_values(const Pose& pose) {
  Eigen::Quaterniond q(pose.linear());
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d t = pose.translation();
  return {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()};
}

// Refuses extra columns that share a name with an output column or key (there would be two of one name), and
// carried text JSON cannot hold (it must be UTF-8), before any pose is scored.
void check_extra_columns(const PoseTable& table, bool with_poses, bool json, const std::string& source) {
  std::vector<std::string> taken{"index", "status", "landmarks"};
  for (const CountColumn& column : kCountColumns) taken.push_back(column.name);
  if (with_poses) taken.insert(taken.end(), kPoseColumns.begin(), kPoseColumns.end());
  for (const std::string& name : table.extra_columns)
    if (std::find(taken.begin(), taken.end(), name) != taken.end())
      throw InputError(source, table.header_line, "header", name,
                       "column names other than the output's own (index, status, the counts, landmarks" +
                           std::string(with_poses ? ", and the pose columns of --with-poses" : "") + ")");
  if (!json) return;
  for (std::size_t row = 0; row < table.extra_values.size(); ++row)
    for (std::size_t k = 0; k < table.extra_columns.size(); ++k) try {
        (void)nlohmann::json(table.extra_values[row][k]).dump();
      } catch (const nlohmann::json::exception&) {
        throw InputError(source, 0, table.extra_columns[k], "row " + std::to_string(row + 1) + " of the poses",
                         "UTF-8 text, which JSON output can carry");
      }
}

std::string format_csv(const std::vector<ViewCounts>& results, const std::vector<std::size_t>& order,
                       const RowExtras& extras) {
  std::string text = kCsvHeader;
  if (extras.poses)
    for (const std::string& name : kPoseColumns) text += "," + name;
  if (extras.table)
    for (const std::string& name : extras.table->extra_columns) text += "," + name;
  text += "\n";
  for (const std::size_t index : order) {
    const ViewCounts& c = results[index];
    text += std::to_string(index) + "," + to_string(c.status) + "," + std::to_string(c.unknown_px) + "," +
            std::to_string(c.occupied_px) + "," + std::to_string(c.landmark_px) + "," +
            std::to_string(c.background_px) + "," + std::to_string(c.out_of_range_px) + "," +
            std::to_string(c.distinct_landmarks) + "," + std::to_string(c.unknown_voxels) + "," +
            quote_number(c.weighted_sum);
    if (extras.poses)
      for (const double value : pose_values((*extras.poses)[index])) text += "," + quote_number(value);
    if (extras.table)
      for (const std::string& cell : extras.table->extra_values[index]) text += "," + cell;
    text += "\n";
  }
  return text;
}

// The CSV columns, aligned for a person at a terminal.
std::string format_table(const std::vector<ViewCounts>& results, const std::vector<std::size_t>& order,
                         const RowExtras& extras) {
  const std::string csv = format_csv(results, order, extras);
  std::vector<std::vector<std::string>> rows;
  for (std::size_t start = 0; start < csv.size();) {
    const std::size_t end = csv.find('\n', start);
    std::vector<std::string> cells;
    for (std::size_t a = start; a <= end;) {
      const std::size_t b = std::min(csv.find(',', a), end);
      cells.push_back(csv.substr(a, b - a));
      a = b + 1;
    }
    rows.push_back(std::move(cells));
    start = end + 1;
  }
  std::vector<std::size_t> widths(rows.front().size(), 0);
  for (const auto& row : rows)
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  std::string text;
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c) text += "  ";
      // Numbers align right, the status column left.
      const std::string pad(widths[c] - row[c].size(), ' ');
      text += c == 1 ? row[c] + pad : pad + row[c];
    }
    text += "\n";
  }
  return text;
}

std::string format_json(const std::vector<ViewCounts>& results, const std::vector<std::size_t>& order,
                        const RowExtras& extras, const std::string& backend_name,
                        const std::string& backend_description) {
  nlohmann::json poses = nlohmann::json::array();
  for (const std::size_t index : order) {
    const ViewCounts& c = results[index];
    nlohmann::json landmarks = nlohmann::json::object();
    for (const auto& [id, px] : c.landmark_px_by_id) landmarks[std::to_string(id)] = px;
    poses.push_back({{"index", index},
                     {"status", to_string(c.status)},
                     {"unknown_px", c.unknown_px},
                     {"occupied_px", c.occupied_px},
                     {"landmark_px", c.landmark_px},
                     {"background_px", c.background_px},
                     {"out_of_range_px", c.out_of_range_px},
                     {"distinct_landmarks", c.distinct_landmarks},
                     {"unknown_voxels", c.unknown_voxels},
                     {"weighted_sum", c.weighted_sum},
                     {"landmarks", landmarks}});
    if (extras.poses) {
      const std::array<double, 7> values = pose_values((*extras.poses)[index]);
      for (std::size_t k = 0; k < kPoseColumns.size(); ++k) poses.back()[kPoseColumns[k]] = values[k];
    }
    if (extras.table)
      for (std::size_t k = 0; k < extras.table->extra_columns.size(); ++k)
        poses.back()[extras.table->extra_columns[k]] = extras.table->extra_values[index][k];
  }
  nlohmann::json document = {{"backend", {{"name", backend_name}, {"description", backend_description}}},
                             {"poses", poses}};
  return document.dump(2) + "\n";
}

// What the views of the pose file `path` (--seen) see together, by the scorer's backend and options. A pose that
// cannot see is refused (it would silently add nothing), named by its place among the file's poses (counted from
// 0; a CSV's blank lines make its line number uncertain). `poses` gets their number.
SeenVoxels seen_by_views(const std::string& path, const RankScorer& scorer, std::size_t& poses) {
  const PoseText input = read_pose_text(path);
  const PoseTable table = parse_pose_table(input);
  SeenVoxels seen(*scorer.world);
  const std::vector<PoseStatus> status = add_seen(seen, *scorer.evaluator, scorer.camera, table.poses, scorer.options);
  for (std::size_t p = 0; p < status.size(); ++p)
    if (status[p] != PoseStatus::ok)
      throw InputError(input.source, 0, "pose " + std::to_string(p), to_string(status[p]),
                       "a pose that can see (status ok), for --seen");
  poses = table.poses.size();
  return seen;
}

// --greedy: `k` picks of `poses` by `gain` (greedy_views, from the scorer's options, --seen included), a line per
// pick on stderr; `order` gets the picks. Their rows hold their pixel counts and what each adds to the picks before
// it; greedy_views' first round has rated every pose already, so no other pose is scored again.
std::vector<ViewCounts> greedy_rows(const RankScorer& scorer, const std::vector<Pose>& poses, std::size_t k,
                                    GreedyGain gain, std::vector<std::size_t>& order) {
  const std::vector<GreedyPick> picks = greedy_views(
      *scorer.evaluator, *scorer.world, scorer.camera, poses, k, gain, scorer.options, [&](const GreedyPick& pick) {
        std::fprintf(stderr, "vantage: --greedy: pick %zu: pose %zu adds %llu unknown voxels, weighted sum %s\n",
                     order.size() + 1, pick.pose, static_cast<unsigned long long>(pick.unknown_voxels),
                     quote_number(pick.weighted_sum).c_str());
        order.push_back(pick.pose);
      });
  if (picks.size() < k)
    std::fprintf(stderr, "vantage: --greedy: stopped after %zu picks: no other pose adds anything\n", picks.size());
  std::vector<Pose> picked;
  for (const GreedyPick& pick : picks) picked.push_back(poses[pick.pose]);
  EvaluateOptions pixels_only = scorer.options;
  pixels_only.volumetric = false;
  pixels_only.seen = nullptr;
  const std::vector<ViewCounts> pixels = scorer.evaluator->evaluate(scorer.camera, picked, pixels_only);
  std::vector<ViewCounts> results(poses.size());  // rows of the picks only
  for (std::size_t p = 0; p < picks.size(); ++p) {
    results[picks[p].pose] = pixels[p];
    results[picks[p].pose].unknown_voxels = picks[p].unknown_voxels;
    results[picks[p].pose].weighted_sum = picks[p].weighted_sum;
  }
  return results;
}

// Scores the batch in chunks, with a progress line (cli/progress.h).
std::vector<ViewCounts> score_here(const RankScorer& scorer, const std::vector<Pose>& poses, ChunkLog* log,
                                   bool forced_progress) {
  Evaluator* evaluator = scorer.evaluator.get();
  const Camera& camera = scorer.camera;
  const EvaluateOptions& evaluate_options = scorer.options;
  ProgressLine progress("vantage score", "poses", poses.size(), forced_progress);
  std::vector<ViewCounts> results;
  results.reserve(poses.size());
  bool scored_here = false;
  for (std::size_t first = 0; first < poses.size(); first += kChunkPoses) {
    const std::size_t count = std::min(kChunkPoses, poses.size() - first);
    if (log)
      if (const auto kept = log->finished().find(first / kChunkPoses); kept != log->finished().end()) {
        results.insert(results.end(), kept->second.begin(), kept->second.end());
        continue;
      }
    scored_here = true;
    auto chunk = evaluator->evaluate(camera, std::span<const Pose>(poses).subspan(first, count), evaluate_options);
    if (chunk.size() != count)
      throw std::logic_error("backend " + evaluator->name() + " returned " + std::to_string(chunk.size()) +
                             " results for " + std::to_string(count) + " poses");
    for (auto& counts : chunk) {
      // A pose that cannot be scored is reported by its status alone; its counts are zero by contract.
      if (counts.status != PoseStatus::ok) {
        ViewCounts zero_counts;
        zero_counts.status = counts.status;
        counts = std::move(zero_counts);
      }
      results.push_back(std::move(counts));
    }
    if (log) log->append(first / kChunkPoses, std::vector<ViewCounts>(results.end() - std::ptrdiff_t(count), results.end()));
    progress.update(results.size());
  }
  progress.finish();
  // A backend describes what it has built (the JSON output names it): score one chunk when the log held them all.
  if (!scored_here && !poses.empty())
    evaluator->evaluate(camera, std::span<const Pose>(poses).subspan(0, std::min(kChunkPoses, poses.size())), evaluate_options);
  return results;
}

void run_score(const ScoreOptions& options) {
  // Everything that can be checked without work is checked first, so that bad input fails fast.
  std::string out_format = options.out.empty() ? ".csv" : lower_case_extension(options.out);
  if (!options.format.empty()) {
    if (options.format != "csv" && options.format != "json" && options.format != "table")
      throw InputError("--format", 0, "format", options.format, "one of: csv, json, table");
    out_format = "." + options.format;
  } else if (out_format != ".csv" && out_format != ".json") {
    throw InputError("--out", 0, "out", options.out, "an output file ending in .csv or .json");
  }
  const CountColumn* rank_by = options.rank.empty() ? nullptr : count_column(options.rank);
  if (!options.rank.empty() && !rank_by) {
    std::string columns;
    for (const CountColumn& column : kCountColumns) columns += (columns.empty() ? "" : ", ") + column.name;
    throw InputError("--rank", 0, "rank", options.rank, "a count column: " + columns);
  }
  // The column the best view is chosen by: --rank's, else the unknown space it sees.
  const CountColumn* best_column =
      rank_by ? rank_by : count_column(options.no_volumetric ? "unknown_px" : "unknown_voxels");
  const std::string& best_by = best_column->name;
  if (options.no_volumetric && (best_by == "unknown_voxels" || best_by == "weighted_sum"))
    throw InputError("--rank", 0, "rank", best_by, "a pixel count: --no-volumetric leaves " + best_by + " out");
  if (options.greedy_given && options.greedy == 0)
    throw InputError("--greedy", 0, "greedy", "0", "a number of picks of at least 1");
  if (options.greedy > 0) {
    const std::string k = std::to_string(options.greedy);
    for (const auto& [flag, set] : {std::pair{"--no-volumetric", options.no_volumetric}, std::pair{"--mpi", options.mpi},
                                    std::pair{"--resume", options.resume},
                                    std::pair{"--render-best", !options.render_best.empty()}})
      if (set) throw InputError("--greedy", 0, "greedy", k, std::string("a run without ") + flag + " (not supported with --greedy)");
    if (best_by != "unknown_voxels" && best_by != "weighted_sum")
      throw InputError("--rank", 0, "rank", best_by, "unknown_voxels or weighted_sum: the gain --greedy picks by");
  }
  if (!options.seen.empty()) {
    if (options.no_volumetric)
      throw InputError("--seen", 0, "seen", options.seen, "volumetric counts (--seen makes them marginal; drop --no-volumetric)");
    if (options.mpi)
      throw InputError("--seen", 0, "seen", options.seen, "a run without --mpi (not supported with --mpi yet)");
    if (options.seen == "-")
      throw InputError("--seen", 0, "seen", options.seen, "a pose file (standard input is for --poses)");
  }
  if (!options.render_best.empty()) {
    if (lower_case_extension(options.render_best) != ".png")
      throw InputError("--render-best", 0, "render-best", options.render_best, "a file name ending in .png");
    if (options.mpi)
      throw InputError("--render-best", 0, "render-best", options.render_best,
                       "a run without --mpi (not supported with --mpi yet)");
  }
  // Standard input that is one of the outputs would be overwritten by the results (refuse_clobbering compares
  // paths, and - has none).
  struct stat input_stat {};
  if (options.poses == "-" && ::fstat(STDIN_FILENO, &input_stat) == 0 && S_ISREG(input_stat.st_mode))
    for (const auto& [flag, path] : {std::pair{"--out", options.out}, std::pair{"--render-best", options.render_best}}) {
      struct stat output_stat {};
      if (!path.empty() && ::stat(path.c_str(), &output_stat) == 0 && output_stat.st_dev == input_stat.st_dev &&
          output_stat.st_ino == input_stat.st_ino)
        throw InputError(flag, 0, std::string(flag).substr(2), path,
                         "an output other than the standard input the poses are read from");
    }
  refuse_clobbering({{"--out", options.out}, {"--out", options.out.empty() ? "" : options.out + ".partial"},
                     {"--render-best", options.render_best}},
                    {{"--poses", options.poses}, {"--camera", options.camera}, {"--world", options.world},
                     {"--seen", options.seen}});
  if (options.resume && options.out.empty())
    throw InputError("--resume", 0, "resume", "true", "an --out file (the partial results are kept beside it)");
  EvaluateOptions evaluate_options;
  try {
    evaluate_options.range_weighting = range_weighting_from_name(options.range_weighting);
  } catch (const InputError& error) {
    throw InputError("--range-weighting", 0, error.field(), error.value(), error.expected());
  }
  evaluate_options.landmark_min_px = options.landmark_min_px;
  evaluate_options.volumetric = !options.no_volumetric;

  const auto load_scorer = [&] {
    RankScorer scorer;
    scorer.camera = load_camera(options.camera);
    if (evaluate_options.range_weighting == RangeWeighting::gaussian && !std::isfinite(scorer.camera.max_range))
      throw InputError(options.camera, 0, "vantage.max_range", quote_number(scorer.camera.max_range),
                       "a finite recognition range, which --range-weighting gaussian needs for its mean and width");
    scorer.options = evaluate_options;
    scorer.world = std::make_unique<World>(load_world_option(options.world, options.bounds));
    require_backend_for_camera(options.backend.name, scorer.camera, options.camera);
    scorer.evaluator = make_backend(options.backend, *scorer.world);
    return scorer;
  };
  std::vector<ViewCounts> results;
  std::string backend_description;
  std::unique_ptr<ChunkLog> log;
  RankScorer scorer;  // without --mpi
  std::optional<SeenVoxels> seen;  // with --seen
  std::size_t seen_poses = 0;
  std::vector<std::size_t> order;  // of the rows written
  PoseTable table;   // on rank 0 with --mpi
  std::string pose_text, pose_source;
  const auto load_table = [&] {
    PoseText input = read_pose_text(options.poses);
    table = parse_pose_table(input);
    check_extra_columns(table, options.with_poses, out_format == ".json", input.source);
    pose_source = input.source;
    pose_text = std::move(input.text);
    return table.poses;
  };
  const std::vector<Pose>& poses = table.poses;
  if (options.mpi) {
    MpiTraffic traffic;
    std::optional<std::vector<ViewCounts>> scored = score_across_ranks(
        load_scorer, load_table,
        [&](std::size_t count) { return open_chunk_log(options, evaluate_options, pose_text, count); }, log, &traffic);
    if (!scored) return;  // not rank 0: rank 0 writes the output
    results = std::move(*scored);
    backend_description = traffic.backend_description;
    // The scaling benchmark's measure of communication (bench/mpi_scaling.sh reads this line): the bytes each
    // pose costs on the wire when another rank scores it (its matrix out, its counts back).
    std::fprintf(stderr,
                 "vantage: mpi: %d ranks, %zu poses in %zu chunks (%zu scored by rank 0), %llu bytes to the ranks, "
                 "%llu back, %.1f bytes per pose sent\n",
                 traffic.ranks, results.size(), traffic.chunks, traffic.chunks_here,
                 static_cast<unsigned long long>(traffic.bytes_to_ranks),
                 static_cast<unsigned long long>(traffic.bytes_from_ranks),
                 traffic.poses_to_ranks == 0 ? 0.0
                                             : double(traffic.bytes_to_ranks + traffic.bytes_from_ranks) /
                                                   double(traffic.poses_to_ranks));
  } else {
    scorer = load_scorer();
    load_table();
    if (!options.seen.empty()) seen = seen_by_views(options.seen, scorer, seen_poses);
    scorer.options.seen = seen ? &*seen : nullptr;
    if (options.greedy > 0) {
      results = greedy_rows(scorer, poses, options.greedy,
                            best_by == "weighted_sum" ? GreedyGain::weighted_sum : GreedyGain::unknown_voxels, order);
    } else {
      log = open_chunk_log(options, evaluate_options, pose_text, poses.size());
      results = score_here(scorer, poses, log.get(), options.progress);
    }
    backend_description = scorer.evaluator->description();
  }
  const std::string& backend_name = options.backend.name;
  if (options.greedy == 0) order = row_order(results, rank_by);
  const RowExtras extras{options.with_poses ? &poses : nullptr, table.extra_columns.empty() ? nullptr : &table};
  const std::string text = out_format == ".json"    ? format_json(results, order, extras, backend_name, backend_description)
                           : out_format == ".table" ? format_table(results, order, extras)
                                                    : format_csv(results, order, extras);
  std::vector<std::pair<std::string, std::string>> files;
  std::string best_line;
  if (!options.render_best.empty()) {
    const std::vector<std::size_t> best_first = row_order(results, best_column);
    if (best_first.empty() || results[best_first.front()].status != PoseStatus::ok)
      throw InputError(pose_source, 0, "poses", std::to_string(results.size()) + " poses, none ok",
                       "at least one pose the backend can score, for --render-best");
    const std::size_t best = best_first.front();
    const ViewCounts& c = results[best];
    const Eigen::Vector3d at = poses[best].translation(), axis = poses[best].linear() * Eigen::Vector3d::UnitZ();
    const double deg = 180.0 / std::numbers::pi;
    char line[512];
    std::snprintf(line, sizeof line,
                  "best of %zu poses by %s: pose %zu at (%.3f, %.3f, %.3f), pan %.1f deg, tilt %.1f deg: %s %s "
                  "(%llu unknown px, %llu occupied px, %llu landmark px); label render in %s",
                  results.size(), best_by.c_str(), best, at.x(), at.y(), at.z(), std::atan2(axis.y(), axis.x()) * deg,
                  -std::asin(std::clamp(axis.z(), -1.0, 1.0)) * deg, quote_number(best_column->value(c)).c_str(),
                  best_by.c_str(), static_cast<unsigned long long>(c.unknown_px),
                  static_cast<unsigned long long>(c.occupied_px), static_cast<unsigned long long>(c.landmark_px),
                  options.render_best.c_str());
    best_line = line;
    files.emplace_back(options.render_best, encode_label_png(scorer.evaluator->render(scorer.camera, poses[best]),
                                                                 LabelShading{scorer.camera, poses[best]}));
  }
  if (!options.out.empty()) files.emplace_back(options.out, text);
  // After the last check, so that an error stays the one line on stderr.
  if (seen)
    std::fprintf(stderr, "vantage: --seen: %zu poses see %zu voxels together; the volumetric counts leave them out\n",
                 seen_poses, seen->size());
  write_files_atomically(files);
  if (options.out.empty()) std::cout << text << std::flush;
  // Beside a table or after writing --out on stdout; on stderr where stdout carries CSV or JSON, which it would break.
  if (!best_line.empty()) (options.out.empty() && out_format != ".table" ? std::cerr : std::cout) << best_line << "\n";
  if (log) log->remove();
}

}  // namespace

void add_score_command(CLI::App& app) {
  auto options = std::make_shared<ScoreOptions>();
  CLI::App* score = app.add_subcommand("score", "Score camera poses: pixel and volumetric counts per pose");
  score->add_option("--world", options->world, "World: OctoMap (.bt, .ot), scene (.yaml) or generated[:SEED] (40x30x3 m map at 5 cm)")->required();
  score->add_option("--camera", options->camera, "Camera calibration (ROS camera_info YAML)")->required();
  score->add_option("--poses", options->poses,
                    "Poses: CSV (named columns in any order; other columns are carried to the output), JSON, a TUM "
                    "trajectory (.txt, .tum), or - for standard input")
      ->required();
  add_backend_options(*score, options->backend);
  score->add_option("--out", options->out, "Output file (.csv or .json); default CSV on stdout");
  score->add_option("--bounds", options->bounds, "Region of an OctoMap to load: xmin,ymin,zmin,xmax,ymax,zmax");
  score->add_option("--landmark-min-px", options->landmark_min_px,
                    "Pixels a landmark id needs to count towards distinct_landmarks")
      ->capture_default_str();
  score->add_option("--format", options->format,
                    "Output format: csv, json or table (aligned columns); default from --out, else csv");
  score->add_flag("--no-volumetric", options->no_volumetric, "Skip unknown_voxels and weighted_sum");
  score->add_flag("--with-poses", options->with_poses, "Add each pose's x,y,z,qw,qx,qy,qz to its row");
  add_progress_flag(*score, options->progress);
  score->add_flag("--resume", options->resume,
                  "Keep the finished chunks of an interrupted run of this same job (OUT.partial) and score the rest; "
                  "the output is the file an uninterrupted run writes");
  score->add_flag("--mpi", options->mpi,
                  "Score across the ranks of an MPI job (run under mpirun): every rank loads the world and camera "
                  "from the same paths, rank 0 reads the poses and writes the output");
  score->add_option("--seen", options->seen,
                    "Poses already taken (same formats as --poses): unknown_voxels and weighted_sum count only what each "
                    "pose adds to what those views see together (marginal counts; the pixel counts are not marginal)");
  CLI::Option* greedy = score->add_option("--greedy", options->greedy,
                    "Pick K of the poses one at a time, each the one that adds most to the picks before it (and to "
                    "--seen): rows in pick order with what each adds (greedy set cover by --rank: unknown_voxels, the "
                    "default, or weighted_sum)");
  score->add_option("--range-weighting", options->range_weighting, "Range weighting: none or gaussian")
      ->capture_default_str();
  score->add_option("--rank", options->rank,
                    "Rows ordered by this count column, most first (unknown_voxels, unknown_px, ...; the index column "
                    "keeps each pose's place in the file); default the poses' order");
  score->add_option("--render-best", options->render_best,
                    "Label render (.png) of the pose with the most --rank (default unknown_voxels, or unknown_px with "
                    "--no-volumetric), and a line naming it");
  score->callback([options, greedy] {
    options->greedy_given = greedy->count() > 0;
    run_score(*options);
  });
}

}  // namespace vantage::cli
