// `fogscreen render`: off-screen images of every output of an installation for given eyes (or timed
// eye paths), one per viewer, as the projectors would show them; with --views also what a viewer on
// each side sees. Two eyes, one on each side: each side is rendered for its own viewer. Several
// films: every output of every film, each film planned from the eyes in the room frame R. Used by
// CI, golden tests and for checking an installation without projectors.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "command.hpp"
#include "fog/core/eye_path.hpp"
#include "fog/core/log.hpp"
#include "fog/runtime/check.hpp"
#include "fog/runtime/runtime.hpp"
#include "fog/runtime/scene_loader.hpp"
#include "fog/runtime/site.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/scenes/scene.hpp"
#include "fog/viewer/films.hpp"
#include "fog/viewer/gl_context.hpp"
#include "fog/viewer/image.hpp"
#include "fog/viewer/placement_check.hpp"
#include "fog/viewer/renderer.hpp"
#include "fog/viewer/view_planner.hpp"

namespace fs = std::filesystem;

namespace fog::app {
namespace {

struct RenderArgs {
  std::string installation;
  std::string scene;
  std::vector<std::string> eyes;  // one "X,Y,Z" per viewer (checked by eye_value)
  std::string out;
  bool views = false;
  std::vector<std::string> paths;  // one eye path per viewer
  double fps = 30.0;
  size_t point_budget = viewer::RendererOptions{}.point_budget_per_view;
};

// "X,Y,Z": three finite numbers (metres in S).
const CLI::Validator& eye_value() {
  static const CLI::Validator v(
      [](std::string& s) -> std::string {
        auto parts = CLI::detail::split(s, ',');
        if (parts.size() != 3) return "\"" + s + "\" is not X,Y,Z (three numbers, metres in the screen frame)";
        for (auto& part : parts) {
          if (std::string why = finite()(part); !why.empty()) return why;
        }
        return {};
      },
      "X,Y,Z", "eye");
  return v;
}

Vec3 parse_eye(const std::string& s) {
  const auto parts = CLI::detail::split(s, ',');
  return Vec3(std::stod(parts[0]), std::stod(parts[1]), std::stod(parts[2]));
}

std::string frame_suffix(std::optional<size_t> frame) {
  if (!frame) return "";
  char buf[16];
  std::snprintf(buf, sizeof(buf), "_%05zu", *frame);
  return buf;
}

// Renders every output of every film (and with --views both side views of each film), each film
// from its own plan; the scene's models are placed in R and moved into each film's S_i.
Status render_frame(viewer::Renderer& renderer, const scenes::Installation& inst,
                    std::span<const viewer::FilmGeometry> films, std::span<const viewer::SceneModel> models_in_room,
                    const std::vector<viewer::ViewPlan>& plans, const fs::path& out, bool views,
                    std::optional<size_t> frame) {
  int slot = 0;
  std::optional<size_t> placed;  // the film the renderer's models are placed for
  auto place = [&](size_t film) -> Status {
    if (placed == film || films.size() == 1) return {};
    if (Status s = viewer::place_scene_for_film(renderer, models_in_room, films[film]); !s) return s;
    placed = film;
    return {};
  };
  for (const auto& output : inst.outputs) {
    const size_t film = output.film_index < films.size() ? output.film_index : 0;
    if (Status s = place(film); !s) return s;
    const auto& planned = plans[film].view(output.view);
    const auto spec = viewer::make_film_view_spec(inst, output, planned);
    auto view = renderer.render_view(spec, slot);
    if (!view) return view.error();
    auto image = renderer.render_output_image(*view, output);
    if (!image) return image.error();
    const fs::path file = out / (output.name + frame_suffix(frame) + ".png");
    if (Status s = viewer::write_png(file, *image); !s) return s;
    const int owner = planned.owner;
    log().info("wrote {} ({}{} view, eye {:.3f},{:.3f},{:.3f}{}{}{})", file.string(),
               films.size() > 1 ? films[film].name + " " : std::string(), to_string(output.view), spec.eye_m.x(),
               spec.eye_m.y(), spec.eye_m.z(), owner >= 0 ? fmt::format(", viewer {}", owner) : "",
               output.mirror_x ? ", mirrored" : "", output.warp_corners_px ? ", warped" : "");
  }
  if (!views) return {};
  for (size_t film = 0; film < films.size(); ++film) {
    if (Status s = place(film); !s) return s;
    for (Side side : {Side::kFront, Side::kBack}) {
      const scenes::OutputConfig* first = nullptr;
      for (const auto& o : inst.outputs) {
        if (o.film_index == film && o.view == side && !first) first = &o;
      }
      scenes::OutputConfig plain;
      if (first) plain = *first;
      plain.view = side;
      plain.film_index = film;
      plain.mirror_x = false;
      plain.warp_corners_px.reset();
      // What a viewer sees is one image: stereo packing belongs to the projector output.
      plain.stereo = scenes::StereoMode::kMono;
      auto view = renderer.render_view(viewer::make_film_view_spec(inst, plain, plans[film].view(side)), slot);
      if (!view) return view.error();
      auto image = renderer.read_view(*view);
      if (!image) return image.error();
      // One film: front.png / back.png as always; several: view-<film>-front.png (not to be taken
      // for an output named <film>-front).
      const std::string name = (films.size() > 1 ? "view-" + films[film].name + "-" : std::string()) + to_string(side);
      const fs::path file = out / (name + frame_suffix(frame) + ".png");
      if (Status s = viewer::write_png(file, *image); !s) return s;
      log().info("wrote {}", file.string());
    }
  }
  return {};
}

int run_render(const RenderArgs& args) {
  fs::path inst_path = args.installation.empty() ? runtime::default_installation() : fs::path(args.installation);
  if (inst_path.empty()) {
    log().error("render: no --installation given and no bundled default installation found");
    return 1;
  }
  // The same reader and validation as `run`: a file render accepts, run accepts.
  auto site = runtime::load_site_with_scenes(inst_path);
  if (!site) {
    log().error("{}", site.error().message);
    return 1;
  }
  const scenes::Installation* inst = &site->installation;
  if (inst->outputs.empty()) {
    log().error("{}: outputs: the installation has no outputs to render", inst_path.string());
    return 1;
  }
  const fs::path scene_path = args.scene.empty() ? inst->scene : fs::path(args.scene);
  if (scene_path.empty()) {
    log().error("{}: scene: no scene in the installation and no --scene given", inst_path.string());
    return 1;
  }
  auto scene = scenes::load_scene(scene_path, inst->asset_paths);
  if (!scene) {
    log().error("{}", scene.error().message);
    return 1;
  }
  std::vector<EyePath> paths;  // viewer i walks paths[i]
  for (const auto& file : args.paths) {
    auto p = load_eye_path(file);
    if (!p) {
      log().error("{}", p.error().message);
      return 1;
    }
    paths.push_back(std::move(*p));
  }
  if (paths.empty() && args.eyes.empty()) {
    log().error("render: give --eye X,Y,Z (metres in the screen frame) or --path FILE, once per viewer");
    return 1;
  }
  if (!paths.empty() && !args.eyes.empty()) {
    log().error("render: give either --eye or --path (each once per viewer), not both");
    return 1;
  }
  if (args.fps <= 0) {
    log().error("render: --fps must be positive");
    return 1;
  }

  auto content = viewer::load_scene_content(*scene, runtime::load_model_entry, inst->screen_height_m);
  if (!content) {
    log().error("{}", content.error().message);
    return 1;
  }
  for (const auto& w : viewer::placement_warnings(*content, *inst)) log().warn("{}: {}", scene_path.string(), w);
  auto context = viewer::create_offscreen_context();
  if (!context) {
    log().error("{}", context.error().message);
    return 1;
  }
  log().debug("render: {}", (*context)->description());
  viewer::RendererOptions options;
  options.point_budget_per_view = args.point_budget;
  auto renderer = viewer::Renderer::create(**context, options);
  if (!renderer) {
    log().error("{}", renderer.error().message);
    return 1;
  }
  int last_percent = -1;
  Status uploaded = (*renderer)->set_scene(*content, [&](double f) {
    const int percent = static_cast<int>(f * 100);
    if (percent / 10 != last_percent / 10) log().info("preparing the scene: {}%", percent);
    last_percent = percent;
  });
  if (!uploaded) {
    log().error("{}", uploaded.error().message);
    return 1;
  }
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec) {
    log().error("render: cannot create {}: {}", args.out, ec.message());
    return 1;
  }

