// The state the device rank (rank 0) of a cluster job hands every other rank once per frame, so
// that every rank renders the same frame from the same inputs: time, viewers, the planned eye of
// each output, the interaction state and a pending scene load. A versioned, bounded binary codec
// (little-endian; docs/cluster.md "Frame state"). Plain values and pure functions: thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/core/side.hpp"

namespace fog::cluster {

inline constexpr uint16_t kFrameStateVersion = 2;
// The default (and largest accepted) encoded size: far above a real frame (a few hundred bytes).
inline constexpr size_t kMaxFrameStateBytes = 1u << 20;
// Per-list limits the decoder enforces before it allocates anything.
inline constexpr uint32_t kMaxViewers = 64;
inline constexpr uint32_t kMaxOutputViews = 256;
inline constexpr uint32_t kMaxModels = 4096;
inline constexpr uint32_t kMaxTouches = 256;
inline constexpr uint32_t kMaxFilms = 64;
inline constexpr uint32_t kMaxKeys = 64;
inline constexpr uint32_t kMaxHudLines = 64;
inline constexpr uint32_t kMaxHudLineBytes = 512;

// One tracked viewer's sample of this frame.
struct ViewerState {
  int32_t id = 0;
  Vec3 eye_m = Vec3::Zero();  // eye midpoint in the room frame R
  double ipd_m = 0;           // 0: the installation's viewer.ipd_m
  bool operator==(const ViewerState&) const = default;
};

// What one output shows this frame: the plan's result for its film and side, easing applied.
struct OutputView {
  uint32_t output = 0;        // index into Installation::outputs
  Vec3 eye_m = Vec3::Zero();  // eye midpoint in that output's film frame S_i
  double intensity = 1.0;     // 0..1
  double ipd_m = 0;           // 0: the installation's viewer.ipd_m
  bool operator==(const OutputView&) const = default;
};

// A model's pose: model -> R, row-major 3x4 (rotation with uniform scale, then translation).
struct ModelPose {
  std::array<double, 12> affine{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  bool visible = true;
  bool operator==(const ModelPose&) const = default;
};

// One side's view of a film's plan (viewer::PlannedView): what every rank renders and what the
// exhibits of every rank see.
struct PlanView {
  Vec3 eye_m = Vec3::Zero();  // in the film's S_i
  double intensity = 1.0;
  double ipd_m = 0;
  uint8_t source = 2;  // viewer::EyeSource (0 tracked .. 4 off); 2: spectator
  bool easing = false;
  int32_t owner = -1;
  bool operator==(const PlanView&) const = default;
};
// One film's plan this frame (viewer::ViewPlan).
struct FilmPlan {
  uint8_t tracked_side = 2;       // 0 front, 1 back, 2 none
  std::array<PlanView, 2> views;  // front, back
  bool operator==(const FilmPlan&) const = default;
};

// One touch event of this frame (down, move or up), as the device rank attributed and picked it.
struct TouchState {
  int32_t id = 0;
  uint32_t film = 0;  // index into Installation::films
  Side side = Side::kFront;
  Vec2 position_m = Vec2::Zero();  // on the film, in its S_i (x, y)
  int32_t viewer_id = -1;          // the viewer the touch is attributed to; -1: none
  uint8_t phase = 0;               // viewer::TouchPhase: 0 down, 1 move, 2 up
  Vec3 eye_m = Vec3::Zero();       // the ray's origin (the side's eye), in the film's S_i
  double stamp_s = 0;              // the event's time, on the state's clock (time_s)
  int32_t model = -1;              // the model picked; -1: none
  Vec3 hit_m = Vec3::Zero();       // where the ray enters it (R), with `model`
  Vec3 hit_model = Vec3::Zero();   // the same point in the model's own frame
  bool operator==(const TouchState&) const = default;
};

struct FrameState {
  uint64_t frame = 0;  // frame index, counted by the device rank
  double time_s = 0;   // the frame's time (device rank's clock, seconds since the job started)
  std::vector<ViewerState> viewers;
  std::vector<OutputView> views;    // every output of every rank
  std::vector<ModelPose> models;    // the current scene's models, in scene order
  int32_t scene_index = 0;          // the scene every rank shows this frame
  std::vector<TouchState> touches;  // this frame's touch events, in order
  std::vector<FilmPlan> plans;      // per film (Installation::films order)
  std::vector<uint8_t> keys;        // this frame's key actions (viewer::KeyAction), in order
  bool hud_visible = false;
  std::vector<std::string> hud;  // the device rank's HUD lines (every rank shows them)
  // A scene load the device rank asks for: every rank loads scene `load_scene_index` once it sees
  // a new `load_generation`; the switch happens when ClusterSync::all_loaded says every rank has
  // it (docs/cluster.md). -1: no load asked for yet.
  int32_t load_scene_index = -1;
  uint32_t load_generation = 0;
  bool quit = false;  // the job ends after this frame
  bool operator==(const FrameState&) const = default;
};

// Encodes `state`; an error when it would exceed `max_bytes` or a list exceeds its limit.
Result<std::vector<uint8_t>> encode_frame_state(const FrameState& state, size_t max_bytes = kMaxFrameStateBytes);
// Decodes one encoded state. Garbage, a truncated buffer, a wrong version, counts over the limits,
// non-finite numbers or bytes left over give an error naming the byte offset; never crashes.
Result<FrameState> decode_frame_state(std::span<const uint8_t> bytes, size_t max_bytes = kMaxFrameStateBytes);

}  // namespace fog::cluster
