// Shared by the viewer benches: one off-screen GL context for the process (llvmpipe here), and a
// scene of one model drawn as the benches draw it. A bench that cannot make a context aborts with
// the reason (there is nothing to measure without one).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "fog/scenes/model.hpp"
#include "fog/viewer/gl_context.hpp"
#include "fog/viewer/renderer.hpp"

namespace fog::viewer::bench {

inline GlContext& context() {
  static std::unique_ptr<GlContext> c = [] {
    auto r = create_offscreen_context();
    if (!r) {
      std::fprintf(stderr, "%s\n", r.error().message.c_str());
      std::abort();
    }
    return std::move(*r);
  }();
  (void)c->make_current();
  return *c;
}

// `model` (not owned; it must outlive the content) as the only model, 1 px points of `style`.
inline SceneContent one_model(const scenes::Model& model, const std::string& name, scenes::PointStyle style) {
  SceneContent content;
  SceneModel m;
  m.name = name;
  m.model = std::shared_ptr<const scenes::Model>(&model, [](const scenes::Model*) {});
  m.point_size_px = 1;
  m.point_style = style;
  content.models.push_back(m);
  return content;
}

}  // namespace fog::viewer::bench
