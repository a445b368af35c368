#include "fog/viewer/placement_check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace fog::viewer {

namespace {

std::array<Vec3, 8> box_corners(const BoxS& b) {
  std::array<Vec3, 8> c;
  for (int i = 0; i < 8; ++i) {
    c[i] =
        Vec3(i & 1 ? b.max_m.x() : b.min_m.x(), i & 2 ? b.max_m.y() : b.min_m.y(), i & 4 ? b.max_m.z() : b.min_m.z());
  }
  return c;
}

// A view from one eye: the film's corners, and the four side planes through the eye and the
// film's edges (inward normals).
struct ViewGeometry {
  ScreenCorners corners;
  Vec3 eye;
  std::array<Vec3, 4> side_normals;
  double depth(const Vec3& p) const { return corners.normal().dot(eye - p); }
};

ViewGeometry make_view(Side side, const scenes::Installation& inst, const Vec3& eye) {
  ViewGeometry v;
  v.corners = view_corners(side, inst.screen_width_m, inst.screen_height_m);
  v.eye = eye;
  const Vec3 pa = v.corners.pa, pb = v.corners.pb, pc = v.corners.pc, pd = pb + pc - pa;
  const Vec3 centre = 0.5 * (pa + pd);
  const std::array<std::array<Vec3, 2>, 4> edges{{{pa, pb}, {pb, pd}, {pd, pc}, {pc, pa}}};
  for (int i = 0; i < 4; ++i) {
    Vec3 n = (edges[i][0] - eye).cross(edges[i][1] - eye);
    if (n.dot(centre - eye) < 0) n = -n;
    v.side_normals[i] = n;
  }
  return v;
}

// Whether the box can be seen through the film between the depths near and far (conservative:
// a box no plane separates counts as seen).
bool box_in_view(const ViewGeometry& v, const std::array<Vec3, 8>& corners, double near_m, double far_m) {
  for (const Vec3& n : v.side_normals) {
    if (std::all_of(corners.begin(), corners.end(), [&](const Vec3& p) { return n.dot(p - v.eye) < 0; })) return false;
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& p : corners) {
    lo = std::min(lo, v.depth(p));
    hi = std::max(hi, v.depth(p));
  }
  return hi >= near_m && lo <= far_m;
}

std::string fmt_vec(const Vec3& v) { return fmt::format("({:.2f}, {:.2f}, {:.2f})", v.x(), v.y(), v.z()); }

}  // namespace

std::optional<BoxS> screen_bounds(const SceneModel& model) {
  if (!model.model || model.model->bounds.empty()) return std::nullopt;
  const auto& b = model.model->bounds;
  const BoxS file{Vec3(b.min[0], b.min[1], b.min[2]), Vec3(b.max[0], b.max[1], b.max[2])};
  BoxS out{Vec3::Constant(std::numeric_limits<double>::infinity()),
           Vec3::Constant(-std::numeric_limits<double>::infinity())};
  for (const Vec3& c : box_corners(file)) {
    const Vec3 p = model.model_to_screen * c;
    out.min_m = out.min_m.cwiseMin(p);
    out.max_m = out.max_m.cwiseMax(p);
  }
  return out;
}

ClipRange fit_clip_range(const SceneContent& content, const ScreenCorners& corners, const Vec3& eye_m,
                         double near_limit_m, double far_limit_m) {
  ClipRange r{near_limit_m, far_limit_m};
  const Vec3 vn = corners.normal();
  auto depth = [&](const Vec3& p) { return vn.dot(eye_m - p); };
  // The film is always in range: overlays anchored on it (touch marks) must not be clipped.
  const Vec3 pd = corners.pb + corners.pc - corners.pa;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& p : {corners.pa, corners.pb, corners.pc, pd}) {
    lo = std::min(lo, depth(p));
    hi = std::max(hi, depth(p));
  }
  bool any = false;
  for (const auto& m : content.models) {
    if (!m.visible) continue;
    const auto box = screen_bounds(m);
    if (!box) continue;
    for (const Vec3& c : box_corners(*box)) {
      lo = std::min(lo, depth(c));
      hi = std::max(hi, depth(c));
    }
    any = true;
  }
  if (!any || !std::isfinite(lo) || !std::isfinite(hi)) return r;
  // Far: past the farthest depth, at most the limit, and never closer than twice the near limit.
  r.far_m = std::max(std::min(hi * 1.01, far_limit_m), std::min(near_limit_m * 2, far_limit_m));
  r.near_m = std::clamp(lo * 0.5, near_limit_m, std::max(near_limit_m, r.far_m * 0.5));
  return r;
}

