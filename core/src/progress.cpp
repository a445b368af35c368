#include "fog/core/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace fog {

namespace {

constexpr size_t kBarWidth = 40;

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

Progress::Progress(std::string label, ProgressOptions options) : label_(std::move(label)), options_(options) {
  terminal_ = options_.terminal ? *options_.terminal : (options_.out && isatty(fileno(options_.out)) == 1);
}

Progress::~Progress() { finish(); }

std::string Progress::format_line(std::string_view label, double fraction, std::string_view stage) {
  const double f = std::isnan(fraction) ? 0.0 : std::clamp(fraction, 0.0, 1.0);
  const size_t filled = static_cast<size_t>(f * kBarWidth);
  std::string line;
  if (!label.empty()) line.append(label).append(" ");
  line.append("[").append(filled, '#').append(kBarWidth - filled, ' ').append("] ");
  char percent[8];
  std::snprintf(percent, sizeof percent, "%3d%%", static_cast<int>(f * 100));
  line.append(percent);
  if (!stage.empty()) line.append(" ").append(stage);
  return line;
}

void Progress::update(double fraction, std::string_view stage) {
  std::lock_guard lock(mutex_);
  if (finished_ || !options_.out) return;
  fraction_ = std::isnan(fraction) ? 0.0 : std::clamp(fraction, 0.0, 1.0);
  const int percent = static_cast<int>(fraction_ * 100);
  const bool new_stage = stage != last_stage_;
  if (percent == last_percent_ && !new_stage) return;
  last_percent_ = percent;
  last_stage_ = std::string(stage);
  const std::string line = format_line(label_, fraction_, stage);
  if (terminal_) {
    // Pad to a fixed width so a shorter stage name overwrites a longer one.
    std::fprintf(options_.out, "\r%-80.80s", line.c_str());
    drawn_ = true;
  } else {
    const double t = steady_seconds();
    if (!new_stage && t - last_plain_s_ < options_.plain_interval_s) {
      pending_ = true;  // written by finish() if nothing comes after it
      return;
    }
    last_plain_s_ = t;
    pending_ = false;
    std::fprintf(options_.out, "%s\n", line.c_str());
  }
  std::fflush(options_.out);
}

void Progress::finish() {
  std::lock_guard lock(mutex_);
  if (finished_ || !options_.out) return;
  finished_ = true;
  if (terminal_) {
    if (drawn_) std::fprintf(options_.out, "\n");
  } else if (pending_) {
    std::fprintf(options_.out, "%s\n", format_line(label_, fraction_, last_stage_).c_str());
  }
  std::fflush(options_.out);
}

}  // namespace fog
