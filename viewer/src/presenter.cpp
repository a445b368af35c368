// The presenters: GLFW windows and off-screen images, drawn by one compositor (preview tiles,
// labels, HUD, view overlays) through the renderer's canvas, so both look the same.
#include "fog/viewer/presenter.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "fog/core/log.hpp"
#include "fog/viewer/films.hpp"
#include "fog/viewer/hud.hpp"
#include "fog/viewer/projection.hpp"

namespace fog::viewer {

// ---------------------------------------------------------------------------------------------
// Layout

std::string output_label(const scenes::OutputConfig& output) {
  std::string extras;
  if (output.mirror_x) extras += ", mirrored";
  if (output.warp_corners_px) extras += ", warped";
  if (output.stereo != scenes::StereoMode::kMono) extras += std::string(", ") + scenes::to_string(output.stereo);
  return fmt::format("{} ({} view{})", output.name, to_string(output.view), extras);
}

std::vector<Tile> tile_outputs(const scenes::Installation& inst, std::array<int, 2> canvas) {
  std::vector<Tile> tiles;
  double total_w = 0, max_h = 0;
  for (const auto& o : inst.outputs) {
    total_w += o.size_px[0];
    max_h = std::max<double>(max_h, o.size_px[1]);
  }
  if (total_w <= 0 || max_h <= 0) return tiles;
  const double scale = std::min(canvas[0] / total_w, std::max(1, canvas[1] - kLabelBarPx) / max_h);
  const double used_w = total_w * scale;
  double x = (canvas[0] - used_w) / 2;
  for (size_t i = 0; i < inst.outputs.size(); ++i) {
    const auto& o = inst.outputs[i];
    Tile t;
    t.output = i;
    const int w = std::max(1, static_cast<int>(std::floor(o.size_px[0] * scale)));
    const int h = std::max(1, static_cast<int>(std::floor(o.size_px[1] * scale)));
    t.rect = {static_cast<int>(std::round(x)), kLabelBarPx, w, h};
    t.label = output_label(o);
    tiles.push_back(t);
    x += o.size_px[0] * scale;
  }
  return tiles;
}

std::array<int, 2> preview_canvas_size(const scenes::Installation& inst, int max_width) {
  double total_w = 0, max_h = 0;
  for (const auto& o : inst.outputs) {
    total_w += o.size_px[0];
    max_h = std::max<double>(max_h, o.size_px[1]);
  }
  const double scale = total_w > max_width ? max_width / total_w : 1.0;
  int w = static_cast<int>(std::ceil(total_w * scale)), h = static_cast<int>(std::ceil(max_h * scale)) + kLabelBarPx;
  w += w % 2;
  h += h % 2;
  return {std::max(w, 2), std::max(h, 2)};
}

// ---------------------------------------------------------------------------------------------
// The compositor

namespace {

// A tile's label, at most `max_width_px` wide so that the labels of narrow tiles (many outputs
// side by side) do not run into each other: the full label, else the output's name alone, at the
// large font if it fits, else the small one, else cut.
Image label_image(const std::string& text, const std::string& short_text, int max_width_px) {
  std::string shown = text;
  int scale = 2;
  auto width = [&](const std::string& t, int sc) { return text_size_px(t, sc)[0] + 8; };
  for (const auto& [t, sc] :
       {std::pair{text, 2}, std::pair{short_text, 2}, std::pair{text, 1}, std::pair{short_text, 1}}) {
    shown = t;
    scale = sc;
    if (width(t, sc) <= max_width_px) break;
  }
  const auto size = text_size_px(shown, scale);
  Image im{std::max(1, std::min(size[0] + 8, max_width_px)), kLabelBarPx - 2, {}};
  im.rgba.assign(static_cast<size_t>(im.width) * im.height * 4, 0);
  draw_text(im, 4, (im.height - size[1]) / 2, shown, {230, 230, 230, 255}, scale);
  return im;
}

Image mirrored(const Image& in) {
  Image out = in;
  for (int y = 0; y < in.height; ++y) {
    for (int x = 0; x < in.width; ++x) std::copy_n(in.pixel(in.width - 1 - x, y), 4, out.pixel(x, y));
  }
  return out;
}

// One renderer's models with several films: the presenter is given each model's pose in R and
// moves the renderer's models into a film's S_i before that film's views (one transform per model,
// nothing uploaded). With one film (S = R) it only passes the transforms on.
class FilmPlacement {
 public:
  explicit FilmPlacement(const scenes::Installation& inst) : films_(film_geometry(inst)) {}
  Status set_scene(Renderer& r, const SceneContent& content) {
    if (Status s = r.set_scene(content); !s) return s;
    room_.clear();
    for (const auto& m : content.models) room_.push_back(m.model_to_screen);
    placed_.reset();  // as given: in R
    return {};
  }
  Status set_model_transform(Renderer& r, size_t model, const Eigen::Affine3d& model_to_room) {
    if (model < room_.size()) room_[model] = model_to_room;
    if (!placed_ || model >= room_.size()) return r.set_model_transform(model, model_to_room);
    return r.set_model_transform(model, model_to_film(films_[*placed_], model_to_room));
  }
  // Before rendering an output of film `film` (its index; out of range: film 0).
  Status place(Renderer& r, size_t film) {
    if (films_.size() <= 1) return {};
    if (film >= films_.size()) film = 0;
    if (placed_ == film) return {};
    for (size_t i = 0; i < room_.size(); ++i) {
      if (Status s = r.set_model_transform(i, model_to_film(films_[film], room_[i])); !s) return s;
    }
    placed_ = film;
    return {};
  }
  // A point of R in the output's film frame.
  Vec3 in_film(const scenes::OutputConfig& output, const Vec3& p_room) const {
    if (films_.size() <= 1) return p_room;
    const size_t film = output.film_index < films_.size() ? output.film_index : 0;
    return films_[film].T_S_from_R() * p_room;
  }

