// One head sample: where the tracked viewer's eye midpoint is, when it was seen, and how sure the
// source is. Sources deliver these in their own tracker frame (HeadSource::frame()); HeadFilter
// turns them into samples in the screen frame S (DESIGN.md), which is what the renderer consumes.
#pragma once

#include <optional>

#include <Eigen/Geometry>

#include "fog/core/geometry.hpp"
#include "fog/core/side.hpp"
#include "fog/core/time.hpp"

namespace fog::tracking {

struct HeadSample {
  Time stamp{};                                   // steady clock, taken when the sample arrived
  Vec3 position_m = Vec3::Zero();                 // eye midpoint (metres): tracker frame from a
                                                  // source, screen frame S after HeadFilter
  std::optional<Eigen::Quaterniond> orientation;  // head orientation when the source measures it
  double confidence = 1.0;                        // 0..1; sources without a measure report 1
  Side side = Side::kFront;                       // side of the film (meaningful in S only)
  // The source's own name for this head, where it has one: marker id (camera-marker), sensor
  // (VRPN), port index (opentrack), path index (simulated); -1 where heads are told apart only by
  // where they are (camera-face).
  int target = -1;
  // Persistent viewer id (0, 1, ...), given by MultiHeadFilter; -1 from a source. A replay of
  // filtered samples carries the recorded id, which the filter keeps.
  int viewer_id = -1;
};

// The frame a source's positions are given in.
enum class SampleFrame {
  kTracker,  // the tracker's own frame: tracker->S transform applies (camera, opentrack, VRPN)
  kScreen,   // already in S (simulated path, replay of filtered samples)
};
inline const char* to_string(SampleFrame f) { return f == SampleFrame::kTracker ? "tracker" : "screen"; }

}  // namespace fog::tracking
