// Which face of the fog film: the front (z > 0 in the screen frame S) or the back (z < 0).
#pragma once

namespace fog {

enum class Side { kFront, kBack };
inline const char* to_string(Side side) { return side == Side::kFront ? "front" : "back"; }
inline Side side_of_z(double z_m) { return z_m >= 0 ? Side::kFront : Side::kBack; }

}  // namespace fog
