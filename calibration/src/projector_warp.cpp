#include "fog/calibration/projector_warp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "fog/calibration/homography.hpp"
#include "fog/core/config.hpp"
#include "fog/core/file.hpp"
#include "fog/core/strings.hpp"

namespace fog::calibration {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

bool convex(const Corners& c) {
  // All turns of the quad clockwise on the image (pixel y down, as the image's own corners turn),
  // each with a non-trivial area: the rule the installation loader and the renderer apply too.
  for (int i = 0; i < 4; ++i) {
    const Vec2 e1 = c[static_cast<size_t>((i + 1) % 4)] - c[static_cast<size_t>(i)];
    const Vec2 e2 = c[static_cast<size_t>((i + 2) % 4)] - c[static_cast<size_t>((i + 1) % 4)];
    const double z = cross(e1, e2);
    if (!std::isfinite(z) || z < 1e-6 * (e1.squaredNorm() + e2.squaredNorm())) return false;
  }
  return true;
}

}  // namespace

Corners identity_corners(int w, int h) { return {Vec2(0, 0), Vec2(w, 0), Vec2(w, h), Vec2(0, h)}; }

Result<Mat3> corner_pin_homography(int w, int h, const Corners& corners) {
  if (w <= 0 || h <= 0) return Error("corner pin: the output size must be positive");
  if (!convex(corners)) {
    return Error(
        "corner pin: the corners do not form a convex quad in the order top-left, top-right, "
        "bottom-right, bottom-left");
  }
  const Corners from = identity_corners(w, h);
  auto m = homography_dlt({from.begin(), from.end()}, {corners.begin(), corners.end()});
  if (!m.ok()) return m.error().with_context("corner pin");
  return *m;
}

Result<Corners> parse_corners(const std::string& text) {
  const auto parts = split_whitespace(text);
  if (parts.size() != 4) {
    return Error(
        fmt::format("corners '{}': expected 4 'x,y' pairs (top-left top-right bottom-right "
                    "bottom-left), got {}",
                    text, parts.size()));
  }
  Corners c;
  for (size_t i = 0; i < 4; ++i) {
    auto v = parse_number_list(parts[i], ',');
    if (!v || v->size() != 2) return Error(fmt::format("corners: '{}' (corner {}) is not 'x,y'", parts[i], i + 1));
    c[i] = Vec2((*v)[0], (*v)[1]);
  }
  if (!convex(c)) return Error("corners '" + text + "': not a convex quad in the order TL TR BR BL");
  return c;
}

CornerPinEditor::CornerPinEditor(int w, int h, std::optional<Corners> corners, bool mirror_x)
    : width_(w), height_(h), corners_(corners ? *corners : identity_corners(w, h)), mirror_x_(mirror_x) {}

void CornerPinEditor::select(int corner) {
  if (corner >= 0 && corner < 4) selected_ = corner;
}
void CornerPinEditor::select_next() { selected_ = (selected_ + 1) % 4; }

bool CornerPinEditor::pick(const Vec2& p, double radius_px) {
  int best = -1;
  double best_d = radius_px;
  for (int i = 0; i < 4; ++i) {
    const double d = (corners_[static_cast<size_t>(i)] - p).norm();
    if (d <= best_d) {
      best_d = d;
      best = i;
    }
  }
  if (best < 0) return false;
  selected_ = best;
  return true;
}

void CornerPinEditor::move_selected_to(const Vec2& p) {
  Vec2 q(std::clamp(p.x(), -1.0 * width_, 2.0 * width_), std::clamp(p.y(), -1.0 * height_, 2.0 * height_));
  corners_[static_cast<size_t>(selected_)] = q;
  dirty_ = true;
}

void CornerPinEditor::nudge(double dx, double dy) {
  move_selected_to(corners_[static_cast<size_t>(selected_)] + Vec2(dx, dy));
}

void CornerPinEditor::toggle_mirror() {
  mirror_x_ = !mirror_x_;
  dirty_ = true;
}

void CornerPinEditor::reset() {
  corners_ = identity_corners(width_, height_);
  dirty_ = true;
}

bool CornerPinEditor::valid() const { return convex(corners_); }

Status save_output_warp(const std::filesystem::path& file, const std::string& output_name,
                        const std::optional<Corners>& corners, bool mirror_x) {
  auto text = read_file(file, kMaxConfigFileBytes);
  if (!text.ok()) return text.error();
  // The nesting limit first (parse_json checks it before building a tree), then ordered_json,
  // which keeps the members in the order the installer wrote them.
  if (auto checked = parse_json(*text, file.string()); !checked) return checked.error();
  nlohmann::ordered_json root;
  try {
    root = nlohmann::ordered_json::parse(*text, nullptr, true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::parse_error& e) {
    return Error(fmt::format("{}: not valid JSON (byte {}): {}", file.string(), e.byte, e.what()));
  }
  if (!root.is_object() || !root.contains("outputs") || !root["outputs"].is_array()) {
    return Error(file.string() + ": outputs: missing (no output to write the warp into)");
  }
  nlohmann::ordered_json* target = nullptr;
  std::vector<std::string> names;
  for (auto& o : root["outputs"]) {
    if (!o.is_object()) continue;
    const std::string name = o.contains("name") && o["name"].is_string() ? o["name"].get<std::string>() : "";
    names.push_back(name);
    if (name == output_name) target = &o;
  }
  if (!target) {
    std::string hint;
    if (auto dym = did_you_mean(output_name, names)) hint = fmt::format(" (did you mean '{}'?)", *dym);
    return Error(fmt::format("{}: outputs: no output named '{}'{}", file.string(), output_name, hint));
  }
  if (corners) {
    auto arr = nlohmann::ordered_json::array();
    for (const auto& c : *corners) {
      // 1e-4 px rounding keeps the file readable without losing sub-pixel edits.
      arr.push_back({std::round(c.x() * 1e4) / 1e4, std::round(c.y() * 1e4) / 1e4});
    }
    (*target)["warp_corners_px"] = arr;
  } else {
    target->erase("warp_corners_px");
  }
  (*target)["mirror_x"] = mirror_x;
  return write_file_atomic(file, root.dump(2) + "\n");
}

}  // namespace fog::calibration
