// Sources that need no device: a simulated viewer walking a timed eye path (the demo), and the
// replay of a head recording. Recordings are versioned JSON-lines files (docs/tracking.md):
//   {"format": "fogscreen-head-recording", "version": 1, "frame": "tracker"|"screen", "source": "..."}
//   {"t_ns": 123456789, "p": [x, y, z], "q": [x, y, z, w], "c": 1, "id": 0, "k": 3}  (one per line;
//   q optional; id: the viewer id (filtered samples), k: the source's target; both optional)
// Times are integer steady-clock nanoseconds and doubles are written with round-trip precision,
// so a replay reproduces every sample bit for bit (stamps shifted by one integer offset).
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fog/core/eye_path.hpp"
#include "fog/core/result.hpp"
#include "fog/tracking/head_source.hpp"

namespace fog::tracking {

struct PathSourceOptions {
  double rate_hz = 60;        // samples per second
  bool loop = true;           // restart at the end (else stop delivering after the last key)
  double absent_until_s = 0;  // no samples before this many seconds after start() (nobody there yet)
};
// Samples `path` (in S) at rate_hz from the moment start() is called.
std::unique_ptr<HeadSource> make_path_source(EyePath path, PathSourceOptions options = {}, std::string name = "path");
// Several simulated viewers, one per path, sampled on one thread from the same start() (the
// samples of a tick share a stamp): path i's samples carry target i (when there are several).
// names[i] names path i in describe() (missing: "path i"). Without loop, a viewer whose path
// ended is no longer delivered.
std::unique_ptr<HeadSource> make_paths_source(std::vector<EyePath> paths, PathSourceOptions options = {},
                                              std::vector<std::string> names = {});

inline constexpr int kHeadRecordingVersion = 1;

struct HeadRecording {
  SampleFrame frame = SampleFrame::kTracker;
  std::string source;               // describe() of what was recorded
  std::vector<HeadSample> samples;  // in recording order
};

// Streams samples to a file as they come (each line flushed, so a crash loses at most one line).
// Thread-compatible: call write() from one thread at a time.
class HeadRecorder {
 public:
  static Result<std::unique_ptr<HeadRecorder>> open(const std::filesystem::path& path, SampleFrame frame,
                                                    const std::string& source);
  ~HeadRecorder();
  Status write(const HeadSample& sample);
  Status close();

 private:
  HeadRecorder() = default;
  std::FILE* file_ = nullptr;
  std::filesystem::path path_;
};

// Reads a whole recording; errors name the file and line. Side is recomputed for screen frames.
Result<HeadRecording> load_head_recording(const std::filesystem::path& path);
Result<HeadRecording> parse_head_recording(const std::string& text, const std::string& file_name);
std::string format_head_sample_line(const HeadSample& sample);

struct ReplayOptions {
  bool realtime = true;  // keep the recorded pacing; false: deliver as fast as the consumer takes them
  bool loop = false;     // start over at the end
};
// Replays with stamps shifted so the first sample lands at start() time (integer nanoseconds).
// Viewer ids and targets are replayed as recorded (MultiHeadFilter keeps a recorded id).
std::unique_ptr<HeadSource> make_replay_source(HeadRecording recording, ReplayOptions options = {},
                                               std::string name = "replay");

}  // namespace fog::tracking
