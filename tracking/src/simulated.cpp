#include "fog/tracking/simulated.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstring>
#include <sstream>

#include "fog/core/config.hpp"
#include "fog/core/file.hpp"
#include "fog/core/config_version.hpp"
#include "source_base.hpp"

namespace fog::tracking {
namespace {

constexpr const char* kRecordingFormat = "fogscreen-head-recording";
constexpr double kIdleWaitS = 1.0;       // a finished path waits for stop() in steps of this
constexpr int kMaxRecordedId = 1 << 20;  // viewer ids and targets (VRPN sensors) in a recording

int64_t to_ns(Time t) { return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count(); }
Time from_ns(int64_t ns) { return Time(std::chrono::duration_cast<Duration>(std::chrono::nanoseconds(ns))); }

// %.17g round-trips every double exactly.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// One thread for every simulated viewer: the samples of one tick share their stamp, so a
// recording of several viewers stays in time order. With several paths, path i's samples carry
// target i (a single path: no target, as a single-viewer source).
class PathSource final : public detail::SourceBase {
 public:
  PathSource(std::vector<EyePath> paths, PathSourceOptions o, std::vector<std::string> names)
      : paths_(std::move(paths)), o_(o), names_(std::move(names)) {}
  ~PathSource() override { stop(); }
  Status start(SampleCallback cb) override {
    if (paths_.empty()) return Error(describe() + ": no eye path");
    for (const auto& p : paths_)
      if (p.empty()) return Error(describe() + ": an eye path has no keys");
    if (!(o_.rate_hz > 0)) return Error(describe() + ": rate_hz must be positive");
    counter_.set_connected(true);
    return launch(std::move(cb));
  }
  std::string describe() const override {
    std::string out;
    for (const auto& n : names_) out += (out.empty() ? "" : ", ") + n;
    return (paths_.size() > 1 ? "simulated viewers (" : "simulated viewer (") + out + ")";
  }
  SampleFrame frame() const override { return SampleFrame::kScreen; }

 private:
  void run() override {
    Time t0 = now();
    double period = 1.0 / o_.rate_hz;
    double longest_s = 0;
    for (const auto& p : paths_) longest_s = std::max(longest_s, p.duration_s());
    for (uint64_t i = 0; !stop_requested(); ++i) {
      Time due = t0 + from_seconds(double(i) * period);
      double wait = to_seconds(due - now());
      if (wait > 0 && !sleep_for(wait)) break;
      double t = double(i) * period;
      if (!o_.loop && t > longest_s) {
        counter_.set_connected(false);
        while (sleep_for(kIdleWaitS)) {
        }  // finished: wait for stop()
        break;
      }
      if (t < o_.absent_until_s) continue;  // the visitors have not arrived yet
      for (size_t k = 0; k < paths_.size(); ++k) {
        const EyePath& path = paths_[k];
        if (!o_.loop && t > path.duration_s()) continue;  // this one has left
        HeadSample s;
        s.stamp = due;
        s.position_m = path.at(path.keys().front().t_s + t);
        s.side = side_of_z(s.position_m.z());
        s.target = paths_.size() > 1 ? int(k) : -1;
        deliver(s);
      }
    }
  }
  std::vector<EyePath> paths_;
  PathSourceOptions o_;
  std::vector<std::string> names_;
};

class ReplaySource final : public detail::SourceBase {
 public:
  ReplaySource(HeadRecording rec, ReplayOptions o, std::string name)
      : rec_(std::move(rec)), o_(o), name_(std::move(name)) {}
  ~ReplaySource() override { stop(); }
  Status start(SampleCallback cb) override {
    if (rec_.samples.empty()) return Error(describe() + ": the recording has no samples");
    counter_.set_connected(true);
    return launch(std::move(cb));
  }
  std::string describe() const override { return "replay of " + name_ + " (" + rec_.source + ")"; }
  SampleFrame frame() const override { return rec_.frame; }

 private:
  void run() override {
    int64_t first = to_ns(rec_.samples.front().stamp);
    int64_t span = to_ns(rec_.samples.back().stamp) - first;
    // Consecutive loops are one mean interval apart, so stamps keep increasing.
    int64_t gap = rec_.samples.size() > 1 ? span / int64_t(rec_.samples.size() - 1) : 1;
    int64_t offset = to_ns(now()) - first;
    do {
      for (const HeadSample& r : rec_.samples) {
        if (stop_requested()) return;
        HeadSample s = r;
        s.stamp = from_ns(to_ns(r.stamp) + offset);
        if (o_.realtime) {
          double wait = to_seconds(s.stamp - now());
          if (wait > 0 && !sleep_for(wait)) return;
        }
        deliver(s);
      }
      offset += span + gap;
    } while (o_.loop && !stop_requested());
    counter_.set_connected(false);
  }
  HeadRecording rec_;
  ReplayOptions o_;
  std::string name_;
};

}  // namespace

std::unique_ptr<HeadSource> make_path_source(EyePath path, PathSourceOptions options, std::string name) {
  std::vector<EyePath> paths;
  paths.push_back(std::move(path));
  return std::make_unique<PathSource>(std::move(paths), options, std::vector<std::string>{std::move(name)});
}

std::unique_ptr<HeadSource> make_paths_source(std::vector<EyePath> paths, PathSourceOptions options,
                                              std::vector<std::string> names) {
  names.resize(paths.size());
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i].empty()) names[i] = "path " + std::to_string(i);
  return std::make_unique<PathSource>(std::move(paths), options, std::move(names));
}