 private:
  std::vector<FilmGeometry> films_;
  std::vector<Eigen::Affine3d> room_;
  std::optional<size_t> placed_;
};

// Draws the overlays of the output's side into its (rendered, maybe re-projected) view.
Status draw_overlays(Renderer& r, const FilmPlacement& films, const PresentFrame& f, const scenes::OutputConfig& output,
                     ViewHandle view) {
  if (!f.overlays) return {};
  const int w = output.size_px[0], h = output.size_px[1];
  for (const auto& o : *f.overlays) {
    if (o.side != output.view || o.image.width <= 0 || o.image.height <= 0) continue;
    double x = o.position[0] * w, y = o.position[1] * h;
    if (o.anchor_m) {
      const auto frustum = r.frustum(view);
      if (!frustum) continue;
      const auto p = project_to_pixel(*frustum, films.in_film(output, *o.anchor_m), w, h);
      if (!p) continue;  // behind the eye
      x = p->x() - o.image.width / 2.0;
      y = p->y() - o.image.height - 4.0;
    }
    const int xi = static_cast<int>(std::lround(x)), yi = static_cast<int>(std::lround(y));
    if (Status s = r.draw_view_overlay(view, o.image, {xi, yi, o.image.width, o.image.height}); !s) return s;
  }
  return {};
}

// Renders the views of `outputs` (at most one per slot: 8), then — once all are done, as close
// to the swap as the frame allows — asks for each output's late eye and re-projects its view, then
// draws each side's overlays. Timing goes to f.timing when set.
Result<std::vector<ViewHandle>> render_views(Renderer& r, FilmPlacement& films, const PresentFrame& f,
                                             const std::vector<size_t>& outputs) {
  const auto& inst = *f.installation;
  std::vector<ViewHandle> views;
  std::vector<size_t> timing_index;
  for (size_t k = 0; k < outputs.size(); ++k) {
    const auto& output = inst.outputs[outputs[k]];
    ViewTiming vt;
    vt.output = outputs[k];
    vt.side = output.view;
    vt.render_start = now();
    const size_t points_before = r.stats().points_drawn;
    if (Status s = films.place(r, output.film_index); !s) return s.error();
    auto view = r.render_view(make_film_view_spec(inst, output, f.planned(output)), static_cast<int>(k));
    if (!view) return view.error();
    vt.points = r.stats().points_drawn - points_before;
    if (f.timing) {
      r.finish();
      vt.render_end = now();
      timing_index.push_back(f.timing->views.size());
      f.timing->views.push_back(vt);
    }
    views.push_back(*view);
  }
  if (f.late_eye) {
    for (size_t k = 0; k < outputs.size(); ++k) {
      const auto& output = inst.outputs[outputs[k]];
      const Time start = now();
      const auto eye = f.late_eye(outputs[k], output);
      if (!eye) continue;
      auto done = r.reproject_view(views[k], *eye);
      if (!done) return done.error();
      if (f.timing && *done) {
        r.finish();
        auto& vt = f.timing->views[timing_index[k]];
        vt.reproject_start = start;
        vt.reproject_end = now();
      }
    }
  }
  for (size_t k = 0; k < outputs.size(); ++k) {
    if (Status s = draw_overlays(r, films, f, inst.outputs[outputs[k]], views[k]); !s) return s.error();
  }
  return views;
}

// The outputs in batches of at most 8 (the renderer's view slots).
std::vector<std::vector<size_t>> batches(const std::vector<size_t>& outputs) {
  std::vector<std::vector<size_t>> out;
  for (size_t i = 0; i < outputs.size(); i += 8) {
    out.emplace_back(outputs.begin() + static_cast<std::ptrdiff_t>(i),
                     outputs.begin() + static_cast<std::ptrdiff_t>(std::min(outputs.size(), i + 8)));
  }
  return out;
}

// Every output tiled on the canvas with its label, then the HUD top-left below the labels.
Status compose_preview(Renderer& r, FilmPlacement& films, const PresentFrame& f, const std::vector<Image>& labels) {
  const auto& inst = *f.installation;
  const auto fb = r.canvas_size_px();
  if (Status s = r.clear_default_framebuffer({0.0, 0.0, 0.0}); !s) return s;
  const auto tiles = tile_outputs(inst, fb);
  std::vector<size_t> all(tiles.size());
  for (size_t ti = 0; ti < tiles.size(); ++ti) all[ti] = ti;
  for (const auto& batch : batches(all)) {
    std::vector<size_t> outputs;
    for (size_t ti : batch) outputs.push_back(tiles[ti].output);
    auto views = render_views(r, films, f, outputs);
    if (!views) return views.error();
    for (size_t k = 0; k < batch.size(); ++k) {
      const size_t ti = batch[k];
      const auto& t = tiles[ti];
      // Viewports count from the bottom-left; tiles from the top-left.
      const std::array<int, 4> vp{t.rect[0], fb[1] - t.rect[1] - t.rect[3], t.rect[2], t.rect[3]};
      if (Status s = r.compose_output((*views)[k], inst.outputs[t.output], vp); !s) return s;
      if (ti < labels.size()) {
        const auto& label = labels[ti];
        if (Status s = r.draw_overlay(label, {t.rect[0], fb[1] - label.height - 1, label.width, label.height}); !s) {
          return s;
        }
      }
    }
  }
  if (f.hud) {
    const auto hud = render_hud_image(*f.hud, 1);
    if (Status s = r.draw_overlay(hud, {8, fb[1] - kLabelBarPx - 8 - hud.height, hud.width, hud.height}); !s) return s;
  }
  return {};
}

// One output full-size, with the HUD; on a rear-projection (mirrored) output the HUD is mirrored
// like the image, so the viewer on the far side reads it (top-left from there).
Status compose_single(Renderer& r, FilmPlacement& films, const PresentFrame& f, size_t output_index) {
  const auto& output = f.installation->outputs[output_index];
  const auto fb = r.canvas_size_px();
  if (Status s = r.clear_default_framebuffer({0.0, 0.0, 0.0}); !s) return s;
  auto views = render_views(r, films, f, {output_index});
  if (!views) return views.error();
  if (Status s = r.compose_output(views->front(), output, {0, 0, fb[0], fb[1]}); !s) return s;
  if (f.hud) {
    auto hud = render_hud_image(*f.hud, std::max(1, fb[1] / 600));
    int x = 8;
    if (output.mirror_x) {
      hud = mirrored(hud);
      x = fb[0] - 8 - hud.width;
    }
    if (Status s = r.draw_overlay(hud, {x, fb[1] - 8 - hud.height, hud.width, hud.height}); !s) return s;
  }
  return {};
}

std::vector<Image> labels_for(const scenes::Installation& inst, std::array<int, 2> canvas) {
  std::vector<Image> labels;
  for (const auto& t : tile_outputs(inst, canvas)) {
    labels.push_back(label_image(t.label, inst.outputs[t.output].name, t.rect[2]));
  }
  return labels;
}

// ---------------------------------------------------------------------------------------------
// Windows

class WindowPresenter final : public Presenter {
 public:
  struct Window {
    std::unique_ptr<GlWindow> window;
    std::unique_ptr<Renderer> renderer;
    std::vector<size_t> outputs;  // indices into installation.outputs
    std::vector<Image> labels;
    std::unique_ptr<FilmPlacement> films;
  };

