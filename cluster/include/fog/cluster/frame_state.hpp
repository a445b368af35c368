// The state the device rank (rank 0) of a cluster job hands every other rank once per frame, so
// that every rank renders the same frame from the same inputs: time, viewers, the planned eye of
// each output, the interaction state and a pending scene load. A versioned, bounded binary codec
// (little-endian; docs/cluster.md "Frame state"). Plain values and pure functions: thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/core/side.hpp"

namespace fog::cluster {

inline constexpr uint16_t kFrameStateVersion = 1;
// The default (and largest accepted) encoded size: far above a real frame (a few hundred bytes).
inline constexpr size_t kMaxFrameStateBytes = 1u << 20;
// Per-list limits the decoder enforces before it allocates anything.
inline constexpr uint32_t kMaxViewers = 64;
inline constexpr uint32_t kMaxOutputViews = 256;
inline constexpr uint32_t kMaxModels = 4096;
inline constexpr uint32_t kMaxTouches = 256;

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

struct TouchState {
  int32_t id = 0;
  uint32_t film = 0;  // index into Installation::films
  Side side = Side::kFront;
  Vec2 position_m = Vec2::Zero();  // on the film, in its S_i (x, y)
  int32_t viewer_id = -1;          // the viewer the touch is attributed to; -1: none
  bool operator==(const TouchState&) const = default;
};

struct FrameState {
  uint64_t frame = 0;  // frame index, counted by the device rank
  double time_s = 0;   // the frame's time (device rank's clock, seconds since the job started)
  std::vector<ViewerState> viewers;
  std::vector<OutputView> views;  // every output of every rank
  std::vector<ModelPose> models;  // the current scene's models, in scene order
  int32_t scene_index = 0;        // the scene every rank shows this frame
  std::vector<TouchState> touches;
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
