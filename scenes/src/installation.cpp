#include "fog/scenes/installation.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "fog/core/file.hpp"
#include "fog/core/config_version.hpp"

namespace fog::scenes {

const char* to_string(OtherSide mode) {
  switch (mode) {
    case OtherSide::kSpectator:
      return "spectator";
    case OtherSide::kMirror:
      return "mirror";
    case OtherSide::kOff:
      return "off";
  }
  return "?";
}

const char* to_string(StereoMode mode) {
  switch (mode) {
    case StereoMode::kMono:
      return "mono";
    case StereoMode::kSideBySide:
      return "side-by-side";
    case StereoMode::kTopBottom:
      return "top-bottom";
    case StereoMode::kAnaglyph:
      return "anaglyph";
    case StereoMode::kQuadBuffer:
      return "quad-buffer";
  }
  return "?";
}

std::filesystem::path Installation::resolve(const std::filesystem::path& relative) const {
  if (relative.is_absolute()) return relative;
  return (file.parent_path() / relative).lexically_normal();
}

Isometry3 FilmConfig::T_R_from_S() const { return make_transform(position_m, rotation_deg); }

const FilmConfig* Installation::film(const std::string& name) const {
  for (const auto& f : films) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

Isometry3 Installation::T_R_from_S(size_t film_index) const {
  return film_index < films.size() ? films[film_index].T_R_from_S() : Isometry3::Identity();
}

Result<std::vector<size_t>> outputs_of_rank(const Installation& installation, int rank, int size) {
  if (size < 1 || rank < 0 || rank >= size) {
    return Error("cluster: rank " + std::to_string(rank) + " is not in a job of " + std::to_string(size) + " ranks");
  }
  std::vector<size_t> mine;
  if (installation.cluster.ranks.empty()) {
    for (size_t i = 0; i < installation.outputs.size(); ++i) {
      if (i % size_t(size) == size_t(rank)) mine.push_back(i);
    }
    return mine;
  }
  if (installation.cluster.ranks.size() != size_t(size)) {
    return Error(installation.file.string() + ": cluster.ranks: lists " +
                 std::to_string(installation.cluster.ranks.size()) + " ranks but the job has " + std::to_string(size) +
                 " (start it with mpirun -np " + std::to_string(installation.cluster.ranks.size()) + ")");
  }
  return installation.cluster.ranks[size_t(rank)];
}

bool is_reserved_installation_key(std::string_view key) {
  static constexpr std::array<std::string_view, 14> kReserved{
      "version", "name",    "screen",   "films",   "viewer",      "outputs",     "scene",
      "scenes",  "cluster", "tracking", "runtime", "calibration", "asset_roots", "allow_paths_outside"};
  return std::find(kReserved.begin(), kReserved.end(), key) != kReserved.end();
}

Installation installation_with_outputs(const Installation& installation, std::span<const size_t> outputs) {
  Installation out = installation;
  out.outputs.clear();
  for (size_t i : outputs) {
    if (i < installation.outputs.size()) out.outputs.push_back(installation.outputs[i]);
  }
  return out;
}

const OutputConfig* Installation::first_output_for(Side side) const {
  for (const auto& o : outputs) {
    if (o.view == side) return &o;
  }
  return nullptr;
}

namespace {

constexpr double kMaxScreenM = 100.0;
constexpr int kMaxOutputPx = 16384;  // a side: the GL texture limit of current GPUs
// An output's pixels: 8192 x 8192 (64 Mpx), so the documented maximum fits in memory: colour
// target, depth and read-back are 256 MiB each; `fogscreen render` of one peaks at 1.5 GB
// (docs/limits.md). 16384 x 16384 needed more than 4 GB.
constexpr int64_t kMaxOutputPixels = int64_t(8192) * 8192;

bool read_eye(JsonObject& obj, const std::string& key, Vec3& eye) {
  std::array<double, 3> e{eye.x(), eye.y(), eye.z()};
  if (!obj.get(key, e, false, -1000.0, 1000.0)) return false;
  eye = Vec3(e[0], e[1], e[2]);
  return true;
}

void parse_viewer(JsonObject& v, ViewerConfig& cfg) {
  v.get("ipd_m", cfg.ipd_m, false, 0.0, 0.2);
  if (read_eye(v, "default_eye_front", cfg.default_eye_front) && cfg.default_eye_front.z() <= 0) {
    v.error("default_eye_front", "must be on the front side (z > 0)");
  }
  if (read_eye(v, "default_eye_back", cfg.default_eye_back) && cfg.default_eye_back.z() >= 0) {
    v.error("default_eye_back", "must be on the back side (z < 0)");
  }
  std::string other = "spectator";
  if (v.get_enum("other_side", other, {"spectator", "mirror", "off"})) {
    cfg.other_side = other == "spectator" ? OtherSide::kSpectator
                     : other == "mirror"  ? OtherSide::kMirror
                                          : OtherSide::kOff;
  }
  v.get("crossing_zone_m", cfg.crossing_zone_m, false, 0.0, 2.0);
  v.get("ease_time_s", cfg.ease_time_s, false, 0.0, 10.0);
  v.get("tracking_timeout_s", cfg.tracking_timeout_s, false, 0.0, 3600.0);
  v.get("near_m", cfg.near_m, false, 1e-4, 10.0);
  v.get("far_m", cfg.far_m, false, 0.1, 1e6);
  if (cfg.far_m <= cfg.near_m) v.error("far_m", "must be greater than near_m");
  v.finish();
}

void parse_film(JsonObject& f, FilmConfig& film) {
  if (f.get("name", film.name, true) && film.name.empty()) f.error("name", "must not be empty");
  f.get("width_m", film.width_m, true, 0.01, kMaxScreenM);
  f.get("height_m", film.height_m, true, 0.01, kMaxScreenM);
  std::array<double, 3> v{};
  if (f.get("position_m", v, false, -1000.0, 1000.0)) film.position_m = Vec3(v[0], v[1], v[2]);
  if (f.get("rotation_deg", v, false, -360.0, 360.0)) film.rotation_deg = Vec3(v[0], v[1], v[2]);
  film.touch_section.clear();
  if (f.get("touch", film.touch_section) && film.touch_section.empty()) {
    f.error("touch", "must name a top-level section (e.g. \"touch_left\")");
  }
}

// A list of names (`outputs` or `films` of a cluster rank); false when absent.
bool get_names(JsonObject& obj, const std::string& key, std::vector<std::string>& out) {
  const Json* list = obj.raw(key);
  if (!list) return false;
  if (!list->is_array()) {
    obj.error(key, "expected an array of names, got " + describe_json(*list));
    return false;
  }
  for (size_t i = 0; i < list->size(); ++i) {
    if (!(*list)[i].is_string()) {
      obj.diagnostics().error(obj.child_path(key) + "[" + std::to_string(i) + "]",
                              "expected a name, got " + describe_json((*list)[i]));
      continue;
    }
    out.push_back((*list)[i].get<std::string>());
  }
  return true;
}

void parse_cluster(JsonObject& c, Installation& inst) {
  c.get("frame_timeout_s", inst.cluster.frame_timeout_s, false, 0.01, 600.0);
  c.get("startup_timeout_s", inst.cluster.startup_timeout_s, false, 0.1, 3600.0);
  c.get("liveness", inst.cluster.liveness);
  auto ranks = c.objects("ranks");
  std::vector<int> owner(inst.outputs.size(), -1);
  for (size_t r = 0; r < ranks.size(); ++r) {
    auto& rank = ranks[r];
    std::vector<size_t> mine;
    auto claim = [&](size_t index, const std::string& key) {
      if (owner[index] >= 0) {
        rank.error(key, "output \"" + inst.outputs[index].name + "\" is already rendered by rank " +
                            std::to_string(owner[index]));
        return;
      }
      owner[index] = int(r);
      mine.push_back(index);
    };
    std::vector<std::string> names;
    const bool has_outputs = get_names(rank, "outputs", names);
    for (const auto& name : names) {
      size_t i = 0;
      while (i < inst.outputs.size() && inst.outputs[i].name != name) ++i;
      if (i == inst.outputs.size()) {
        rank.error("outputs", "unknown output \"" + name + "\"");
      } else {
        claim(i, "outputs");
      }
    }
    names.clear();
    const bool has_films = get_names(rank, "films", names);
    for (const auto& name : names) {
      if (!inst.film(name)) {
        rank.error("films", "unknown film \"" + name + "\"");
        continue;
      }
      for (size_t i = 0; i < inst.outputs.size(); ++i) {
        if (inst.outputs[i].film == name) claim(i, "films");
      }
    }
    if (!has_outputs && !has_films) rank.error("", "needs \"outputs\" or \"films\" (what this rank renders)");
    rank.finish();
    std::sort(mine.begin(), mine.end());
    inst.cluster.ranks.push_back(std::move(mine));
  }
  if (c.has("ranks") && c.raw("ranks")->is_array() && ranks.empty()) c.error("ranks", "needs at least one rank");
  if (!ranks.empty()) {
    for (size_t i = 0; i < owner.size(); ++i) {
      if (owner[i] < 0) c.error("ranks", "output \"" + inst.outputs[i].name + "\" is rendered by no rank");
    }
  }
  c.finish();
}

void parse_output(JsonObject& o, OutputConfig& out) {
  o.get("name", out.name, true);
  o.get("film", out.film);
  std::string view = "front";
  if (o.get_enum("view", view, {"front", "back"}, true)) out.view = view == "front" ? Side::kFront : Side::kBack;
  if (o.get("size_px", out.size_px, true, 1, kMaxOutputPx) &&
      int64_t(out.size_px[0]) * out.size_px[1] > kMaxOutputPixels) {
    o.error("size_px", std::to_string(out.size_px[0]) + " x " + std::to_string(out.size_px[1]) + " is " +
                           std::to_string(int64_t(out.size_px[0]) * out.size_px[1]) + " pixels, over the limit of " +
                           std::to_string(kMaxOutputPixels) + " (8192 x 8192) for one output");
  }
  o.get("mirror_x", out.mirror_x);
  o.get("display_latency_ms", out.display_latency_ms, false, 0.0, 1000.0);
  std::string stereo = "mono";
  if (o.get_enum("stereo", stereo, {"mono", "side-by-side", "top-bottom", "anaglyph", "quad-buffer"})) {
    out.stereo = stereo == "mono"           ? StereoMode::kMono
                 : stereo == "side-by-side" ? StereoMode::kSideBySide
                 : stereo == "top-bottom"   ? StereoMode::kTopBottom
                 : stereo == "anaglyph"     ? StereoMode::kAnaglyph
                                            : StereoMode::kQuadBuffer;
  }
  std::vector<std::vector<double>> corners;
  if (o.get_points("warp_corners_px", 2, corners, 4)) {
    std::array<std::array<double, 2>, 4> w{};
    for (size_t i = 0; i < 4; ++i) w[i] = {corners[i][0], corners[i][1]};
    // The four corners must form a convex quadrilateral turning clockwise on the image (pixel y
    // down), as the image's own corners do; otherwise the homography folds or mirrors the image
    // (mirroring is mirror_x's job). The renderer applies the same rule.
    bool convex = true;
    for (size_t i = 0; i < 4; ++i) {
      const auto& a = w[i];
      const auto& b = w[(i + 1) % 4];
      const auto& c = w[(i + 2) % 4];
      double cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
      if (!(cross > 1e-9)) convex = false;
    }
    if (!convex) {
      o.error("warp_corners_px",
              "the corners (top-left, top-right, bottom-right, bottom-left) must form a convex quadrilateral "
              "in that order, clockwise on the image (use mirror_x to mirror)");
    } else {
      out.warp_corners_px = w;
    }
  }
  if (const Json* m = o.raw("monitor")) {
    if (m->is_string()) {
      out.monitor = m->get<std::string>();
    } else if (m->is_number_integer() && m->get<int>() >= 0) {
      out.monitor = std::to_string(m->get<int>());
    } else {
      o.error("monitor", "expected a monitor name or a non-negative index, got " + describe_json(*m));
    }
  }
  o.finish();
}

}  // namespace

Result<Installation> parse_installation(const std::string& text, const std::filesystem::path& path,
                                        std::span<const SectionParser> sections) {
  auto json = parse_json(text, path.string());
  if (!json) return json.error();
  Diagnostics diag(path.string());
  Installation inst;
  // Moved, not copied: the tree is untrusted input and a copy walks it recursively.
  inst.raw = std::move(*json);
  JsonObject root(inst.raw, "", diag);
  inst.file = std::filesystem::absolute(path).lexically_normal();
  get_version(root, "version", inst.version, 1);
  root.get("name", inst.name);

  if (root.has("films")) {
    if (root.has("screen")) {
      root.error("screen", "give either \"screen\" (one film) or \"films\" (several), not both");
      root.allow("screen");
    }
    auto films = root.objects("films", true);
    for (size_t i = 0; i < films.size(); ++i) {
      FilmConfig film;
      parse_film(films[i], film);
      for (const auto& prev : inst.films) {
        if (prev.name == film.name) films[i].error("name", "duplicate film name \"" + film.name + "\"");
        if (!film.touch_section.empty() && prev.touch_section == film.touch_section) {
          films[i].error("touch",
                         "section \"" + film.touch_section + "\" is already film \"" + prev.name + "\"'s scanner");
        }
      }
      if (!film.touch_section.empty() && film.touch_section != "touch") {
        const Json* section = root.raw(film.touch_section);
        if (is_reserved_installation_key(film.touch_section)) {
          films[i].error("touch", "\"" + film.touch_section + "\" is not a touch section");
        } else if (!section || !section->is_object()) {
          films[i].error("touch", "names the top-level section \"" + film.touch_section +
                                      "\", which the file does not have as an object");
        }
      }
      films[i].finish();
      inst.films.push_back(std::move(film));
    }
    if (films.empty() && root.raw("films")->is_array()) root.error("films", "needs at least one film");
    // The `touch` section is the first film's scanner unless a film names it explicitly.
    const bool touch_claimed = std::any_of(inst.films.begin(), inst.films.end(),
                                           [](const FilmConfig& f) { return f.touch_section == "touch"; });
    if (!inst.films.empty() && root.has("touch") && !touch_claimed && inst.films[0].touch_section.empty()) {
      inst.films[0].touch_section = "touch";
    }
  } else if (auto screen = root.object("screen", true)) {
    screen->get("width_m", inst.screen_width_m, true, 0.01, kMaxScreenM);
    screen->get("height_m", inst.screen_height_m, true, 0.01, kMaxScreenM);
    screen->finish();
    FilmConfig film;
    film.width_m = inst.screen_width_m;
    film.height_m = inst.screen_height_m;
    if (root.has("touch")) film.touch_section = "touch";
    inst.films.push_back(std::move(film));
  }
  if (!inst.films.empty()) {
    inst.screen_width_m = inst.films[0].width_m;
    inst.screen_height_m = inst.films[0].height_m;
  }
  if (auto viewer = root.object("viewer")) parse_viewer(*viewer, inst.viewer);

  auto outputs = root.objects("outputs", true);
  for (auto& o : outputs) {
    OutputConfig out;
    parse_output(o, out);
    if (out.film.empty()) {
      if (!inst.films.empty()) out.film = inst.films[0].name;
    } else if (const FilmConfig* film = inst.film(out.film)) {
      out.film_index = size_t(film - inst.films.data());
    } else if (!inst.films.empty()) {
      std::string known;
      for (const auto& f : inst.films) known += (known.empty() ? "" : ", ") + f.name;
      o.error("film", "unknown film \"" + out.film + "\" (the films are: " + known + ")");
    }
    for (const auto& prev : inst.outputs) {
      if (!out.name.empty() && prev.name == out.name) o.error("name", "duplicate output name \"" + out.name + "\"");
    }
    inst.outputs.push_back(std::move(out));
  }
  if (root.has("outputs") && outputs.empty() && root.raw("outputs")->is_array()) {
    root.error("outputs", "needs at least one output");
  }

  if (root.has("cluster")) {
    if (auto cluster = root.object("cluster")) parse_cluster(*cluster, inst);
  }

  std::string scene;
  if (root.get("scene", scene, true)) {
    inst.scene = inst.resolve(scene);
    inst.scenes.push_back(inst.scene);
  }
  if (const Json* more = root.raw("scenes")) {
    if (!more->is_array()) {
      root.error("scenes", "expected an array of scene file paths, got " + describe_json(*more));
    } else {
      for (size_t i = 0; i < more->size(); ++i) {
        if (!(*more)[i].is_string()) {
          diag.error("scenes[" + std::to_string(i) + "]",
                     "expected a scene file path, got " + describe_json((*more)[i]));
          continue;
        }
        inst.scenes.push_back(inst.resolve((*more)[i].get<std::string>()));
      }
    }
  }

  root.get("allow_paths_outside", inst.asset_paths.allow_outside);
  if (const Json* roots = root.raw("asset_roots")) {
    if (!roots->is_array()) {
      root.error("asset_roots", "expected an array of folder paths, got " + describe_json(*roots));
    } else {
      for (size_t i = 0; i < roots->size(); ++i) {
        if (!(*roots)[i].is_string() || (*roots)[i].get<std::string>().empty()) {
          diag.error("asset_roots[" + std::to_string(i) + "]",
                     "expected a folder path, got " + describe_json((*roots)[i]));
          continue;
        }
        inst.asset_paths.extra_roots.push_back(inst.resolve((*roots)[i].get<std::string>()));
      }
    }
  }

  // Sections owned by other modules: validated by their parsers in this same pass, else kept raw.
  for (const char* key : {"tracking", "touch", "runtime", "calibration"}) root.allow(key);
  for (const auto& section : sections) {
    root.allow(section.key);
    if (auto obj = root.object(section.key)) {
      section.parse(*obj);
    } else {
      static const Json kEmpty = Json::object();
      JsonObject empty(kEmpty, section.key, diag);
      section.parse(empty);
    }
  }
  root.finish();
  if (!diag.ok()) return diag.to_error();
  return inst;
}

Result<Installation> load_installation(const std::filesystem::path& path, std::span<const SectionParser> sections) {
  auto text = read_file(path, kMaxConfigFileBytes);
  if (!text) return text.error();
  return parse_installation(*text, path, sections);
}

double film_fit_size_m(const Vec3& extent, const Installation& installation, double fraction) {
  const double largest = extent.maxCoeff();
  if (!(largest > 0) || !std::isfinite(largest)) return 0;
  const Vec3 shape = extent / largest;
  const double half_w = 0.5 * installation.screen_width_m * fraction;
  const double half_h = 0.5 * installation.screen_height_m * fraction;
  const std::array<Vec3, 2> eyes{installation.viewer.default_eye_front, installation.viewer.default_eye_back};
  // Whether a centred box of largest extent s projects inside the shrunk film from both eyes.
  auto fits = [&](double s) {
    const Vec3 half = 0.5 * s * shape;
    for (const Vec3& eye : eyes) {
      for (int k = 0; k < 8; ++k) {
        const Vec3 c(k & 1 ? half.x() : -half.x(), k & 2 ? half.y() : -half.y(), k & 4 ? half.z() : -half.z());
        const double dz = eye.z() - c.z();
        // The corner must lie beyond the near plane, on the far side of the eye from the viewer.
        if (eye.z() * dz <= installation.viewer.near_m * std::abs(eye.z())) return false;
        const double t = eye.z() / dz;  // eye + (c - eye) t is on z = 0
        const Vec3 p = eye + (c - eye) * t;
        if (std::abs(p.x()) > half_w || std::abs(p.y()) > half_h) return false;
      }
    }
    return true;
  };
  double lo = 0, hi = 2 * std::max(std::abs(eyes[0].z()), std::abs(eyes[1].z())) + 2 * std::max(half_w, half_h);
  if (fits(hi)) return hi;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

std::filesystem::path default_installation() {
  for (const std::filesystem::path dir : {FOG_BUILD_CONTENT_DIR, FOG_INSTALL_CONTENT_DIR}) {
    const std::filesystem::path candidate = dir / "default" / "installation.json";
    std::error_code ec;
    if (std::filesystem::exists(candidate, ec)) return candidate;
  }
  return {};
}

}  // namespace fog::scenes