  ~WindowPresenter() override {
    // Renderers go while their own context is current, then their windows.
    for (auto& w : windows_) {
      if (w->window->make_current().ok()) w->renderer.reset();
      w->window.reset();
    }
  }

  Status add_window(const WindowOptions& wo, std::vector<size_t> outputs, const RendererOptions& ro) {
    auto window = create_window(wo);
    if (!window) return window.error();
    auto w = std::make_unique<Window>();
    w->window = std::move(*window);
    if (Status s = w->window->make_current(); !s) return s;
    auto renderer = Renderer::create(*w->window, ro);
    if (!renderer) return renderer.error();
    w->renderer = std::move(*renderer);
    w->outputs = std::move(outputs);
    w->films = std::make_unique<FilmPlacement>(*installation_);
    log().info("window: {}", w->window->description());
    windows_.push_back(std::move(w));
    return {};
  }

  Status set_scene(const SceneContent& content) override {
    for (auto& w : windows_) {
      if (Status s = w->window->make_current(); !s) return s;
      if (Status s = w->films->set_scene(*w->renderer, content); !s) return s;
    }
    return {};
  }
  Status set_model_transform(size_t model, const Eigen::Affine3d& m) override {
    for (auto& w : windows_) {
      if (Status s = w->films->set_model_transform(*w->renderer, model, m); !s) return s;
    }
    return {};
  }
  Status set_model_visible(size_t model, bool visible) override {
    for (auto& w : windows_) {
      if (Status s = w->renderer->set_model_visible(model, visible); !s) return s;
    }
    return {};
  }

