#include "fog/cluster/frame_state.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <string>

namespace fog::cluster {
namespace {

// "FOGF", version, flags (0), payload length.
constexpr std::array<uint8_t, 4> kMagic{'F', 'O', 'G', 'F'};
constexpr size_t kHeaderBytes = 4 + 2 + 2 + 4;

static_assert(std::endian::native == std::endian::little, "the codec writes the host's little-endian bytes");

class Writer {
 public:
  template <class T>
  void put(T v) {
    const size_t at = out_.size();
    out_.resize(at + sizeof(T));
    std::memcpy(out_.data() + at, &v, sizeof(T));
  }
  void put_vec3(const Vec3& v) {
    for (int i = 0; i < 3; ++i) put(v[i]);
  }
  std::vector<uint8_t>& bytes() { return out_; }

 private:
  std::vector<uint8_t> out_;
};

class Reader {
 public:
  explicit Reader(std::span<const uint8_t> in) : in_(in) {}
  size_t offset() const { return at_; }
  size_t left() const { return in_.size() - at_; }
  const std::optional<Error>& error() const { return error_; }

  template <class T>
  bool get(T& v, const char* what) {
    if (error_) return false;
    if (left() < sizeof(T)) {
      fail("truncated: " + std::string(what) + " needs " + std::to_string(sizeof(T)) + " bytes, " +
           std::to_string(left()) + " left");
      return false;
    }
    std::memcpy(&v, in_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return true;
  }
  bool get_finite(double& v, const char* what) {
    const size_t at = at_;
    if (!get(v, what)) return false;
    if (!std::isfinite(v)) {
      at_ = at;
      fail(std::string(what) + " is not a finite number");
      return false;
    }
    return true;
  }
  bool get_vec3(Vec3& v, const char* what) {
    for (int i = 0; i < 3; ++i) {
      if (!get_finite(v[i], what)) return false;
    }
    return true;
  }
  bool get_bool(bool& v, const char* what) {
    uint8_t b = 0;
    const size_t at = at_;
    if (!get(b, what)) return false;
    if (b > 1) {
      at_ = at;
      fail(std::string(what) + " must be 0 or 1, got " + std::to_string(b));
      return false;
    }
    v = b == 1;
    return true;
  }
  // A small enumeration value, at most `max`.
  bool get_max(uint8_t& v, uint8_t max, const char* what) {
    const size_t at = at_;
    if (!get(v, what)) return false;
    if (v > max) {
      at_ = at;
      fail(std::string(what) + " " + std::to_string(v) + " is over " + std::to_string(max));
      return false;
    }
    return true;
  }
  // A list count within `limit`, and small enough that `item_bytes` each fit in what is left.
  bool get_count(uint32_t& n, uint32_t limit, size_t item_bytes, const char* what) {
    const size_t at = at_;
    if (!get(n, what)) return false;
    if (n > limit) {
      at_ = at;
      fail(std::string(what) + " " + std::to_string(n) + " is over the limit of " + std::to_string(limit));
      return false;
    }
    if (size_t(n) * item_bytes > left()) {
      at_ = at;
      fail("truncated: " + std::string(what) + " " + std::to_string(n) + " needs " + std::to_string(n * item_bytes) +
           " bytes, " + std::to_string(left()) + " left");
      return false;
    }
    return true;
  }
  void fail(const std::string& message) {
    if (!error_) error_ = Error("frame state: offset " + std::to_string(at_) + ": " + message);
  }

 private:
  std::span<const uint8_t> in_;
  size_t at_ = 0;
  std::optional<Error> error_;
};

constexpr size_t kViewerBytes = 4 + 3 * 8 + 8;
constexpr size_t kViewBytes = 4 + 3 * 8 + 8 + 8;
constexpr size_t kModelBytes = 12 * 8 + 1;
constexpr size_t kTouchBytes = 4 + 4 + 1 + 2 * 8 + 4 + 1 + 3 * 8 + 8 + 4 + 6 * 8;
constexpr size_t kPlanViewBytes = 3 * 8 + 8 + 8 + 1 + 1 + 4;
constexpr size_t kFilmPlanBytes = 1 + 2 * kPlanViewBytes;

}  // namespace

Result<std::vector<uint8_t>> encode_frame_state(const FrameState& s, size_t max_bytes) {
  auto over = [](const char* what, size_t n, uint32_t limit) {
    return Error("frame state: " + std::string(what) + " " + std::to_string(n) + " is over the limit of " +
                 std::to_string(limit));
  };
  if (s.viewers.size() > kMaxViewers) return over("viewers", s.viewers.size(), kMaxViewers);
  if (s.views.size() > kMaxOutputViews) return over("views", s.views.size(), kMaxOutputViews);
  if (s.models.size() > kMaxModels) return over("models", s.models.size(), kMaxModels);
  if (s.touches.size() > kMaxTouches) return over("touches", s.touches.size(), kMaxTouches);
  if (s.plans.size() > kMaxFilms) return over("plans", s.plans.size(), kMaxFilms);
  if (s.keys.size() > kMaxKeys) return over("keys", s.keys.size(), kMaxKeys);
  if (s.hud.size() > kMaxHudLines) return over("HUD lines", s.hud.size(), kMaxHudLines);
  for (const auto& line : s.hud) {
    if (line.size() > kMaxHudLineBytes) return over("HUD line bytes", line.size(), kMaxHudLineBytes);
  }
  Writer w;
  for (uint8_t b : kMagic) w.put(b);
  w.put(kFrameStateVersion);
  w.put(uint16_t{0});
  w.put(uint32_t{0});  // payload length, patched below
  w.put(s.frame);
  w.put(s.time_s);
  w.put(uint32_t(s.viewers.size()));
  for (const auto& v : s.viewers) {
    w.put(v.id);
    w.put_vec3(v.eye_m);
    w.put(v.ipd_m);
  }
  w.put(uint32_t(s.views.size()));
  for (const auto& v : s.views) {
    w.put(v.output);
    w.put_vec3(v.eye_m);
    w.put(v.intensity);
    w.put(v.ipd_m);
  }
  w.put(uint32_t(s.models.size()));
  for (const auto& m : s.models) {
    for (double a : m.affine) w.put(a);
    w.put(uint8_t(m.visible));
  }
  w.put(s.scene_index);
  w.put(uint32_t(s.touches.size()));
  for (const auto& t : s.touches) {
    w.put(t.id);
    w.put(t.film);
    w.put(uint8_t(t.side == Side::kBack));
    w.put(t.position_m.x());
    w.put(t.position_m.y());
    w.put(t.viewer_id);
    w.put(t.phase);
    w.put_vec3(t.eye_m);
    w.put(t.stamp_s);
    w.put(t.model);
    w.put_vec3(t.hit_m);
    w.put_vec3(t.hit_model);
  }
  w.put(uint32_t(s.plans.size()));
  for (const auto& p : s.plans) {
    w.put(p.tracked_side);
    for (const auto& v : p.views) {
      w.put_vec3(v.eye_m);
      w.put(v.intensity);
      w.put(v.ipd_m);
      w.put(v.source);
      w.put(uint8_t(v.easing));
      w.put(v.owner);
    }
  }
  w.put(uint32_t(s.keys.size()));
  for (uint8_t k : s.keys) w.put(k);
  w.put(uint8_t(s.hud_visible));
  w.put(uint32_t(s.hud.size()));
  for (const auto& line : s.hud) {
    w.put(uint32_t(line.size()));
    for (char c : line) w.put(static_cast<uint8_t>(c));
  }
  w.put(s.load_scene_index);
  w.put(s.load_generation);
  w.put(uint8_t(s.quit));
  auto& bytes = w.bytes();
  if (bytes.size() > max_bytes) {
    return Error("frame state: " + std::to_string(bytes.size()) + " bytes encoded, over the limit of " +
                 std::to_string(max_bytes));
  }
  const uint32_t payload = uint32_t(bytes.size() - kHeaderBytes);
  std::memcpy(bytes.data() + 8, &payload, 4);
  return std::move(bytes);
}

Result<FrameState> decode_frame_state(std::span<const uint8_t> bytes, size_t max_bytes) {
  if (bytes.size() > max_bytes) {
    return Error("frame state: offset 0: " + std::to_string(bytes.size()) + " bytes, over the limit of " +
                 std::to_string(max_bytes));
  }
  Reader r(bytes);
  FrameState s;
  std::array<uint8_t, 4> magic{};
  for (auto& b : magic) {
    if (!r.get(b, "magic")) return *r.error();
  }
  if (magic != kMagic) return Error("frame state: offset 0: not a frame state (magic is not \"FOGF\")");
  uint16_t version = 0, flags = 0;
  uint32_t payload = 0;
  if (!r.get(version, "version")) return *r.error();
  if (version != kFrameStateVersion) {
    return Error("frame state: offset 4: version " + std::to_string(version) + " is not one this build reads (" +
                 std::to_string(kFrameStateVersion) + ")");
  }
  if (!r.get(flags, "flags")) return *r.error();
  if (flags != 0) return Error("frame state: offset 6: unknown flags " + std::to_string(flags));
  if (!r.get(payload, "payload length")) return *r.error();
  if (payload != r.left()) {
    return Error("frame state: offset 8: payload length " + std::to_string(payload) + " but " +
                 std::to_string(r.left()) + " bytes follow the header");
  }
  uint32_t n = 0;
  bool ok = r.get(s.frame, "frame") && r.get_finite(s.time_s, "time_s") &&
            r.get_count(n, kMaxViewers, kViewerBytes, "viewer count");
  for (uint32_t i = 0; ok && i < n; ++i) {
    ViewerState v;
    ok = r.get(v.id, "viewer id") && r.get_vec3(v.eye_m, "viewer eye_m") && r.get_finite(v.ipd_m, "viewer ipd_m");
    s.viewers.push_back(v);
  }
  ok = ok && r.get_count(n, kMaxOutputViews, kViewBytes, "view count");
  for (uint32_t i = 0; ok && i < n; ++i) {
    OutputView v;
    ok = r.get(v.output, "view output") && r.get_vec3(v.eye_m, "view eye_m") &&
         r.get_finite(v.intensity, "view intensity") && r.get_finite(v.ipd_m, "view ipd_m");
    s.views.push_back(v);
  }
  ok = ok && r.get_count(n, kMaxModels, kModelBytes, "model count");
  for (uint32_t i = 0; ok && i < n; ++i) {
    ModelPose m;
    for (double& a : m.affine) ok = ok && r.get_finite(a, "model affine");
    ok = ok && r.get_bool(m.visible, "model visible");
    s.models.push_back(m);
  }
  ok = ok && r.get(s.scene_index, "scene_index") && r.get_count(n, kMaxTouches, kTouchBytes, "touch count");
  for (uint32_t i = 0; ok && i < n; ++i) {
    TouchState t;
    bool back = false;
    ok = r.get(t.id, "touch id") && r.get(t.film, "touch film") && r.get_bool(back, "touch side") &&
         r.get_finite(t.position_m.x(), "touch position_m") && r.get_finite(t.position_m.y(), "touch position_m") &&
         r.get(t.viewer_id, "touch viewer_id") && r.get_max(t.phase, 2, "touch phase") &&
         r.get_vec3(t.eye_m, "touch eye_m") && r.get_finite(t.stamp_s, "touch stamp_s") &&
         r.get(t.model, "touch model") && r.get_vec3(t.hit_m, "touch hit_m") &&
         r.get_vec3(t.hit_model, "touch hit_model");
    t.side = back ? Side::kBack : Side::kFront;
    s.touches.push_back(t);
  }
  ok = ok && r.get_count(n, kMaxFilms, kFilmPlanBytes, "plan count");
  for (uint32_t i = 0; ok && i < n; ++i) {
    FilmPlan p;
    ok = r.get_max(p.tracked_side, 2, "plan tracked_side");
    for (auto& v : p.views) {
      ok = ok && r.get_vec3(v.eye_m, "plan eye_m") && r.get_finite(v.intensity, "plan intensity") &&
           r.get_finite(v.ipd_m, "plan ipd_m") && r.get_max(v.source, 4, "plan source") &&
           r.get_bool(v.easing, "plan easing") && r.get(v.owner, "plan owner");
    }
    s.plans.push_back(p);
  }
  ok = ok && r.get_count(n, kMaxKeys, 1, "key count");
  for (uint32_t i = 0; ok && i < n; ++i) {
    uint8_t k = 0;
    ok = r.get_max(k, 9, "key");
    s.keys.push_back(k);
  }
  ok = ok && r.get_bool(s.hud_visible, "hud_visible") && r.get_count(n, kMaxHudLines, 4, "HUD line count");
  for (uint32_t i = 0; ok && i < n; ++i) {
    uint32_t len = 0;
    ok = r.get_count(len, kMaxHudLineBytes, 1, "HUD line length");
    std::string line;
    for (uint32_t c = 0; ok && c < len; ++c) {
      uint8_t b = 0;
      ok = r.get(b, "HUD line");
      line.push_back(static_cast<char>(b));
    }
    s.hud.push_back(std::move(line));
  }
  ok = ok && r.get(s.load_scene_index, "load_scene_index") && r.get(s.load_generation, "load_generation") &&
       r.get_bool(s.quit, "quit");
  if (!ok) return *r.error();
  if (r.left() != 0) {
    return Error("frame state: offset " + std::to_string(r.offset()) + ": " + std::to_string(r.left()) +
                 " bytes left over after the state");
  }
  return s;
}

}  // namespace fog::cluster
