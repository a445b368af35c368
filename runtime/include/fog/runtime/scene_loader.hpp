// Scenes of a live exhibit: a scene file and its models loaded into what the renderer uploads and
// interaction needs, on a helper thread so the frame loop never waits; reload when files change.
// A load that hangs (a model on a dead network share, a FIFO) is abandoned after a timeout: the
// loop and shutdown never wait for it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fog/core/result.hpp"
#include "fog/scenes/model.hpp"
#include "fog/scenes/scene.hpp"
#include "fog/viewer/interaction.hpp"
#include "fog/viewer/renderer.hpp"

namespace fog::runtime {

using FileStamps = std::vector<std::pair<std::filesystem::path, std::filesystem::file_time_type>>;

struct LoadedScene {
  size_t index = 0;  // in the installation's scene list
  scenes::Scene scene;
  viewer::SceneContent content;
  std::vector<viewer::InteractiveModel> interactive;
  FileStamps files;  // the scene file and every model file with their modification times
};

// Loads one scene entry: a model file (scenes::load_model), or an acquisition data set through the
// reconstruction library's flow with its model cache. The model's warnings (a texture left out,
// attributes dropped) are logged, naming the file.
Result<scenes::Model> load_model_entry(const scenes::ModelEntry& entry);

// Reads `scene_file` (model paths confined by `paths`, the installation's asset_roots) and loads
// its models with `load` (default: load_model_entry), placed for a film of `film_height_m`
// (screen.height_m; needed by `fit` entries anchored on the floor). Any thread.
Result<LoadedScene> load_scene_files(const std::filesystem::path& scene_file, size_t index,
                                     const viewer::ModelLoader& load = load_model_entry,
                                     const scenes::AssetPathPolicy& paths = {},
                                     std::optional<double> film_height_m = std::nullopt);
// Whether any of the files changed (or vanished) since they were stamped.
bool files_changed(const FileStamps& files);
// Current stamps of `files` (a vanished file keeps its old stamp).
FileStamps restamp(const FileStamps& files);

// One background load at a time. Main thread only (the load itself runs on its own thread).
class SceneLoader {
 public:
  explicit SceneLoader(double timeout_s = 120.0, viewer::ModelLoader load = load_model_entry,
                       scenes::AssetPathPolicy paths = {}, std::optional<double> film_height_m = std::nullopt);
  // Waits at most 2 s for a running load, then leaves it (it finishes or hangs on its own, discarded).
  ~SceneLoader();
  SceneLoader(const SceneLoader&) = delete;
  SceneLoader& operator=(const SceneLoader&) = delete;

  // Starts loading unless a load is running (then false: the caller logs the dropped request).
  bool request(const std::filesystem::path& file, size_t index, std::string why);
  bool busy() const { return current_ != nullptr; }

  struct Done {
    std::string why;  // what the load was asked for ("SIGHUP", "next scene", ...)
    std::filesystem::path file;
    Result<LoadedScene> result;
    bool abandoned = false;  // timed out: result is an error saying so
  };
  // The finished (or abandoned) load, if any. Steady clock for the timeout.
  std::optional<Done> poll();
  // Blocks until the running load is done, abandoned, or `keep_waiting()` returns false (then
  // nullopt and the load stays running). For the first scene, before frames start.
  std::optional<Done> wait(const std::function<bool()>& keep_waiting);
  // Loads abandoned so far whose threads have not come back.
  size_t hung_loads() const;

 private:
  struct State;
  double timeout_s_;
  viewer::ModelLoader load_;
  scenes::AssetPathPolicy paths_;
  std::optional<double> film_height_m_;
  std::shared_ptr<State> current_;
  std::vector<std::shared_ptr<State>> abandoned_;
};

}  // namespace fog::runtime
