#include "cli/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace vantage::cli {

namespace {

constexpr double kQuietSeconds = 1.0;        // work shorter than this shows no line
constexpr double kTerminalRedrawSeconds = 0.2;
constexpr double kLogLineSeconds = 2.0;

std::string with_thousands(std::size_t value) {
  std::string digits = std::to_string(value), out;
  for (std::size_t k = 0; k < digits.size(); ++k) {
    if (k > 0 && (digits.size() - k) % 3 == 0) out += ',';
    out += digits[k];
  }
  return out;
}

std::string duration_text(double seconds) {
  const long s = std::lround(seconds);
  if (s < 60) return std::to_string(s) + " s";
  if (s < 3600) return std::to_string(s / 60) + " min " + std::to_string(s % 60) + " s";
  return std::to_string(s / 3600) + " h " + std::to_string((s % 3600) / 60) + " min";
}

}  // namespace

void add_progress_flag(CLI::App& command, bool& progress) {
  command.add_flag("--progress", progress, "A progress line even when stderr is not a terminal (a line every 2 s)");
}

ProgressLine::ProgressLine(std::string job, std::string unit, std::optional<std::size_t> total, bool forced)
    : job_(std::move(job)), unit_(std::move(unit)), total_(total), terminal_(::isatty(::fileno(stderr)) != 0),
      enabled_(forced || terminal_), start_(Clock::now()), last_draw_(start_) {}

void ProgressLine::update(std::size_t done, const std::string& detail) {
  if (!enabled_) return;
  const Clock::time_point now = Clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double since_draw = std::chrono::duration<double>(now - last_draw_).count();
  const bool complete = total_ && done >= *total_;
  if (terminal_) {
    // Redrawn in place; nothing for work done within the first second.
    if (elapsed < kQuietSeconds || (!complete && since_draw < kTerminalRedrawSeconds)) return;
    if (complete && !drawn_) return;
  } else if (drawn_ && !complete && since_draw < kLogLineSeconds) {
    return;  // a log (--progress): the first update, then a line every 2 s, and the last
  }
  last_draw_ = now;
  const double rate = elapsed > 0 ? double(done) / elapsed : 0.0;
  std::string line = job_ + ": " + with_thousands(done);
  if (total_) line += " / " + with_thousands(*total_);
  line += " " + unit_;
  char numbers[96];
  std::snprintf(numbers, sizeof numbers, ", %.3g /s", rate);
  line += numbers;
  if (total_ && rate > 0 && done < *total_) line += ", " + duration_text(double(*total_ - done) / rate) + " left";
  if (!detail.empty()) line += ", " + detail;
  if (terminal_) {
    // Cleared to the end of the line: a shorter line must not leave the tail of a longer one.
    std::fprintf(stderr, "\r%s\x1b[K", line.c_str());
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressLine::clear() {
  if (!drawn_ || !terminal_) return;
  std::fputs("\r\x1b[K", stderr);
  std::fflush(stderr);
  drawn_ = false;
  last_draw_ = start_;  // due at once
}

void ProgressLine::finish() {
  if (drawn_ && terminal_) std::fputc('\n', stderr);
  drawn_ = false;
  enabled_ = false;
}

}  // namespace vantage::cli
