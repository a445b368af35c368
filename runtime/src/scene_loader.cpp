#include "fog/runtime/scene_loader.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "fog/core/log.hpp"
#include "fog/core/time.hpp"
#include "fog/reconstruction/flows.hpp"
#include "fog/scenes/loaders.hpp"

namespace fs = std::filesystem;

namespace fog::runtime {

namespace {
std::optional<fs::file_time_type> mtime(const fs::path& p) {
  std::error_code ec;
  auto t = fs::last_write_time(p, ec);
  if (ec) return std::nullopt;
  return t;
}
// Abandoned loads whose threads are still out: past this many, new loads are refused, so a share
// that hangs every open cannot pile up threads all day.
constexpr size_t kMaxHungLoads = 4;
}  // namespace

Result<scenes::Model> load_model_entry(const scenes::ModelEntry& entry) {
  if (!entry.dataset.empty()) {
    reconstruction::FlowOptions options;
    options.params = entry.params;
    return reconstruction::build_model_cached(entry.dataset, entry.flow, options);
  }
  scenes::LoadOptions options;
  int last_tenth = -1;
  options.progress = [&](double f) {
    const int tenth = static_cast<int>(f * 10);
    if (tenth != last_tenth) log().debug("loading {}: {}%", entry.path.string(), tenth * 10);
    last_tenth = tenth;
  };
  auto model = scenes::load_model(entry.path, options);
  if (model) {
    for (const auto& w : model->warnings) log().warn("{}: {}", entry.path.string(), w);
  }
  return model;
}

Result<LoadedScene> load_scene_files(const fs::path& scene_file, size_t index, const viewer::ModelLoader& load,
                                     const scenes::AssetPathPolicy& paths, std::optional<double> film_height_m) {
  LoadedScene out;
  out.index = index;
  // Time stamps first: a file changed while loading is loaded again on the next look.
  if (auto t = mtime(scene_file)) out.files.emplace_back(scene_file, *t);
  auto scene = scenes::load_scene(scene_file, paths);
  if (!scene) return scene.error();
  for (const auto& m : scene->models) {
    if (m.path.empty()) continue;
    if (auto t = mtime(m.path)) out.files.emplace_back(m.path, *t);
  }
  auto content = viewer::load_scene_content(*scene, load, film_height_m);
  if (!content) return content.error();
  for (const auto& m : content->models) {
    viewer::InteractiveModel im;
    im.name = m.name;
    im.model_to_screen = m.model_to_screen;
    const auto& b = m.model->bounds;
    im.bounds_min = Vec3(b.min[0], b.min[1], b.min[2]);
    im.bounds_max = Vec3(b.max[0], b.max[1], b.max[2]);
    out.interactive.push_back(im);
  }
  out.scene = std::move(*scene);
  out.content = std::move(*content);
  return out;
}

bool files_changed(const FileStamps& files) {
  for (const auto& [path, time] : files) {
    auto t = mtime(path);
    if (!t || *t != time) return true;
  }
  return false;
}

FileStamps restamp(const FileStamps& files) {
  FileStamps out;
  for (const auto& [path, time] : files) out.emplace_back(path, mtime(path).value_or(time));
  return out;
}

struct SceneLoader::State {
  std::mutex mutex;
  std::condition_variable cv;
  bool done = false;
  std::optional<Result<LoadedScene>> result;
  std::string why;
  fs::path file;
  Time started{};
};

SceneLoader::SceneLoader(double timeout_s, viewer::ModelLoader load, scenes::AssetPathPolicy paths,
                         std::optional<double> film_height_m)
    : timeout_s_(timeout_s), load_(std::move(load)), paths_(std::move(paths)), film_height_m_(film_height_m) {}

SceneLoader::~SceneLoader() {
  // A load still running gets a short grace period, so a normal exit does not leave its thread
  // working while the process tears down; a hung one is left behind.
  if (!current_) return;
  std::unique_lock lock(current_->mutex);
  current_->cv.wait_for(lock, std::chrono::seconds(2), [&] { return current_->done; });
}

size_t SceneLoader::hung_loads() const {
  size_t n = 0;
  for (const auto& s : abandoned_) {
    std::lock_guard lock(s->mutex);
    n += s->done ? 0 : 1;
  }
  return n;
}

bool SceneLoader::request(const fs::path& file, size_t index, std::string why) {
  if (current_) return false;
  abandoned_.erase(std::remove_if(abandoned_.begin(), abandoned_.end(),
                                  [](const std::shared_ptr<State>& s) {
                                    std::lock_guard lock(s->mutex);
                                    return s->done;
                                  }),
                   abandoned_.end());
  if (abandoned_.size() >= kMaxHungLoads) {
    log().error("scene: not loading {} ({}): {} earlier loads still hang (abandoned); restart the exhibit",
                file.string(), why, abandoned_.size());
    return false;
  }
  auto state = std::make_shared<State>();
  state->why = std::move(why);
  state->file = file;
  state->started = now();
  // Detached: the thread owns a reference to its state, so an abandoned load can finish (or hang)
  // without anyone waiting for it.
  std::thread([state, file, index, load = load_, paths = paths_, film = film_height_m_] {
    auto r = load_scene_files(file, index, load, paths, film);
    std::lock_guard lock(state->mutex);
    state->result.emplace(std::move(r));
    state->done = true;
    state->cv.notify_all();
  }).detach();
  current_ = std::move(state);
  return true;
}

std::optional<SceneLoader::Done> SceneLoader::poll() {
  if (!current_) return std::nullopt;
  std::unique_lock lock(current_->mutex);
  if (current_->done) {
    Done d{current_->why, current_->file, std::move(*current_->result), false};
    lock.unlock();
    current_.reset();
    return d;
  }
  const double running_s = to_seconds(now() - current_->started);
  if (running_s < timeout_s_) return std::nullopt;
  Done d{current_->why, current_->file,
         Error(fmt::format("{}: loading did not finish in {:.1f} s (runtime.scene_load_timeout_s); abandoned",
                           current_->file.string(), timeout_s_)),
         true};
  lock.unlock();
  abandoned_.push_back(std::move(current_));
  return d;
}

std::optional<SceneLoader::Done> SceneLoader::wait(const std::function<bool()>& keep_waiting) {
  while (current_) {
    if (auto d = poll()) return d;
    if (keep_waiting && !keep_waiting()) return std::nullopt;
    std::unique_lock lock(current_->mutex);
    current_->cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return current_->done; });
  }
  return std::nullopt;
}

}  // namespace fog::runtime
