// Progress of long work (a simulation, a reconstruction, a localization) for whoever reads the
// stream: on a terminal a bar redrawn in place with '\r'; anywhere else (a log file, the journal, a
// pipe) a plain line now and then, so logs never hold carriage returns or thousands of redraws.
#pragma once

#include <cstdio>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

namespace fog {

struct ProgressOptions {
  std::FILE* out = stderr;        // where the progress goes
  std::optional<bool> terminal;   // bar (true) or plain lines (false); default: isatty(out)
  double plain_interval_s = 5.0;  // plain lines: at most one per this many seconds (steady clock),
                                  // plus one whenever the stage changes and one at the end
};

// Thread-safe: update() may be called from any thread (calls are serialised). Output errors are
// ignored (progress is a courtesy, never a failure).
class Progress {
 public:
  explicit Progress(std::string label, ProgressOptions options = {});
  ~Progress();  // finish()
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // `fraction` of the work done (clamped to 0..1; nan counts as 0), in `stage`.
  void update(double fraction, std::string_view stage = {});
  // Ends the bar's line on a terminal, or writes the last plain line. Later calls do nothing.
  void finish();

  // What the bar or plain line for this state looks like (no '\r', no newline), for tests.
  static std::string format_line(std::string_view label, double fraction, std::string_view stage);

 private:
  std::mutex mutex_;
  std::string label_;
  ProgressOptions options_;
  bool terminal_ = false;
  bool finished_ = false;
  bool drawn_ = false;    // terminal: a bar is on the current line
  bool pending_ = false;  // plain: the latest state has not been written
  int last_percent_ = -1;
  std::string last_stage_;
  double last_plain_s_ = -1e300;  // steady-clock seconds of the last plain line
  double fraction_ = 0;
};

}  // namespace fog