  // The ownership rules of `run`: each side is owned by the viewer on it (with two on one side, the
  // site's tracking.owner_policy); a side without a viewer shows viewer.other_side.
  // Several films: the eyes are in the room frame R, and each film plans its own two sides from
  // them in its S_i (a viewer between two films is on the back of one and the front of the
  // other). One film: R = S.
  const viewer::ViewPlannerOptions planner_options = runtime::view_planner_options(*site);
  const auto films = viewer::film_geometry(*inst);
  if (paths.empty()) {
    std::vector<viewer::ViewPlan> plans;
    for (const auto& film : films) {
      std::vector<Vec3> eyes;
      for (const auto& e : args.eyes) eyes.push_back(viewer::eye_in_film(film, parse_eye(e)).eye_m);
      plans.push_back(viewer::ViewPlanner::plan_static(planner_options, eyes));
    }
    if (Status s = render_frame(**renderer, *inst, films, content->models, plans, args.out, args.views, std::nullopt);
        !s) {
      log().error("{}", s.error().message);
      return 1;
    }
    return 0;
  }
  // A sequence: the planner sees the paths as a tracker would, one sample per viewer and frame, so
  // crossings and changes of owner ease exactly as they would live. Time stamps are synthetic, so
  // the output is deterministic. The sequence lasts as long as the longest path (a shorter one
  // holds its last key).
  std::vector<viewer::ViewPlanner> planners(films.size(), viewer::ViewPlanner(planner_options));
  double duration_s = 0;
  for (const auto& p : paths) duration_s = std::max(duration_s, p.duration_s());
  const size_t frames = static_cast<size_t>(std::floor(duration_s * args.fps + 1e-9)) + 1;
  const double t0 = paths.front().keys().front().t_s;
  for (size_t i = 0; i < frames; ++i) {
    const double t = t0 + static_cast<double>(i) / args.fps;
    const Time stamp = time_from_seconds(t);
    std::vector<viewer::ViewerSample> viewers;
    for (size_t k = 0; k < paths.size(); ++k) viewers.push_back({int(k), stamp, paths[k].at(t - t0), 0.0});
    std::vector<viewer::ViewPlan> plans;
    for (size_t f = 0; f < films.size(); ++f) {
      plans.push_back(planners[f].update(stamp, viewer::samples_in_film(films[f], viewers)));
    }
    if (Status s = render_frame(**renderer, *inst, films, content->models, plans, args.out, args.views, i); !s) {
      log().error("{}", s.error().message);
      return 1;
    }
  }
  log().info("render: {} frames at {} fps ({} viewers)", frames, args.fps, paths.size());
  return 0;
}

}  // namespace

FOG_COMMAND(render, "render", "Render every output of an installation off-screen to PNG files", [](CLI::App& sub) {
  auto args = std::make_shared<RenderArgs>();
  sub.add_option("--installation", args->installation, "installation file (default: the bundled one)");
  sub.add_option("--scene", args->scene, "scene file (default: the installation's scene)");
  sub.add_option("--eye", args->eyes,
                 "tracked eye midpoint X,Y,Z in metres (screen frame; with several films the room frame); once "
                 "per viewer (two: one on each side)")
      ->allow_extra_args(false)
      ->check(eye_value());
  sub.add_option("--out", args->out, "output folder")->required()->check(writable_dir());
  sub.add_flag("--views", args->views, "also write front.png and back.png (what each side's viewer sees)");
  sub.add_option("--path", args->paths, "timed eye path file: render a sequence instead of one frame; once per viewer")
      ->allow_extra_args(false);
  sub.add_option("--fps", args->fps, "frames per second of a --path sequence")
      ->capture_default_str()
      ->check(finite_range(0.001, 1000));
  sub.add_option("--point-budget", args->point_budget, "points drawn per view for level-of-detail clouds")
      ->capture_default_str();
  return [args] { return run_render(*args); };
});

}  // namespace fog::app
