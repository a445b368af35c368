// The installation file (JSON, "version": 1): the film (or several films posed in a room frame R),
// the viewer defaults, the projector outputs, the scene, the cluster's rank map, and the sections
// of the tracking and touch modules. See docs/files.md and docs/cluster.md.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fog/core/config.hpp"
#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/core/side.hpp"
#include "fog/scenes/scene.hpp"

namespace fog::scenes {

using fog::Side;  // fog/core/side.hpp
enum class OtherSide { kSpectator, kMirror, kOff };
enum class StereoMode { kMono, kSideBySide, kTopBottom, kAnaglyph, kQuadBuffer };

const char* to_string(OtherSide mode);   // "spectator" / "mirror" / "off"
const char* to_string(StereoMode mode);  // "mono", "side-by-side", ...

struct OutputConfig {
  std::string name;
  // The film this output shows (FilmConfig::name) and its index in Installation::films; an output
  // without `film` in the file shows the first film.
  std::string film;
  size_t film_index = 0;
  Side view = Side::kFront;  // which side of that film
  std::array<int, 2> size_px{1280, 800};
  bool mirror_x = false;
  StereoMode stereo = StereoMode::kMono;
  // Where the image corners top-left, top-right, bottom-right, bottom-left land, in output pixels
  // (origin top-left). nullopt = no warp.
  std::optional<std::array<std::array<double, 2>, 4>> warp_corners_px;
  std::string monitor;  // name or index as text; empty = preview window
  // The projector's own delay from a swap to light on the film (input lag, milliseconds): the
  // runtime predicts the head to swap + this.
  double display_latency_ms = 0;
};

struct ViewerConfig {
  double ipd_m = 0.064;
  Vec3 default_eye_front{0.0, 0.0, 2.0};  // metres in S
  Vec3 default_eye_back{0.0, 0.0, -2.0};
  OtherSide other_side = OtherSide::kSpectator;
  double crossing_zone_m = 0.15;    // |z| below this: the viewer is inside the film, eyes ease across
  double ease_time_s = 0.5;         // time constant of eye easing (crossing, loss, regain)
  double tracking_timeout_s = 1.0;  // no sample for this long: fall back to the default eyes
  double near_m = 0.05;             // near clip distance from the eye
  double far_m = 200.0;
};

// One fog film of the installation, posed in the room frame R. The film's own screen frame S_i is
// DESIGN.md's S (centre of the film, +x right as seen from its front, +y up, +z to its front).
// The single-film file (`screen`, no `films`) has one film named "screen" with S = R.
struct FilmConfig {
  std::string name = "screen";  // unique within the file
  double width_m = 2.0;
  double height_m = 1.5;
  Vec3 position_m = Vec3::Zero();    // the film's centre in R
  Vec3 rotation_deg = Vec3::Zero();  // S_i's axes in R: about x, then y, then z (fog::make_transform)
  // The top-level section of the file holding this film's touch scanner (the `touch` module's
  // format); empty: the film has no scanner. Default: "touch" for the first film, none for others.
  std::string touch_section;
  Isometry3 T_R_from_S() const;  // film frame S_i -> room frame R
};

// Which cluster rank renders which outputs (`cluster` section; docs/cluster.md). Empty `ranks`:
// no section, outputs are dealt round-robin over however many ranks the job has.
struct ClusterConfig {
  std::vector<std::vector<size_t>> ranks;  // per rank: indices into Installation::outputs
  double frame_timeout_s = 1.5;            // a frame-state broadcast or swap barrier slower than this: a rank is lost
  double startup_timeout_s = 60.0;         // how long the start-up handshake waits for late ranks
  bool liveness = true;                    // a TCP connection between every two ranks (a death known at once)
};

struct Installation {
  int version = 1;
  std::string name;            // free text for logs and the HUD
  std::filesystem::path file;  // the installation file itself (absolute)
  // The first film's size (the only film of a single-film file): what single-film callers use.
  double screen_width_m = 2.0;
  double screen_height_m = 1.5;
  // Every film, at least one; films[0] is the one of screen_width_m/screen_height_m. With one film
  // from a single-film file, S = R (T_R_from_S is the identity).
  std::vector<FilmConfig> films;
  ClusterConfig cluster;
  ViewerConfig viewer;
  std::vector<OutputConfig> outputs;
  std::filesystem::path scene;                // resolved against the installation file's folder
  std::vector<std::filesystem::path> scenes;  // `scene` first, then the optional `scenes` list
  // Where the scenes' model paths may point besides their own folders (`asset_roots`, resolved
  // against this file's folder; `allow_paths_outside`). Pass it to load_scene().
  AssetPathPolicy asset_paths;
  Json raw;  // the whole document, for sections other modules parse (tracking, touch, runtime)

  std::filesystem::path resolve(const std::filesystem::path& relative) const;  // against file's folder
  const OutputConfig* first_output_for(Side side) const;
  // The film named `name`, else nullptr.
  const FilmConfig* film(const std::string& name) const;
  // Film `index`'s pose (S_i -> R); the identity for an index out of range.
  Isometry3 T_R_from_S(size_t film_index) const;
};

// The indices (into installation.outputs) of the outputs rank `rank` of a job of `size` ranks
// renders: the `cluster` section's list, or without one output i goes to rank i % size. An error
// when the section lists a different number of ranks than `size`, or rank is not in 0..size-1.
Result<std::vector<size_t>> outputs_of_rank(const Installation& installation, int rank, int size);
// The installation with only `outputs` (indices into its outputs, in that order; out-of-range ones
// left out): what one rank presents. Films, scenes and everything else stay.
Installation installation_with_outputs(const Installation& installation, std::span<const size_t> outputs);

// Whether `key` is a top-level key the installation reads itself or hands to another module's
// parser (screen, films, outputs, tracking, runtime, ...): never a film's touch section.
bool is_reserved_installation_key(std::string_view key);

// A module that owns a top-level section validates it in the same pass, so every error of the
// file is reported at once. Sections without a parser are kept in `raw` unvalidated.
struct SectionParser {
  std::string key;
  std::function<void(JsonObject& section)> parse;
};

Result<Installation> load_installation(const std::filesystem::path& path, std::span<const SectionParser> sections = {});
// Same, from text already in memory (file name only used for messages and relative paths).
Result<Installation> parse_installation(const std::string& text, const std::filesystem::path& path,
                                        std::span<const SectionParser> sections = {});

// The largest extent (metres) at which a model whose upright bounding box has the proportions of
// `extent` (any unit, all >= 0, not all 0), centred at S's origin, projects inside `fraction` of
// the film (0..1] from both default eyes of `installation`. Used for `fogscreen info --scene-entry`.
double film_fit_size_m(const Vec3& extent, const Installation& installation, double fraction = 0.9);

// The bundled default installation of the build tree, else of the install prefix; empty if neither.
std::filesystem::path default_installation();

}  // namespace fog::scenes