std::vector<std::string> placement_warnings(const SceneContent& content, const scenes::Installation& installation) {
  const auto& v = installation.viewer;
  const std::array<std::pair<Side, Vec3>, 2> eyes{
      {{Side::kFront, v.default_eye_front}, {Side::kBack, v.default_eye_back}}};
  std::array<ViewGeometry, 2> views{make_view(eyes[0].first, installation, eyes[0].second),
                                    make_view(eyes[1].first, installation, eyes[1].second)};
  std::vector<std::string> out;
  for (const auto& m : content.models) {
    const auto box = screen_bounds(m);
    if (!box) continue;
    const auto corners = box_corners(*box);
    std::vector<std::string> problems;
    bool seen = false, seen_without_far = false;
    double nearest_beyond = std::numeric_limits<double>::infinity();
    std::string partly;
    for (size_t i = 0; i < 2; ++i) {
      const auto& view = views[i];
      if (box_in_view(view, corners, v.near_m, v.far_m)) {
        seen = true;
        double hi = -std::numeric_limits<double>::infinity();
        for (const Vec3& c : corners) hi = std::max(hi, view.depth(c));
        if (hi > v.far_m && partly.empty()) {
          partly = fmt::format(
              "reaches {:.1f} m from the default {} eye, beyond viewer.far_m = {:g} m: its far part is clipped", hi,
              to_string(eyes[i].first), v.far_m);
        }
      } else if (box_in_view(view, corners, v.near_m, std::numeric_limits<double>::infinity())) {
        seen_without_far = true;
        double lo = std::numeric_limits<double>::infinity();
        for (const Vec3& c : corners) lo = std::min(lo, view.depth(c));
        nearest_beyond = std::min(nearest_beyond, lo);
      }
    }
    if (!seen && seen_without_far) {
      problems.push_back(fmt::format(
          "lies beyond the far plane ({:.1f} m from the nearest default eye, viewer.far_m = {:g} m) and is not drawn; "
          "give it \"units\" or \"fit\" in the scene, or move it closer",
          nearest_beyond, v.far_m));
    } else if (!seen) {
      problems.push_back(fmt::format(
          "lies outside every view from the default eyes (front {}, back {}): its bounds in S are {} .. {}; "
          "give it \"fit\" in the scene or change position_m",
          fmt_vec(v.default_eye_front), fmt_vec(v.default_eye_back), fmt_vec(box->min_m), fmt_vec(box->max_m)));
    } else if (!partly.empty()) {
      problems.push_back(partly);
    }
    auto inside = [&](const Vec3& p) {
      return (p.array() >= box->min_m.array()).all() && (p.array() <= box->max_m.array()).all();
    };
    // A space around the whole installation (a room the film stands in, both eyes inside) is meant.
    const double hw = installation.screen_width_m / 2, hh = installation.screen_height_m / 2;
    const bool surrounds = inside(v.default_eye_front) && inside(v.default_eye_back) && inside(Vec3(-hw, -hh, 0)) &&
                           inside(Vec3(hw, hh, 0));
    for (const auto& [side, eye] : eyes) {
      if (!surrounds && inside(eye)) {
        problems.push_back(fmt::format(
            "the default {} eye {} is inside its bounds {} .. {}: that viewer stands in the model; give it \"fit\" "
            "or move it",
            to_string(side), fmt_vec(eye), fmt_vec(box->min_m), fmt_vec(box->max_m)));
      }
    }
    if (problems.empty()) continue;
    std::string line = fmt::format("model \"{}\": ", m.name);
    for (size_t i = 0; i < problems.size(); ++i) line += (i ? "; " : "") + problems[i];
    out.push_back(std::move(line));
  }
  return out;
}

std::vector<std::string> model_load_warnings(const SceneContent& content) {
  std::vector<std::string> out;
  for (const auto& m : content.models) {
    if (!m.model) continue;
    for (const auto& w : m.model->warnings) out.push_back(fmt::format("model \"{}\": {}", m.name, w));
  }
  return out;
}

}  // namespace fog::viewer
