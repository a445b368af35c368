// fogscreen info MODEL... [--json]: what a model file holds (format, counts, attributes, bounds).
// With --scene-entry: a scene entry per model that fits it to the installation's film.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "command.hpp"
#include "fog/core/config.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/scenes/loaders.hpp"
#include "fog/scenes/scene.hpp"

namespace {

struct InfoArgs {
  std::vector<std::string> files;
  bool json = false;
  bool scene_entry = false;
  std::string installation;
  std::string units = "m";
  std::string up_axis = "y";
};

// The entry's units and up axis as the scene parser reads them (same checks, same messages).
fog::Result<fog::scenes::ModelEntry> parse_entry_keys(const std::string& file, const InfoArgs& args) {
  fog::Json units = args.units;
  try {
    size_t used = 0;
    const double v = std::stod(args.units, &used);
    if (used == args.units.size()) units = v;
  } catch (const std::exception&) {
    // A name (m, cm, mm, in): the parser judges it.
  }
  fog::Json scene = {{"models", fog::Json::array({{{"path", file}, {"units", units}, {"up_axis", args.up_axis}}})}};
  fog::scenes::AssetPathPolicy anywhere;
  anywhere.allow_outside = true;
  auto parsed = fog::scenes::parse_scene(scene.dump(), "fogscreen info --scene-entry", anywhere);
  if (!parsed) return parsed.error();
  return parsed->models.front();
}

// {"path", "units", "up_axis", "fit": {"size_m", "anchor": "centre"}} for a model whose upright
// bounding box then fits 90 % of the film from both default eyes.
fog::Json scene_entry(const std::string& file, const fog::scenes::Model& m, fog::scenes::ModelEntry entry,
                      const fog::scenes::Installation& inst) {
  const Eigen::Affine3d upright = entry.placement(m.bounds, inst.screen_height_m);  // no fit yet
  fog::Vec3 lo = fog::Vec3::Constant(INFINITY), hi = -lo;
  for (int c = 0; c < 8; ++c) {
    const fog::Vec3 p =
        upright * fog::Vec3(c & 1 ? m.bounds.max[0] : m.bounds.min[0], c & 2 ? m.bounds.max[1] : m.bounds.min[1],
                            c & 4 ? m.bounds.max[2] : m.bounds.min[2]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double size = fog::scenes::film_fit_size_m(hi - lo, inst);
  // Rounded down to three significant digits, so the entry reads well and still fits.
  // (Divided by an exact power of ten, so the number prints as its three digits.)
  const double digits = std::floor(std::log10(size)) - 2;
  const double scale = std::pow(10.0, std::abs(digits));
  fog::scenes::Fit fit;
  fit.size_m = digits < 0 ? std::floor(size * scale) / scale : std::floor(size / scale) * scale;
  entry.fit = fit;
  fog::Json j = {{"path", file}};
  j.update(fog::scenes::placement_keys_json(entry));
  return j;
}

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
  auto args = std::make_shared<InfoArgs>();
  sub.add_option("models", args->files, "model files")->required();
  sub.add_flag("--json", args->json, "one JSON object per file (one per line)");
  sub.add_flag("--scene-entry", args->scene_entry,
               "print a scene entry per file (one per line) that fits the model to the film");
  sub.add_option("--installation", args->installation,
                 "with --scene-entry: the installation whose film and default eyes to fit (default: the bundled one)");
  sub.add_option("--units", args->units, "with --scene-entry: m, cm, mm, in or metres per file unit")
      ->capture_default_str();
  sub.add_option("--up-axis", args->up_axis, "with --scene-entry: the file's up axis: x, -x, y, -y, z or -z")
      ->capture_default_str();
  return [args]() {
    std::optional<fog::scenes::Installation> inst_file;
    if (args->scene_entry) {
      const std::filesystem::path inst =
          args->installation.empty() ? fog::scenes::default_installation() : std::filesystem::path(args->installation);
      if (inst.empty()) {
        std::fprintf(stderr, "fogscreen info: no --installation given and no bundled default installation found\n");
        return 2;
      }
      auto s = fog::scenes::load_installation(inst);  // its other sections are not needed here
      if (!s) {
        std::fprintf(stderr, "fogscreen info: %s\n", s.error().message.c_str());
        return 2;
      }
      inst_file = std::move(*s);
    }
    int rc = 0;
    for (const auto& f : args->files) {
      fog::scenes::LoadOptions opts;
      opts.load_textures = false;  // counts and presence only; decoding images is not needed
      auto model = fog::scenes::load_model(f, opts);
      if (!model) {
        std::fprintf(stderr, "fogscreen info: %s\n", model.error().message.c_str());
        if (args->json) std::printf("%s\n", fog::Json({{"file", f}, {"error", model.error().message}}).dump().c_str());
        rc = 1;
        continue;
      }
      if (inst_file) {
        auto entry = parse_entry_keys(f, *args);
        if (!entry) {
          std::fprintf(stderr, "fogscreen info: %s\n", entry.error().message.c_str());
          return 2;
        }
        if (model->bounds.empty()) {
          std::fprintf(stderr, "fogscreen info: %s: the model has no points to fit\n", f.c_str());
          rc = 1;
          continue;
        }
        std::printf("%s\n", scene_entry(f, *model, *entry, *inst_file).dump().c_str());
        for (const auto& w : model->warnings) std::fprintf(stderr, "fogscreen info: %s: %s\n", f.c_str(), w.c_str());
        continue;
      }
      auto j = describe(f, *model);
      if (args->json) {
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
