// `vantage classify`: paper 004's nonmyopic view planning for active object classification and pose estimation.
//   train  the detector (FPFH templates, vocabulary tree) and the observation model, by simulation; a model folder
//          with model.json, the single-view confusion matrix and the accuracy against depth noise (PNGs);
//   solve  the POMDP over the model's planning viewpoints, offline: policy.json (and POMDPX for an outside solver);
//   run    episodes on generated tabletop scenes for each strategy: episodes.csv, summary.csv, run.json, PNGs of
//          the confusion matrices and of the belief over one episode.
#include "cli/commands.h"

#include "cli/common.h"
#include "cli/progress.h"
#include "engine/error.h"
#include "engine/figure.h"
#include "engine/input_file.h"
#include "engine/output_file.h"
#include "planners/active_classification/classification_run.h"
#include "planners/active_classification/observation_model.h"
#include "planners/active_classification/pomdp_solver.h"
#include "planners/run_record.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <random>
#include <sstream>

namespace vantage::cli {
namespace {

namespace ac = planners::active_classification;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

nlohmann::json read_json_file(const std::string& path, const std::string& flag) {
  // The project's reader: a regular file within the size bound, or an InputError naming it.
  const std::string text = read_input_file(path, flag + " (JSON)", kMaxTextInputBytes);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& error) {
    throw InputError(path, 0, flag, error.what(), "a JSON file");
  }
}

std::filesystem::path output_folder(const std::string& out) {
  std::error_code error;
  std::filesystem::create_directories(out, error);
  if (error || !std::filesystem::is_directory(out)) throw InputError("--out", 0, "out", out, "a folder that can be created");
  return out;
}

// --- pictures -------------------------------------------------------------------------------------------------

// A confusion matrix: rows the truth, columns the decision, each cell coloured by its row's fraction (viridis) with
// the count written in it.
cv::Mat confusion_picture(const std::vector<std::vector<int>>& counts, const std::vector<std::string>& names,
                          const std::string& title, const std::string& subtitle) {
  const int n = static_cast<int>(names.size()), cell = 56, left = 90, top = 74, right = 170, bottom = 70;
  cv::Mat image(top + n * cell + bottom, left + n * cell + right, CV_8UC3, figure::colour::white);
  figure::put_text(image, title, {10, 22}, 0.55);
  figure::put_text(image, subtitle, {10, 44}, 0.4, figure::colour::dark_grey);
  for (int t = 0; t < n; ++t) {
    const int row_total = std::accumulate(counts[t].begin(), counts[t].end(), 0);
    for (int d = 0; d < n; ++d) {
      const double fraction = row_total ? static_cast<double>(counts[t][d]) / row_total : 0.0;
      const cv::Rect r(left + d * cell, top + t * cell, cell, cell);
      const cv::Vec3b c = figure::viridis(fraction);
      cv::rectangle(image, r, cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
      cv::rectangle(image, r, figure::colour::white, 1);
      const std::string text = std::to_string(counts[t][d]);
      const cv::Size size = figure::text_size(text, 0.45);
      figure::put_text(image, text, {r.x + (cell - size.width) / 2, r.y + (cell + size.height) / 2}, 0.45,
                       fraction > 0.55 ? figure::colour::black : figure::colour::white);
    }
    figure::put_text(image, names[t], {8, top + t * cell + cell / 2 + 4}, 0.4);
    figure::put_text(image, names[t], {left + t * cell + 4, top + n * cell + 16}, 0.35);
  }
  figure::put_text(image, "decision", {left + n * cell / 2 - 30, top + n * cell + 40}, 0.45);
  figure::put_text(image, "truth", {8, top - 8}, 0.45);
  // The colour bar beside the matrix, its scale level with the rows (the bar's own label sits 22 px above it).
  const cv::Mat bar = figure::colour_bar(n * cell, 0.0, 1.0, "fraction of the row");
  if (bar.rows <= image.rows - (top - 22) && bar.cols <= right - 8)
    bar.copyTo(image(cv::Rect(left + n * cell + 8, top - 22, bar.cols, bar.rows)));
  return image;
}

// A line plot of y against x (log x), with markers and a labelled value at each point.
cv::Mat line_picture(const std::vector<double>& x, const std::vector<double>& y, const std::string& title,
                     const std::string& x_label, const std::string& y_label, double y_max) {
  const int w = 640, h = 400, left = 70, right = 30, top = 50, bottom = 60;
  cv::Mat image(h, w, CV_8UC3, figure::colour::white);
  figure::put_text(image, title, {10, 22}, 0.5);
  const double lx0 = std::log10(x.front()), lx1 = std::log10(x.back());
  const auto at = [&](double xv, double yv) {
    return cv::Point(left + static_cast<int>((std::log10(xv) - lx0) / (lx1 - lx0) * (w - left - right)),
                     h - bottom - static_cast<int>(yv / y_max * (h - top - bottom)));
  };
  cv::rectangle(image, {left, top}, {w - right, h - bottom}, figure::colour::black, 1);
  for (int k = 0; k <= 5; ++k) {
    const double v = y_max * k / 5;
    char text[16];
    std::snprintf(text, sizeof text, "%.0f", v * 100);
    figure::put_text(image, text, {left - 30, at(x.front(), v).y + 4}, 0.4);
    cv::line(image, {left, at(x.front(), v).y}, {w - right, at(x.front(), v).y}, figure::colour::light_grey, 1);
  }
  std::vector<cv::Point> points;
  for (std::size_t i = 0; i < x.size(); ++i) {
    points.push_back(at(x[i], y[i]));
    char text[32];
    std::snprintf(text, sizeof text, "%g", x[i]);
    figure::put_text(image, text, {points.back().x - 8, h - bottom + 18}, 0.4);
  }
  cv::polylines(image, points, false, figure::colour::blue, 2, cv::LINE_AA);
  for (const cv::Point& p : points) cv::circle(image, p, 4, figure::colour::vermillion, cv::FILLED, cv::LINE_AA);
  figure::put_text(image, x_label, {left + 120, h - 18}, 0.45);
  figure::put_text(image, y_label, {8, top - 12}, 0.45);
  return image;
}

// The belief over one episode: one column of stacked bars per measurement (the prior first), a colour per
// hypothesis.
cv::Mat belief_picture(const ac::EpisodeRow& row, const ac::ClassificationModel& model, const std::string& title) {
  const auto& beliefs = row.record.beliefs;
  const int M = model.hypothesis_count(), columns = static_cast<int>(beliefs.size());
  const int w = std::max(640, 90 + columns * 70), h = 380, left = 60, top = 56, bottom = 50, plot_h = h - top - bottom;
  cv::Mat image(h, w, CV_8UC3, figure::colour::white);
  figure::put_text(image, title, {10, 22}, 0.5);
  const std::vector<cv::Scalar> palette = {figure::colour::orange, figure::colour::sky_blue,
                                           figure::colour::bluish_green, figure::colour::yellow, figure::colour::blue,
                                           figure::colour::vermillion, figure::colour::grey};
  for (int c = 0; c < columns; ++c) {
    double below = 0;
    const int x0 = left + c * 70 + 10;
    for (int m = 0; m < M; ++m) {
      const int y1 = top + plot_h - static_cast<int>(std::lround(below * plot_h));
      below += beliefs[c][m];
      const int y0 = top + plot_h - static_cast<int>(std::lround(below * plot_h));
      cv::rectangle(image, {x0, y0}, {x0 + 50, y1}, palette[m % palette.size()], cv::FILLED);
    }
    std::string label = c == 0 ? "prior" : "view " + std::to_string(c);
    figure::put_text(image, label, {x0, top + plot_h + 16}, 0.38);
    if (c > 0) {
      const ac::Measurement& m = row.record.measured[c - 1];
      figure::put_text(image, m.observation < 0 ? "no points" : model.observations[m.observation],
                       {x0 - 4, top + plot_h + 32}, 0.32, figure::colour::dark_grey);
    }
  }
  figure::put_text(image, "p(hypothesis)", {4, top - 10}, 0.4);
  std::vector<figure::LegendItem> legend;
  for (int m = 0; m < M; ++m)
    legend.push_back({figure::LegendItem::Mark::swatch, palette[m % palette.size()],
                      model.hypotheses[m] + (m == row.truth ? " (truth)" : "")});
  cv::Mat out;
  cv::vconcat(image, figure::legend_strip(legend, image.cols), out);
  return out;
}

// --- train ----------------------------------------------------------------------------------------------------

struct TrainCommand {
  std::string out, objects = "mug,box,can,wedge,pyramid";
  ac::TrainingOptions options;
  int validation_scenes = 35, validation_views = 6;
  bool progress = false;
};

// --objects: the object of interest, then the distractors, by name.
ac::ObjectSet parse_objects(const std::string& list) {
  ac::ObjectSet objects;
  objects.distractors.clear();
  std::vector<ac::TabletopShape> seen;
  std::stringstream items(list);
  for (std::string name; std::getline(items, name, ',');) {
    ac::TabletopShape shape;
    try {
      shape = ac::shape_from_string(name);
    } catch (const std::invalid_argument&) {
      throw InputError("--objects", 0, "objects", name,
                       "one of mug, box, can, wedge, pyramid (the object of interest first, then the distractors)");
    }
    if (std::find(seen.begin(), seen.end(), shape) != seen.end())
      throw InputError("--objects", 0, "objects", name, "each object once");
    seen.push_back(shape);
  }
  if (seen.size() < 2) throw InputError("--objects", 0, "objects", list, "the object of interest and at least one distractor");
  objects.interest = seen.front();
  objects.distractors.assign(seen.begin() + 1, seen.end());
  return objects;
}

void run_train(TrainCommand& o) {
  o.options.objects = parse_objects(o.objects);
  if (!(o.options.wrong_decision_cost > 0 && std::isfinite(o.options.wrong_decision_cost)))
    throw InputError("--wrong-decision-cost", 0, "wrong-decision-cost", quote_number(o.options.wrong_decision_cost),
                     "a cost K > 0");
  if (!(o.options.measurement_cost > 0 && std::isfinite(o.options.measurement_cost)))
    throw InputError("--measurement-cost", 0, "measurement-cost", quote_number(o.options.measurement_cost),
                     "a cost g0 > 0");
  if (!(o.options.noise.scale >= 0 && std::isfinite(o.options.noise.scale)))
    throw InputError("--noise-scale", 0, "noise-scale", quote_number(o.options.noise.scale), "a scale >= 0");
  const std::filesystem::path dir = output_folder(o.out);
  const auto started = Clock::now();
  // Templates (one exact render each) go some twenty times faster than the histograms' views (noisy renders in
  // every occlusion state): the time left is an overestimate early on.
  ProgressLine progress("classify train", "views", std::nullopt, o.progress);
  ac::ClassifierModel model = ac::train_classifier(o.options, [&](const ac::TrainingProgress& p) {
    progress.update(static_cast<std::size_t>(p.done), p.stage + ", " + std::to_string(p.done) + " of " + std::to_string(p.total));
  });
  progress.finish();
  const double train_seconds = seconds_since(started);

  // Validation on scenes of the training seeds (1, 2, …): the test scenes of `run` come from seeds far from them.
  const std::vector<double> noise_scales = {0.25, 0.5, 1, 2, 4, 8};
  std::vector<double> sigma_scales;
  for (const double scale : noise_scales) sigma_scales.push_back(scale * o.options.noise.scale);
  const std::vector<ac::Confusion> confusions = ac::single_view_confusions(
      model, 1, o.validation_scenes, o.validation_views, sigma_scales, o.options.seed, o.options.backend);
  std::vector<double> accuracy;
  ac::Confusion trained_confusion;
  for (std::size_t level = 0; level < noise_scales.size(); ++level) {
    const ac::Confusion& confusion = confusions[level];
    int correct = 0, total = 0;
    for (std::size_t t = 0; t < confusion.size(); ++t)
      for (std::size_t d = 0; d < confusion.size(); ++d) total += confusion[t][d], correct += t == d ? confusion[t][d] : 0;
    accuracy.push_back(total ? static_cast<double>(correct) / total : 0.0);
    if (noise_scales[level] == 1) trained_confusion = confusion;
    std::fprintf(stderr, "classify train: noise x%g: single-view accuracy %.1f %% (%d views)\n", noise_scales[level],
                 100 * accuracy.back(), total);
  }
  const double single_view_accuracy = accuracy[2];
  nlohmann::json json = ac::to_json(model);
  json["training"] = {{"seconds", train_seconds},
                      {"validation_scene_seeds", {1, o.validation_scenes}},
                      {"validation_views_per_scene", o.validation_views},
                      {"single_view_accuracy", single_view_accuracy},
                      {"accuracy_by_noise_scale", nlohmann::json::array()}};
  for (std::size_t i = 0; i < noise_scales.size(); ++i)
    json["training"]["accuracy_by_noise_scale"].push_back({{"scale", noise_scales[i]}, {"accuracy", accuracy[i]}});
  char subtitle[160];
  std::snprintf(subtitle, sizeof subtitle, "one view from a random planning viewpoint, %d validation scenes: %.1f %% correct",
                o.validation_scenes, 100 * single_view_accuracy);
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back((dir / "model.json").string(), json.dump());
  files.emplace_back((dir / "confusion.png").string(),
                     figure::encode_png(confusion_picture(trained_confusion, model.planning.hypotheses,
                                                  "Static detector: single-view decisions", subtitle)));
  files.emplace_back((dir / "accuracy_vs_noise.png").string(),
                     figure::encode_png(line_picture(noise_scales, accuracy,
                                             "Single-view 7-way accuracy against depth noise (validation scenes)",
                                             "depth noise, times the trained Kinect-like sigma(z)", "accuracy (%)", 1.0)));
  write_files_atomically(files);
  std::printf("classify train: %zu templates, %d tree nodes, %.1f s; single-view accuracy %.1f %% at the trained noise\n",
              model.matcher.templates().size(), model.matcher.tree().node_count(), train_seconds,
              100 * single_view_accuracy);
}

ac::ClassifierModel load_model(const std::string& folder) {
  const std::filesystem::path path = std::filesystem::is_directory(folder) ? std::filesystem::path(folder) / "model.json"
                                                                           : std::filesystem::path(folder);
  if (!std::filesystem::exists(path))
    throw InputError(path.string(), 0, "model", folder, "a model folder written by `vantage classify train`");
  return ac::classifier_from_json(read_json_file(path.string(), "model"), path.string());
}

// --- solve ----------------------------------------------------------------------------------------------------

struct SolveCommand {
  std::string model, out, pomdpx;
  ac::SolverOptions options;
  bool progress = false;
};

void run_solve(SolveCommand& o) {
  refuse_clobbering({{"--out", o.out}, {"--pomdpx", o.pomdpx}}, {{"--model", o.model}});
  const ac::ClassifierModel model = load_model(o.model);
  ProgressLine progress("classify solve", "iterations", std::nullopt, o.progress);
  ac::SolverReport report;
  const ac::Policy policy = ac::solve(model.planning, o.options, &report, [&](const ac::SolverProgress& p) {
    char detail[128];
    std::snprintf(detail, sizeof detail, "round %d, largest change %.2e, cost from the start %.3f", p.round + 1,
                  p.largest_change, p.start_upper);
    progress.update(static_cast<std::size_t>(p.iteration + 1), detail);
  });
  progress.finish();
  // The solver's prediction checked against episodes simulated from the model (observations drawn from h): from
  // each viewpoint in turn with the uniform prior, the true hypothesis drawn uniformly.
  const ac::ClassificationModel& planning = model.planning;
  std::mt19937_64 rng(o.options.seed + 17);
  double simulated = 0, predicted = 0;
  const int episodes = 10000;
  for (int e = 0; e < episodes; ++e) {
    const int start = e % planning.viewpoint_count();
    const int truth = std::uniform_int_distribution<int>(0, planning.hypothesis_count() - 1)(rng);
    const auto measure = [&](int v) { return ac::simulated_observation(planning, v, truth, rng); };
    simulated += ac::run_episode(ac::Strategy::nvp, planning, &policy, start, truth, measure, ac::StrategyOptions{}, rng,
                                 false)
                     .total_cost /
                 episodes;
    predicted += policy.value(start, ac::uniform_belief(planning.hypothesis_count())) / episodes;
  }
  nlohmann::json json = ac::to_json(policy);
  json["solver"] = {{"predicted_cost", predicted},
                    {"simulated_cost", simulated},
                    {"simulated_episodes", episodes},{"iterations", report.iterations},
                    {"lower_bound_sweeps", report.lower_bound_sweeps},
                    {"beliefs", report.beliefs},
                    {"alpha_vectors", report.alpha_vectors},
                    {"seconds", report.seconds},
                    {"converged", report.converged},
                    {"start_upper_bound", report.start_upper},
                    {"start_lower_bound", report.start_lower},
                    {"beliefs_per_viewpoint", o.options.beliefs_per_viewpoint},
                    {"seed", o.options.seed}};
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back(o.out, json.dump());
  if (!o.pomdpx.empty()) {
    std::ostringstream xml;
    ac::write_pomdpx(model.planning, 0, xml);
    files.emplace_back(o.pomdpx, xml.str());
  }
  write_files_atomically(files);
  std::printf("classify solve: %d iterations%s, %zu alpha-vectors over %zu beliefs, %.1f s; expected cost from the "
              "uniform belief %.3f (lower bound %.3f), averaged over the viewpoints; %d episodes simulated from the "
              "model cost %.3f on average (%+.1f %%)\n",
              report.iterations, report.converged ? " (converged)" : " (not converged)", report.alpha_vectors,
              report.beliefs, report.seconds, report.start_upper, report.start_lower, episodes, simulated,
              100 * (simulated - predicted) / predicted);
}

// --- run ------------------------------------------------------------------------------------------------------

struct RunCommand {
  std::string model, policy, out, strategies = "nvp,greedy-mi,random,static";
  ac::RunOptions options;
  bool progress = false;
};

struct Interval {
  double mean = 0, low = 0, high = 0;
};

// The mean and its 95 % percentile-bootstrap interval (2000 resamples, seeded).
Interval bootstrap(const std::vector<double>& values, std::uint64_t seed) {
  Interval interval;
  if (values.empty()) return interval;
  interval.mean = std::accumulate(values.begin(), values.end(), 0.0) / values.size();
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, values.size() - 1);
  std::vector<double> means(2000);
  for (double& mean : means) {
    double sum = 0;
    for (std::size_t i = 0; i < values.size(); ++i) sum += values[pick(rng)];
    mean = sum / values.size();
  }
  std::sort(means.begin(), means.end());
  interval.low = means[49];
  interval.high = means[1949];
  return interval;
}

void run_run(RunCommand& o) {
  const auto started = Clock::now();
  const std::string started_utc = planners::utc_now();
  o.options.strategies.clear();
  std::stringstream list(o.strategies);
  for (std::string name; std::getline(list, name, ',');) {
    ac::Strategy strategy;
    try {
      strategy = ac::strategy_from_string(name);
    } catch (const std::invalid_argument&) {
      throw InputError("--strategy", 0, "strategy", name, "nvp, greedy-mi, random or static (a comma-separated list)");
    }
    // Each once: summary.csv pairs every baseline's episodes with nvp's one to one.
    if (std::find(o.options.strategies.begin(), o.options.strategies.end(), strategy) != o.options.strategies.end())
      throw InputError("--strategy", 0, "strategy", name, "each strategy once");
    o.options.strategies.push_back(strategy);
  }
  const std::vector<std::string> backends = backend_names();
  if (std::find(backends.begin(), backends.end(), o.options.backend) == backends.end())
    throw InputError("--backend", 0, "backend", o.options.backend, "embree, reference, egl or egl-compute");
  if (o.options.strategies.empty()) throw InputError("--strategy", 0, "strategy", o.strategies, "at least one strategy");
  const ac::ClassifierModel model = load_model(o.model);
  const bool needs_policy =
      std::find(o.options.strategies.begin(), o.options.strategies.end(), ac::Strategy::nvp) != o.options.strategies.end();
  ac::Policy policy;
  if (needs_policy) {
    if (o.policy.empty()) throw InputError("--policy", 0, "policy", "(missing)", "a policy (the nvp strategy needs one)");
    policy = ac::policy_from_json(read_json_file(o.policy, "policy"), o.policy);
    ac::check_policy_matches(policy, o.policy, model.planning, o.model);
  }
  const std::filesystem::path dir = output_folder(o.out);
  ProgressLine progress("classify run", "scenes", static_cast<std::size_t>(o.options.scenes), o.progress);
  const std::vector<ac::EpisodeRow> rows =
      ac::run_classification(model, needs_policy ? &policy : nullptr, o.options, [&](const ac::RunProgress& p) {
        progress.update(static_cast<std::size_t>(p.scenes_done), std::to_string(p.episodes) + " episodes");
      });
  progress.finish();
  const ac::ClassificationModel& planning = model.planning;

  std::ostringstream csv;
  csv << "scene,scene_seed,truth,start,start_viewpoint,strategy,decision,correct,measurements,movement_m,"
         "measuring_cost,total_cost,path,observations,online_ms\n";
  for (const ac::EpisodeRow& row : rows) {
    std::string path, observed;
    for (std::size_t k = 0; k < row.record.path.size(); ++k) {
      path += (k ? " " : "") + std::to_string(row.record.path[k]);
      const ac::Measurement& m = row.record.measured[k];
      observed += (k ? " " : "") + (m.observation < 0 ? std::string("none") : planning.observations[m.observation]) +
                  (m.occlusion ? "/" + planning.occlusion_states[m.occlusion] : "");
    }
    // Written field by field: a long episode's path and outputs do not fit a fixed buffer.
    char costs[160];
    std::snprintf(costs, sizeof costs, "%d,%d,%.4f,%.4f,%.4f", row.record.decision == row.truth ? 1 : 0,
                  row.record.measurements, row.record.movement, row.record.measuring_cost, row.record.total_cost);
    char online[32];
    std::snprintf(online, sizeof online, "%.4f", 1000 * row.online_seconds);
    csv << row.scene << ',' << row.scene_seed << ',' << planning.hypotheses[row.truth] << ',' << row.start << ','
        << row.start_viewpoint << ',' << ac::to_string(row.strategy) << ',' << planning.hypotheses[row.record.decision]
        << ',' << costs << ',' << path << ',' << observed << ',' << online << '\n';
  }

  // Per strategy: means with 95 % bootstrap intervals; against nvp, the paired difference of total cost.
  std::ostringstream summary;
  summary << "strategy,episodes,accuracy,accuracy_low,accuracy_high,measurements,measurements_low,measurements_high,"
             "movement_m,movement_low,movement_high,total_cost,total_cost_low,total_cost_high,"
             "nvp_minus_this_cost,nvp_minus_this_low,nvp_minus_this_high,median_online_ms\n";
  nlohmann::json outcome = nlohmann::json::object();
  std::vector<double> nvp_cost;
  for (const ac::EpisodeRow& row : rows)
    if (row.strategy == ac::Strategy::nvp) nvp_cost.push_back(row.record.total_cost);
  std::vector<cv::Mat> confusions;
  for (const ac::Strategy strategy : o.options.strategies) {
    std::vector<double> correct, measurements, movement, cost, online;
    std::vector<std::vector<int>> confusion(planning.hypothesis_count(), std::vector<int>(planning.hypothesis_count()));
    for (const ac::EpisodeRow& row : rows) {
      if (row.strategy != strategy) continue;
      correct.push_back(row.record.decision == row.truth);
      measurements.push_back(row.record.measurements);
      movement.push_back(row.record.movement);
      cost.push_back(row.record.total_cost);
      online.push_back(1000 * row.online_seconds / std::max(1, row.record.measurements));
      ++confusion[row.truth][row.record.decision];
    }
    const Interval a = bootstrap(correct, 1), n = bootstrap(measurements, 2), g = bootstrap(movement, 3),
                   c = bootstrap(cost, 4);
    // Against nvp: episode i of this strategy and of nvp share scene and start (run_classification's order).
    const bool paired = !nvp_cost.empty() && strategy != ac::Strategy::nvp;
    Interval d;
    if (paired) {
      std::vector<double> difference;
      for (std::size_t i = 0; i < cost.size(); ++i) difference.push_back(nvp_cost[i] - cost[i]);
      d = bootstrap(difference, 5);
    }
    std::sort(online.begin(), online.end());
    const double median_online = online.empty() ? 0.0 : online[online.size() / 2];
    char line[512];
    std::snprintf(line, sizeof line, "%s,%zu,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,",
                  ac::to_string(strategy).c_str(), cost.size(), a.mean, a.low, a.high, n.mean, n.low, n.high, g.mean,
                  g.low, g.high, c.mean, c.low, c.high);
    summary << line;
    if (paired) {
      std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,", d.mean, d.low, d.high);
      summary << line;
    } else {
      summary << ",,,";  // no difference to state: this is nvp, or nvp did not run
    }
    std::snprintf(line, sizeof line, "%.4f\n", median_online);
    summary << line;
    outcome[ac::to_string(strategy)] = {{"episodes", cost.size()},
                                        {"accuracy", a.mean},
                                        {"measurements", n.mean},
                                        {"movement_m", g.mean},
                                        {"total_cost", c.mean},
                                        {"total_cost_95", {c.low, c.high}},
                                        {"median_online_ms_per_step", median_online}};
    if (paired) {
      outcome[ac::to_string(strategy)]["nvp_minus_this_cost"] = d.mean;
      outcome[ac::to_string(strategy)]["nvp_minus_this_cost_95"] = {d.low, d.high};
    }
    char subtitle[200];
    std::snprintf(subtitle, sizeof subtitle, "%zu episodes: accuracy %.1f %%, %.2f measurements, total cost %.2f",
                  cost.size(), 100 * a.mean, n.mean, c.mean);
    confusions.push_back(confusion_picture(confusion, planning.hypotheses, "Decisions of " + ac::to_string(strategy),
                                           subtitle));
    std::printf("classify run: %-9s accuracy %5.1f %% [%5.1f, %5.1f], measurements %.2f, movement %.2f m, total cost "
                "%.2f [%.2f, %.2f]",
                ac::to_string(strategy).c_str(), 100 * a.mean, 100 * a.low, 100 * a.high, n.mean, g.mean, c.mean,
                c.low, c.high);
    if (paired) std::printf(", nvp minus this %.2f [%.2f, %.2f]", d.mean, d.low, d.high);
    std::printf("\n");
  }

  // The belief over one episode: of the first strategy listed, the first episode with the most measurements up to
  // six, to show a few updates.
  const ac::EpisodeRow* shown = &rows.front();
  for (const ac::EpisodeRow& row : rows)
    if (row.strategy == rows.front().strategy && row.record.measurements > shown->record.measurements &&
        row.record.measurements <= 6)
      shown = &row;
  char belief_title[200];
  std::snprintf(belief_title, sizeof belief_title, "Belief over one %s episode: scene %d (truth %s), decided %s",
                ac::to_string(shown->strategy).c_str(), shown->scene, planning.hypotheses[shown->truth].c_str(),
                planning.hypotheses[shown->record.decision].c_str());

  planners::RunRecord record;
  record.command = "classify run";
  record.planner = "active_classification";
  record.inputs = {{"model", o.model}, {"policy", o.policy}};
  record.backend = {{"name", o.options.backend}, {"threads", 1}};
  record.parameters = {{"scenes", o.options.scenes},
                       {"starts", o.options.starts},
                       {"scene_seed_base", o.options.scene_seed_base},
                       {"strategies", o.strategies},
                       {"stop_probability", o.options.strategy.stop_probability},
                       {"max_measurements", o.options.strategy.max_measurements},
                       {"wrong_decision_cost", planning.wrong_decision_cost},
                       {"measurement_cost", planning.measurement_cost}};
  record.seed = o.options.seed;
  record.outcome = outcome;
  record.started_utc = started_utc;
  record.wall_s = seconds_since(started);
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back((dir / "episodes.csv").string(), csv.str());
  files.emplace_back((dir / "summary.csv").string(), summary.str());
  files.emplace_back((dir / "run.json").string(), planners::run_json(record, "").dump(2) + "\n");
  for (std::size_t s = 0; s < o.options.strategies.size(); ++s)
    files.emplace_back((dir / ("confusion_" + ac::to_string(o.options.strategies[s]) + ".png")).string(),
                       figure::encode_png(confusions[s]));
  files.emplace_back((dir / "belief_episode.png").string(), figure::encode_png(belief_picture(*shown, planning, belief_title)));
  write_files_atomically(files);
}

}  // namespace