  Status present(const PresentFrame& f) override {
    const auto& inst = *f.installation;
    for (size_t wi = 0; wi < windows_.size(); ++wi) {
      auto& w = *windows_[wi];
      if (Status s = w.window->make_current(); !s) return s;
      auto& r = *w.renderer;
      if (f.point_budget_per_view) r.set_point_budget_per_view(*f.point_budget_per_view);
      const auto fb = w.window->framebuffer_size_px();
      if (fb[0] <= 0 || fb[1] <= 0) continue;  // minimised
      if (preview_) {
        if (w.labels.size() != inst.outputs.size() || fb != labels_canvas_) {
          w.labels = labels_for(inst, fb);
          labels_canvas_ = fb;
        }
        if (Status s = compose_preview(r, *w.films, f, w.labels); !s) return s;
      } else {
        if (Status s = compose_single(r, *w.films, f, w.outputs.front()); !s) return s;
      }
      if (wi == 0 && !screenshot_.empty()) {
        auto shot = r.read_default_framebuffer({0, 0, fb[0], fb[1]});
        const auto file = screenshot_;
        screenshot_.clear();
        if (!shot) return shot.error();
        if (Status s = write_png(file, *shot); !s) return s;
        log().info("screenshot: wrote {} ({}x{})", file.string(), fb[0], fb[1]);
      }
    }
    if (f.before_swap) {
      if (Status s = f.before_swap(); !s) return s;
    }
    for (auto& w : windows_) w->window->swap_buffers();
    if (f.timing) f.timing->swap = now();
    poll_window_events();
    return {};
  }

  std::vector<InputEvent> take_input() override {
    std::vector<InputEvent> out;
    for (auto& w : windows_) {
      auto in = w->window->take_input();
      out.insert(out.end(), in.begin(), in.end());
    }
    return out;
  }
  bool closed() const override {
    for (const auto& w : windows_) {
      if (w->window->should_close()) return true;
    }
    return false;
  }
  // Names the GL renderer too: the runtime keeps `auto` re-projection off on software GL by it.
  std::string describe() const override {
    const std::string gl = windows_.empty() ? std::string() : " on " + windows_.front()->window->description();
    return (preview_ ? std::string("one preview window") : fmt::format("{} full-screen windows", windows_.size())) + gl;
  }
  std::optional<double> refresh_hz() const override {
    std::optional<double> lowest;
    for (const auto& w : windows_) {
      const double hz = w->window->refresh_hz();
      if (hz > 0 && (!lowest || hz < *lowest)) lowest = hz;
    }
    return lowest;
  }
  void request_screenshot(const std::filesystem::path& file) override { screenshot_ = file; }