std::unique_ptr<HeadSource> make_replay_source(HeadRecording recording, ReplayOptions options, std::string name) {
  return std::make_unique<ReplaySource>(std::move(recording), options, std::move(name));
}

std::string format_head_sample_line(const HeadSample& s) {
  std::string line = "{\"t_ns\": " + std::to_string(to_ns(s.stamp)) + ", \"p\": [" + num(s.position_m.x()) + ", " +
                     num(s.position_m.y()) + ", " + num(s.position_m.z()) + "]";
  if (s.orientation) {
    const auto& q = *s.orientation;
    line += ", \"q\": [" + num(q.x()) + ", " + num(q.y()) + ", " + num(q.z()) + ", " + num(q.w()) + "]";
  }
  line += ", \"c\": " + num(s.confidence);
  if (s.viewer_id >= 0) line += ", \"id\": " + std::to_string(s.viewer_id);
  if (s.target >= 0) line += ", \"k\": " + std::to_string(s.target);
  line += "}";
  return line;
}

Result<std::unique_ptr<HeadRecorder>> HeadRecorder::open(const std::filesystem::path& path, SampleFrame frame,
                                                         const std::string& source) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return Error(path.string() + ": cannot open for writing: " + std::strerror(errno));
  Json header = {{"format", kRecordingFormat},
                 {"version", kHeadRecordingVersion},
                 {"frame", to_string(frame)},
                 {"source", source}};
  std::string line = header.dump() + "\n";
  if (std::fputs(line.c_str(), f) < 0 || std::fflush(f) != 0) {
    std::fclose(f);
    return Error(path.string() + ": write failed");
  }
  std::unique_ptr<HeadRecorder> r(new HeadRecorder());
  r->file_ = f;
  r->path_ = path;
  return r;
}

HeadRecorder::~HeadRecorder() { (void)close(); }

Status HeadRecorder::write(const HeadSample& s) {
  if (!file_) return Error(path_.string() + ": recorder is closed");
  std::string line = format_head_sample_line(s) + "\n";
  if (std::fputs(line.c_str(), file_) < 0 || std::fflush(file_) != 0) {
    return Error(path_.string() + ": write failed: " + std::strerror(errno));
  }
  return Status::Ok();
}

Status HeadRecorder::close() {
  if (!file_) return Status::Ok();
  int r = std::fclose(file_);
  file_ = nullptr;
  if (r != 0) return Error(path_.string() + ": close failed");
  return Status::Ok();
}

Result<HeadRecording> parse_head_recording(const std::string& text, const std::string& file_name) {
  HeadRecording rec;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::string where = file_name + ":" + std::to_string(line_no);
    // parse_json: bounded nesting (a hostile line cannot drive the parser into the stack).
    auto parsed = parse_json(line, where);
    if (!parsed) return Error(where + ": invalid JSON line: " + parsed.error().message);
    Json j = std::move(*parsed);
    Diagnostics diag(where);
    JsonObject o(j, "", diag);
    if (!header) {
      std::string format, frame = "tracker";
      int version = 0;
      o.get("format", format, true);
      if (diag.ok() && format != kRecordingFormat) o.error("format", "not a head recording (\"" + format + "\")");
      get_version(o, "version", version, kHeadRecordingVersion, true, kHeadRecordingVersion);
      o.get_enum("frame", frame, {"tracker", "screen"}, true);
      o.get("source", rec.source);
      o.finish();
      if (!diag.ok()) return diag.to_error();
      rec.frame = frame == "screen" ? SampleFrame::kScreen : SampleFrame::kTracker;
      header = true;
      continue;
    }
    HeadSample s;
    const Json* t = o.raw("t_ns");
    if (!t || !t->is_number_integer()) {
      o.error("t_ns", "expected an integer time stamp (nanoseconds)");
    } else {
      s.stamp = from_ns(t->get<int64_t>());
    }
    std::array<double, 3> p{};
    if (o.get("p", p, true)) s.position_m = Vec3(p[0], p[1], p[2]);
    if (o.has("q")) {
      std::array<double, 4> q{};
      if (o.get("q", q, false, -1.0001, 1.0001)) s.orientation = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);
    }
    o.get("c", s.confidence, false, 0, 1);
    o.get("id", s.viewer_id, false, 0, kMaxRecordedId);
    o.get("k", s.target, false, 0, kMaxRecordedId);
    o.finish();
    if (!diag.ok()) return diag.to_error();
    if (!rec.samples.empty() && s.stamp < rec.samples.back().stamp) return Error(where + ": t_ns goes backwards");
    s.side = side_of_z(s.position_m.z());
    rec.samples.push_back(s);
  }
  if (!header) return Error(file_name + ": empty file (no recording header)");
  return rec;
}

Result<HeadRecording> load_head_recording(const std::filesystem::path& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  return parse_head_recording(*text, path.string());
}

}  // namespace fog::tracking
