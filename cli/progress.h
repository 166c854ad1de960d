// A progress line on stderr for work that takes more than about a second: what is done of how much, the rate and
// the time left ("vantage score: 1,200 / 5,000 poses, 850 /s, 4 s left"). On a terminal the line is redrawn in place
// (\r) every 0.2 s at most, from the first second on (shorter work shows none); elsewhere (a log file) lines are
// printed only when --progress asks: at the first update, every 2 s, and at the end.
#pragma once

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>

namespace vantage::cli {

// --progress: the progress line even when stderr is not a terminal.
void add_progress_flag(CLI::App& command, bool& progress);

class ProgressLine {
 public:
  // `job` opens the line ("vantage score"), `unit` names what is counted ("poses"); `total` when known.
  ProgressLine(std::string job, std::string unit, std::optional<std::size_t> total, bool forced);
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  ~ProgressLine() { finish(); }

  // `done` units finished; `detail` is appended ("12,345 points").
  void update(std::size_t done, const std::string& detail = "");
  // Ends a line drawn in place with a newline (once; the destructor calls it too).
  void finish();
  // Wipes a line drawn in place, before the command prints a line of its own on the terminal; the next update
  // draws it again.
  void clear();

 private:
  using Clock = std::chrono::steady_clock;
  std::string job_, unit_;
  std::optional<std::size_t> total_;
  bool terminal_ = false, enabled_ = false, drawn_ = false;
  Clock::time_point start_, last_draw_;
};

}  // namespace vantage::cli