  bool preview_ = false;
  const scenes::Installation* installation_ = nullptr;  // while create_window_presenter adds windows
  std::vector<std::unique_ptr<Window>> windows_;

 private:
  std::array<int, 2> labels_canvas_{0, 0};
  std::filesystem::path screenshot_;
};

// ---------------------------------------------------------------------------------------------
// Off-screen

class OffscreenPresenter final : public Presenter {
 public:
  ~OffscreenPresenter() override {
    for (FrameSink* s : options_.sinks) {
      if (Status st = s->finish(); !st) log().error("{}", st.error().message);
    }
    renderer_.reset();
  }

  Status init(const scenes::Installation& inst, OffscreenPresenterOptions options) {
    options_ = std::move(options);
    auto context = create_offscreen_context();
    if (!context) return context.error();
    context_ = std::move(*context);
    auto renderer = Renderer::create(*context_, options_.renderer);
    if (!renderer) return renderer.error();
    renderer_ = std::move(*renderer);
    canvas_ = preview_canvas_size(inst, options_.preview_width_px);
    if (Status s = renderer_->set_canvas_size(canvas_); !s) return s;
    labels_ = labels_for(inst, canvas_);
    films_ = std::make_unique<FilmPlacement>(inst);
    return {};
  }

  Status set_scene(const SceneContent& content) override { return films_->set_scene(*renderer_, content); }
  Status set_model_transform(size_t model, const Eigen::Affine3d& m) override {
    return films_->set_model_transform(*renderer_, model, m);
  }
  Status set_model_visible(size_t model, bool visible) override { return renderer_->set_model_visible(model, visible); }

  Status present(const PresentFrame& f) override {
    const auto& inst = *f.installation;
    bool want_outputs = false, want_preview = !screenshot_.empty();
    for (const FrameSink* s : options_.sinks) {
      want_outputs = want_outputs || s->wants_outputs(f);
      want_preview = want_preview || s->wants_preview(f);
    }
    if (f.point_budget_per_view) renderer_->set_point_budget_per_view(*f.point_budget_per_view);
    // The output images and the preview each render the views: the frame's timing is the
    // preview's when there is one (what a window would show), else the outputs'.
    PresentFrame outputs_frame = f;
    if (want_preview) outputs_frame.timing = nullptr;
    if (want_outputs) {
      outputs_.resize(inst.outputs.size());
      std::vector<size_t> all(inst.outputs.size());
      for (size_t i = 0; i < all.size(); ++i) all[i] = i;
      for (const auto& batch : batches(all)) {
        auto views = render_views(*renderer_, *films_, outputs_frame, batch);
        if (!views) return views.error();
        for (size_t k = 0; k < batch.size(); ++k) {
          auto image = renderer_->render_output_image((*views)[k], inst.outputs[batch[k]]);
          if (!image) return image.error();
          outputs_[batch[k]] = std::move(*image);
        }
      }
      if (f.timing && !want_preview) {
        renderer_->finish();
        f.timing->swap = now();
      }
    }
    if (want_preview) {
      if (Status s = compose_preview(*renderer_, *films_, f, labels_); !s) return s;
      if (f.timing) {
        renderer_->finish();
        f.timing->swap = now();
      }
      auto image = renderer_->read_default_framebuffer({0, 0, canvas_[0], canvas_[1]});
      if (!image) return image.error();
      preview_ = std::move(*image);
      if (!screenshot_.empty()) {
        const auto file = screenshot_;
        screenshot_.clear();
        if (Status s = write_png(file, preview_); !s) return s;
        log().info("screenshot: wrote {} ({}x{})", file.string(), canvas_[0], canvas_[1]);
      }
    }
    if (f.before_swap) {
      if (Status s = f.before_swap(); !s) return s;
    }
    FrameImages images{&f, want_outputs ? &outputs_ : nullptr, want_preview ? &preview_ : nullptr};
    for (FrameSink* s : options_.sinks) {
      if (Status st = s->consume(images); !st) return st;
    }
    return {};
  }