void add_classify_command(CLI::App& app) {
  CLI::App* classify = app.add_subcommand(
      "classify", "Active object classification and pose estimation (paper 004): train, solve the POMDP, run episodes");
  classify->require_subcommand(1);

  auto train = std::make_shared<TrainCommand>();
  CLI::App* t = classify->add_subcommand("train", "Build the detector and the observation model by simulation");
  t->add_option("--out", train->out, "Model folder (model.json, confusion.png, accuracy_vs_noise.png)")->required();
  t->add_option("--objects", train->objects,
                "The object of interest, then the distractors: mug, box, can, wedge, pyramid (comma-separated)");
  t->add_option("--renders", train->options.renders_per_viewpoint, "Noisy renders per nominal viewpoint")
      ->check(CLI::Range(1, 1000));
  t->add_option("--nominal-viewpoints", train->options.nominal_viewpoints, "Viewpoints of the nominal view sphere")
      ->check(CLI::Range(8, 4096));
  t->add_option("--planning-viewpoints", train->options.planning_viewpoints, "Planning viewpoints (upper hemisphere)")
      ->check(CLI::Range(2, 1024));
  t->add_option("--noise-scale", train->options.noise.scale, "Depth noise, times the Kinect-like sigma(z)");
  t->add_option("--feature-radius", train->options.features.feature_radius, "FPFH neighbourhood radius (m)")
      ->check(CLI::PositiveNumber);
  t->add_option("--normal-radius", train->options.features.normal_radius, "Normal estimation radius (m)")
      ->check(CLI::PositiveNumber);
  t->add_option("--spatial-cells", train->options.features.spatial_cells,
                "Image cells the words are counted in: 1 (one bag of words), 2 (left, right) or 4 (quadrants)")
      ->check(CLI::IsMember({1, 2, 4}));
  t->add_option("--tree-branching", train->options.tree_branching, "Children per vocabulary-tree node")
      ->check(CLI::Range(2, 64));
  t->add_option("--tree-depth", train->options.tree_depth, "Levels of the vocabulary tree")->check(CLI::Range(1, 8));
  t->add_option("--wrong-decision-cost", train->options.wrong_decision_cost, "K, the cost of a wrong decision");
  t->add_option("--measurement-cost", train->options.measurement_cost, "g0, the cost of one measurement");
  t->add_option("--validation-scenes", train->validation_scenes, "Scenes (training seeds) for the validation figures")
      ->check(CLI::Range(7, 10000));
  t->add_option("--seed", train->options.seed, "Seed of the noise and the k-means");
  t->add_option("--backend", train->options.backend, "Backend that renders: embree, reference, egl, egl-compute");
  add_progress_flag(*t, train->progress);
  t->callback([train] { run_train(*train); });

  auto solve = std::make_shared<SolveCommand>();
  CLI::App* s = classify->add_subcommand("solve", "Solve the POMDP over the planning viewpoints (offline)");
  s->add_option("--model", solve->model, "Model folder (or its model.json)")->required();
  s->add_option("--out", solve->out, "Policy (.json)")->required();
  s->add_option("--pomdpx", solve->pomdpx, "Also write the model as POMDPX (for an outside solver)");
  s->add_option("--beliefs", solve->options.beliefs_per_viewpoint, "Sampled beliefs per viewpoint")
      ->check(CLI::Range(8, 100000));
  s->add_option("--rounds", solve->options.rounds, "Rounds of sampling beliefs (along the policy after the first)")
      ->check(CLI::Range(1, 20));
  s->add_option("--seed", solve->options.seed, "Seed of the belief sampling");
  s->add_option("--max-seconds", solve->options.max_seconds, "Stop improving after this long")
      ->check(CLI::PositiveNumber);
  add_progress_flag(*s, solve->progress);
  s->callback([solve] { run_solve(*solve); });

  auto run = std::make_shared<RunCommand>();
  CLI::App* r = classify->add_subcommand("run", "Episodes of every strategy on generated tabletop scenes");
  r->add_option("--model", run->model, "Model folder (or its model.json)")->required();
  r->add_option("--policy", run->policy, "Policy of `vantage classify solve` (for nvp)");
  r->add_option("--out", run->out, "Output folder")->required();
  r->add_option("--scenes", run->options.scenes, "Scenes (scene i holds hypothesis i mod 7)")->check(CLI::Range(1, 100000));
  r->add_option("--starts", run->options.starts, "Start viewpoints per scene")->check(CLI::Range(1, 1000));
  r->add_option("--strategy", run->strategies, "Strategies: nvp, greedy-mi, random, static (comma-separated)");
  r->add_option("--scene-seed-base", run->options.scene_seed_base, "Scene i is generated from this seed + i");
  r->add_option("--seed", run->options.seed, "Seed of the starts and the noise");
  r->add_option("--stop-probability", run->options.strategy.stop_probability,
                "The baselines decide once a hypothesis is this probable")
      ->check(CLI::Range(0.0, 1.0));
  r->add_option("--backend", run->options.backend, "Backend that renders");
  add_progress_flag(*r, run->progress);
  r->callback([run] { run_run(*run); });
}

}  // namespace vantage::cli
