// fogscreen info MODEL... [--json]: what a model file holds (format, counts, attributes, bounds).
#include <cstdio>

#include "command.hpp"
#include "fog/core/config.hpp"
#include "fog/scenes/loaders.hpp"

namespace {

fog::Json describe(const std::string& file, const fog::scenes::Model& m) {
  auto arr = [](const std::array<float, 3>& a) { return fog::Json::array({a[0], a[1], a[2]}); };
  fog::Json j = {{"file", file},
                 {"format", m.format},
                 {"points", m.point_count()},
                 {"triangles", m.triangle_count()},
                 {"has_colors", m.has_colors()},
                 {"has_normals", m.has_normals()},
                 {"has_textures", m.has_textures()},
                 {"has_uvs", !m.uvs.empty()},
                 {"textures", m.textures.size()},
                 {"dropped_non_finite", m.dropped_non_finite},
                 {"bbox_min", m.bounds.empty() ? fog::Json::array() : arr(m.bounds.min)},
                 {"bbox_max", m.bounds.empty() ? fog::Json::array() : arr(m.bounds.max)},
                 {"metadata", m.metadata},
                 {"warnings", m.warnings}};
  return j;
}

}  // namespace

FOG_COMMAND(info, "info", "Describe model files (PLY, PCD, OBJ, glTF): counts, attributes, bounds", [](CLI::App& sub) {
  auto files = std::make_shared<std::vector<std::string>>();
  auto json = std::make_shared<bool>(false);
  sub.add_option("models", *files, "model files")->required();
  sub.add_flag("--json", *json, "one JSON object per file (one per line)");
  return [files, json]() {
    int rc = 0;
    for (const auto& f : *files) {
      fog::scenes::LoadOptions opts;
      opts.load_textures = false;  // counts and presence only; decoding images is not needed
      auto model = fog::scenes::load_model(f, opts);
      if (!model) {
        std::fprintf(stderr, "fogscreen info: %s\n", model.error().message.c_str());
        if (*json) std::printf("%s\n", fog::Json({{"file", f}, {"error", model.error().message}}).dump().c_str());
        rc = 1;
        continue;
      }
      auto j = describe(f, *model);
      if (*json) {
        std::printf("%s\n", j.dump().c_str());
        continue;
      }
      std::printf(
          "%s\n  format      %s\n  points      %zu%s\n  triangles   %zu\n  colours     %s\n  normals     %s\n"
          "  textures    %zu\n",
          f.c_str(), model->format.c_str(), model->point_count(),
          model->dropped_non_finite
              ? (" (" + std::to_string(model->dropped_non_finite) + " non-finite dropped)").c_str()
              : "",
          model->triangle_count(), model->has_colors() ? "yes" : "no", model->has_normals() ? "yes" : "no",
          model->textures.size());
      if (!model->bounds.empty()) {
        const auto& b = model->bounds;
        std::printf("  bounds      [%.3f, %.3f, %.3f] .. [%.3f, %.3f, %.3f]\n", b.min[0], b.min[1], b.min[2], b.max[0],
                    b.max[1], b.max[2]);
      }
      for (const auto& w : model->warnings) std::printf("  warning     %s\n", w.c_str());
    }
    return rc;
  };
});