  std::string describe() const override { return "off-screen on " + context_->description(); }
  void request_screenshot(const std::filesystem::path& file) override { screenshot_ = file; }

 private:
  OffscreenPresenterOptions options_;
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<FilmPlacement> films_;
  std::array<int, 2> canvas_{0, 0};
  std::vector<Image> labels_;
  std::vector<Image> outputs_;
  Image preview_;
  std::filesystem::path screenshot_;
};

class NullPresenter final : public Presenter {
 public:
  Status set_scene(const SceneContent& content) override {
    models_ = content.models.size();
    return {};
  }
  Status set_model_transform(size_t model, const Eigen::Affine3d&) override { return check(model); }
  Status set_model_visible(size_t model, bool) override { return check(model); }
  Status present(const PresentFrame& f) override { return f.before_swap ? f.before_swap() : Status{}; }
  std::string describe() const override { return "no output (null presenter)"; }
  void request_screenshot(const std::filesystem::path&) override {}

 private:
  Status check(size_t model) const {
    if (model < models_) return {};
    return Error("presenter: no model " + std::to_string(model) + " (the scene has " + std::to_string(models_) + ")");
  }
  size_t models_ = 0;
};

}  // namespace

Result<std::unique_ptr<Presenter>> create_null_presenter() { return std::unique_ptr<Presenter>(new NullPresenter()); }

bool PngSink::due(const PresentFrame& f) const {
  return next_ < times_s_.size() && to_seconds(f.t - t0_) >= times_s_[next_];
}

Status PngSink::consume(const FrameImages& images) {
  if (!due(*images.frame) || !images.outputs || !images.preview) return {};
  const auto& inst = *images.frame->installation;
  for (size_t i = 0; i < inst.outputs.size() && i < images.outputs->size(); ++i) {
    const auto file = folder_ / fmt::format("frame_{:05.1f}s_{}.png", times_s_[next_], inst.outputs[i].name);
    if (Status s = write_png(file, (*images.outputs)[i]); !s) return s;
    written_.push_back(file);
  }
  const auto preview = folder_ / fmt::format("frame_{:05.1f}s_preview.png", times_s_[next_]);
  if (Status s = write_png(preview, *images.preview); !s) return s;
  ++next_;
  return {};
}

Result<std::unique_ptr<Presenter>> create_window_presenter(const scenes::Installation& inst,
                                                           WindowPresenterOptions options) {
  auto p = std::make_unique<WindowPresenter>();
  p->installation_ = &inst;
  bool all_monitors = !inst.outputs.empty();
  for (const auto& o : inst.outputs) all_monitors = all_monitors && !o.monitor.empty();
  p->preview_ = options.preview || !all_monitors;
  if (p->preview_) {
    WindowOptions wo;
    wo.title = options.title + " - preview";
    wo.size_px = preview_canvas_size(inst);
    wo.visible = options.visible;
    std::vector<size_t> all(inst.outputs.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = i;
    if (Status s = p->add_window(wo, all, options.renderer); !s) return s.error();
  } else {
    for (size_t i = 0; i < inst.outputs.size(); ++i) {
      WindowOptions wo;
      wo.title = options.title + " - " + inst.outputs[i].name;
      wo.size_px = inst.outputs[i].size_px;
      wo.monitor = inst.outputs[i].monitor;
      wo.visible = options.visible;
      wo.quad_buffer_stereo = inst.outputs[i].stereo == scenes::StereoMode::kQuadBuffer;
      wo.vsync = i == 0;  // one vsync per frame, not one per window
      if (Status s = p->add_window(wo, {i}, options.renderer); !s) {
        return s.error().with_context("output " + inst.outputs[i].name);
      }
    }
  }
  return std::unique_ptr<Presenter>(std::move(p));
}

Result<std::unique_ptr<Presenter>> create_offscreen_presenter(const scenes::Installation& inst,
                                                              OffscreenPresenterOptions options) {
  auto p = std::make_unique<OffscreenPresenter>();
  if (Status s = p->init(inst, std::move(options)); !s) return s.error();
  return std::unique_ptr<Presenter>(std::move(p));
}

}  // namespace fog::viewer
