#include "fog/runtime/check.hpp"

#include <netdb.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <map>
#include <set>

#include <fmt/format.h>

#include "fog/calibration/calibration_check.hpp"
#include "fog/core/config.hpp"
#include "fog/reconstruction/acquisition.hpp"
#include "fog/reconstruction/flows.hpp"
#include "fog/runtime/devices.hpp"
#include "fog/runtime/site.hpp"
#include "fog/scenes/loaders.hpp"
#include "fog/touch/usb_adapter.hpp"
#include "fog/viewer/placement_check.hpp"
#include "fog/viewer/renderer.hpp"

namespace fs = std::filesystem;

namespace fog::runtime {

const char* to_string(Severity severity) { return severity == Severity::kError ? "error" : "warning"; }

std::string format_problem(const Problem& p) {
  std::string out = p.file + ": ";
  if (!p.field.empty()) out += p.field + ": ";
  if (p.severity == Severity::kWarning) out += "warning: ";
  return out + p.message;
}

namespace {

// A JSON path ("touch.scanner.fov_deg", "outputs[1].size_px", "(top level)"), a line:column, or
// "line 12" / "byte 40": what may stand between the file and the message.
bool looks_like_field(const std::string& s) {
  if (s.empty() || s.size() > 200) return false;
  if (s == "(top level)") return true;
  for (const char* prefix : {"line ", "byte ", "offset "}) {
    const size_t n = std::strlen(prefix);
    if (s.compare(0, n, prefix) == 0 && s.size() > n && s.find_first_not_of("0123456789", n) == std::string::npos) {
      return true;
    }
  }
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c)) || c == '"' || c == '(' || c == ',') return false;
  }
  return true;
}

}  // namespace

std::vector<Problem> problems_from_error(const std::string& message, const std::string& default_file,
                                         Severity severity) {
  std::vector<Problem> out;
  size_t begin = 0;
  while (begin <= message.size()) {
    size_t end = message.find('\n', begin);
    if (end == std::string::npos) end = message.size();
    std::string line = message.substr(begin, end - begin);
    begin = end + 1;
    if (line.empty()) continue;
    Problem p{severity, default_file, "", line};
    std::string rest = line;
    if (!default_file.empty() && rest.compare(0, default_file.size(), default_file) == 0 &&
        rest.size() > default_file.size() && rest[default_file.size()] == ':') {
      rest = rest.substr(default_file.size() + 1);
      // "file:12:5: invalid JSON": the position is the field.
      if (!rest.empty() && std::isdigit(static_cast<unsigned char>(rest[0]))) {
        const size_t colon = rest.find(": ");
        if (colon != std::string::npos) {
          p.field = rest.substr(0, colon);
          rest = rest.substr(colon + 2);
        }
      } else if (!rest.empty() && rest[0] == ' ') {
        rest = rest.substr(1);
      }
    } else if (const size_t colon = rest.find(": "); colon != std::string::npos && colon > 0) {
      const std::string first = rest.substr(0, colon);
      // Another file named first (a model, a calibration file); a path has a '/' or a '.'.
      if (first.find_first_of("/.") != std::string::npos && first.find(' ') == std::string::npos) {
        p.file = first;
        rest = rest.substr(colon + 2);
      }
    }
    if (p.field.empty()) {
      const size_t colon = rest.find(": ");
      if (colon != std::string::npos && looks_like_field(rest.substr(0, colon))) {
        p.field = rest.substr(0, colon);
        rest = rest.substr(colon + 2);
      }
    }
    p.message = rest;
    out.push_back(std::move(p));
  }
  return out;
}

size_t SiteReport::errors() const {
  size_t n = 0;
  for (const auto& p : problems) n += p.severity == Severity::kError;
  return n;
}

size_t SiteReport::warnings() const { return problems.size() - errors(); }

bool SiteReport::clean(bool strict) const { return errors() == 0 && (!strict || warnings() == 0); }

namespace {

struct SceneRef {
  fs::path path;      // resolved
  std::string field;  // "scene" or "scenes[i]" in the installation file
};

struct ModelPass {
  const CheckOptions* options = nullptr;               // null: only that the files exist
  const scenes::Installation* installation = nullptr;  // set: placement checked from its default eyes
  std::set<fs::path> loaded;                           // a model named by several scenes is loaded once
  size_t models = 0;
};

std::string no_such_file(const fs::path& path) {
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(path, ec))) return path.string() + ": a link to nothing";
  return path.string() + ": no such file";
}

void check_model(const scenes::Scene& scene, size_t i, ModelPass& pass, std::vector<Problem>& out) {
  const auto& m = scene.models[i];
  const std::string scene_file = scene.file.string();
  const std::string entry = "models[" + std::to_string(i) + "]";
  std::error_code ec;
  if (!m.dataset.empty()) {
    if (!fs::is_directory(m.dataset, ec)) {
      out.push_back({Severity::kError, scene_file, entry + ".dataset", m.dataset.string() + ": no such folder"});
      return;
    }
    if (!fs::exists(m.dataset / "acquisition.json", ec)) {
      out.push_back({Severity::kError, scene_file, entry + ".dataset",
                     m.dataset.string() + ": not an acquisition data set (no acquisition.json)"});
      return;
    }
    ++pass.models;
    if (!pass.options || !pass.options->load_models || !pass.loaded.insert(m.dataset).second) return;
    // Validated, not rebuilt: a stale cache is rebuilt by `run` at the scene's first load.
    if (auto flow = reconstruction::find_flow(m.flow); !flow) {
      out.push_back({Severity::kError, scene_file, entry + ".flow", flow.error().message});
    }
    if (auto ds = reconstruction::load_acquisition(m.dataset); !ds) {
      for (auto& p : problems_from_error(ds.error().message, (m.dataset / "acquisition.json").string())) {
        out.push_back(std::move(p));
      }
    }
    return;
  }
  if (!fs::exists(m.path, ec)) {
    out.push_back({Severity::kError, scene_file, entry + ".path", no_such_file(m.path)});
    return;
  }
  ++pass.models;
  if (!pass.options || !pass.options->load_models || !pass.loaded.insert(m.path).second) return;
  auto model = pass.options->load_model ? pass.options->load_model(m) : scenes::load_model(m.path);
  if (!model) {
    for (auto& p : problems_from_error(model.error().message, m.path.string())) out.push_back(std::move(p));
    return;
  }
  for (const auto& w : model->warnings) out.push_back({Severity::kWarning, m.path.string(), "", w});
  if (!pass.installation) return;
  // Placed as `run` places it: beyond the far plane, outside every default view, a default eye
  // inside it.
  viewer::SceneContent content;
  viewer::SceneModel placed;
  placed.name = m.name;
  placed.model_to_screen = m.placement(model->bounds, pass.installation->screen_height_m);
  placed.model = std::make_shared<const scenes::Model>(std::move(*model));
  content.models.push_back(std::move(placed));
  for (auto& w : viewer::placement_warnings(content, *pass.installation)) {
    out.push_back({Severity::kWarning, scene_file, entry, std::move(w)});
  }
}

size_t check_scenes(const std::string& installation_file, const std::vector<SceneRef>& refs,
                    const scenes::AssetPathPolicy& paths, ModelPass& pass, std::vector<Problem>& out) {
  size_t read = 0;
  for (const auto& ref : refs) {
    std::error_code ec;
    if (!fs::exists(ref.path, ec)) {
      out.push_back({Severity::kError, installation_file, ref.field, no_such_file(ref.path)});
      continue;
    }
    ++read;
    auto scene = scenes::load_scene(ref.path, paths);
    if (!scene) {
      for (auto& p : problems_from_error(scene.error().message, ref.path.string())) out.push_back(std::move(p));
      continue;
    }
    for (size_t i = 0; i < scene->models.size(); ++i) check_model(*scene, i, pass, out);
  }
  return read;
}

std::vector<SceneRef> scene_refs(const scenes::Installation& inst) {
  std::vector<SceneRef> refs;
  for (size_t i = 0; i < inst.scenes.size(); ++i) {
    refs.push_back({inst.scenes[i], i == 0 ? "scene" : "scenes[" + std::to_string(i - 1) + "]"});
  }
  return refs;
}

// When the installation itself has errors, its scenes are still checked: the paths are read from
// the raw document, as far as they are there.
void raw_scene_refs(const fs::path& file, std::vector<SceneRef>& refs, scenes::AssetPathPolicy& paths) {
  auto json = read_json_file(file);
  if (!json || !json->is_object()) return;
  const fs::path dir = fs::absolute(file).lexically_normal().parent_path();
  auto resolve = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? fs::path(p) : (dir / p).lexically_normal();
  };
  if (auto it = json->find("scene"); it != json->end() && it->is_string()) {
    refs.push_back({resolve(it->get<std::string>()), "scene"});
  }
  if (auto it = json->find("scenes"); it != json->end() && it->is_array()) {
    for (size_t i = 0; i < it->size(); ++i) {
      if ((*it)[i].is_string())
        refs.push_back({resolve((*it)[i].get<std::string>()), "scenes[" + std::to_string(i) + "]"});
    }
  }
  if (auto it = json->find("asset_roots"); it != json->end() && it->is_array()) {
    for (const auto& r : *it) {
      if (r.is_string()) paths.extra_roots.push_back(resolve(r.get<std::string>()));
    }
  }
  if (auto it = json->find("allow_paths_outside"); it != json->end() && it->is_boolean()) {
    paths.allow_outside = it->get<bool>();
  }
}

// Resolves host:port (numeric or by name) for `socktype`; the error says which.
Status resolve(const std::string& host, int port, int socktype) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = socktype;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  const int rc = getaddrinfo(host.c_str(), service.c_str(), &hints, &found);
  if (rc != 0) return Error(fmt::format("{}: cannot resolve the host ({})", host, gai_strerror(rc)));
  freeaddrinfo(found);
  return {};
}

// Whether host:port can be bound now (a listener there already, or an address not on this
// machine, is what `run` would fail on).
Status bindable(const std::string& host, int port, int socktype) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = socktype;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  if (getaddrinfo(host.c_str(), service.c_str(), &hints, &found) != 0 || !found) return {};  // resolve() says it
  Status result;
  const int fd = socket(found->ai_family, found->ai_socktype | SOCK_CLOEXEC, found->ai_protocol);
  if (fd >= 0) {
    const int one = 1;
    if (socktype == SOCK_STREAM) setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (bind(fd, found->ai_addr, found->ai_addrlen) != 0) {
      result = Error(fmt::format("{}:{}: cannot listen there ({})", host, port, std::strerror(errno)));
    }
    close(fd);
  }
  freeaddrinfo(found);
  return result;
}

void check_port_range(const std::string& file, const std::string& field, int port, bool zero_ok,
                      std::vector<Problem>& out) {
  if (port < (zero_ok ? 0 : 1) || port > 65535) {
    out.push_back({Severity::kError, file, field, fmt::format("{} is not a port ({}..65535)", port, zero_ok ? 0 : 1)});
  }
}

void check_devices(const Site& site, std::vector<Problem>& out) {
  const std::string file = site.installation.file.string();
  // Every film's scanner (one film: its `touch` section), each named by its section.
  for (const auto& ft : site.film_touch) {
    const auto& t = ft.config;
    const std::string& sec = ft.section;
    const std::string& port = t.scanner.port;
    if (touch::is_usb_spec(port)) {
      auto spec = touch::parse_usb_spec(port);
      if (!spec) {
        out.push_back({Severity::kError, file, sec + ".scanner.port", spec.error().message});
      } else if (auto tty = touch::find_usb_tty(*spec, t.scanner.sysfs_root); !tty) {
        out.push_back({Severity::kError, file, sec + ".scanner.port",
                       tty.error().message + " (is the adapter plugged in? `fogscreen scan --list-usb` lists them)"});
      }
    } else {
      struct stat st {};
      if (stat(port.c_str(), &st) != 0) {
        out.push_back({Severity::kError, file, sec + ".scanner.port",
                       port + ": " + std::strerror(errno) +
                           " (scanner unplugged, or another port? `fogscreen scan --list-usb` lists adapters)"});
      } else if (!S_ISCHR(st.st_mode)) {
        out.push_back({Severity::kError, file, sec + ".scanner.port", port + ": not a serial device"});
      } else if (access(port.c_str(), R_OK | W_OK) != 0) {
        out.push_back({Severity::kError, file, sec + ".scanner.port",
                       port + ": " + std::strerror(errno) + " (add the user to the dialout group)"});
      }
    }
    if (t.uinput.enabled && access(t.uinput.device_path.c_str(), W_OK) != 0) {
      out.push_back({Severity::kError, file, sec + ".uinput",
                     t.uinput.device_path + ": " + std::strerror(errno) +
                         " (the udev rule in docs/touch.md gives the exhibit's user access)"});
    }
    if (t.tuio.enabled) {
      check_port_range(file, sec + ".tuio.port", t.tuio.port, t.tuio.tcp, out);
      const int socktype = t.tuio.tcp ? SOCK_STREAM : SOCK_DGRAM;
      if (Status s = resolve(t.tuio.host, t.tuio.port, socktype); !s) {
        out.push_back({Severity::kError, file, sec + ".tuio.host", s.error().message});
      } else if (t.tuio.tcp) {
        if (Status b = bindable(t.tuio.host, t.tuio.port, socktype); !b) {
          out.push_back({Severity::kError, file, sec + ".tuio.port", b.error().message});
        }
      }
    }
  }
  if (site.has_tracker()) {
    const auto& tr = *site.tracking;
    if (tr.source == "opentrack") {
      const int port = tr.opentrack.port == 0 ? 4242 : tr.opentrack.port;
      check_port_range(file, "tracking.opentrack.port", port, false, out);
      if (Status s = resolve(tr.opentrack.host, port, SOCK_DGRAM); !s) {
        out.push_back({Severity::kError, file, "tracking.opentrack.host", s.error().message});
      } else if (Status b = bindable(tr.opentrack.host, port, SOCK_DGRAM); !b) {
        out.push_back({Severity::kError, file, "tracking.opentrack.port", b.error().message});
      }
    } else if (tr.source == "vrpn") {
      check_port_range(file, "tracking.vrpn.port", tr.vrpn.port, false, out);
      if (Status s = resolve(tr.vrpn.host, tr.vrpn.port, SOCK_STREAM); !s) {
        out.push_back({Severity::kError, file, "tracking.vrpn.host", s.error().message});
      }
    }
  }
}

void check_monitors(const Site& site, const CheckOptions& options, std::vector<Problem>& out) {
  const auto& outputs = site.installation.outputs;
  bool named = false;
  for (const auto& o : outputs) named = named || !o.monitor.empty();
  if (!named || !options.list_monitors) return;
  auto monitors = options.list_monitors();
  if (!monitors) return;  // no display here: `run` is checked on the exhibit's machine
  std::string available;
  for (size_t i = 0; i < monitors->size(); ++i) {
    available += fmt::format("{}{} \"{}\"", i ? ", " : "", i, (*monitors)[i]);
  }
  for (size_t i = 0; i < outputs.size(); ++i) {
    const std::string& want = outputs[i].monitor;
    if (want.empty()) continue;
    bool found = false;
    for (size_t m = 0; m < monitors->size(); ++m) found = found || want == (*monitors)[m] || want == std::to_string(m);
    if (!found) {
      out.push_back(
          {Severity::kError, site.installation.file.string(), fmt::format("outputs[{}].monitor", i),
           fmt::format("no monitor \"{}\" (the display has {})", want, available.empty() ? "no monitors" : available)});
    }
  }
}

}  // namespace

size_t check_scene_files(const scenes::Installation& installation, std::vector<Problem>& out) {
  ModelPass pass;
  return check_scenes(installation.file.string(), scene_refs(installation), installation.asset_paths, pass, out);
}

Result<Site> load_site_with_scenes(const fs::path& file) {
  auto site = load_site(file);
  if (!site) return site;
  std::vector<Problem> problems;
  check_scene_files(site->installation, problems);
  if (problems.empty()) return site;
  std::string message;
  for (const auto& p : problems) message += (message.empty() ? "" : "\n") + format_problem(p);
  return Error(message);
}

namespace {
// Every film's scanner section (the single-film `touch` among them), each once.
std::vector<const touch::TouchConfig*> site_scanners(const Site& site) {
  std::vector<const touch::TouchConfig*> out;
  for (const auto& ft : site.film_touch) out.push_back(&ft.config);
  if (out.empty() && site.touch) out.push_back(&*site.touch);
  return out;
}
}  // namespace

std::vector<std::string> calibration_warnings(const Site& site) {
  calibration::CalibrationCheckInput in;
  in.folder = site.folder();
  in.tracking = site.has_tracker() ? &*site.tracking : nullptr;
  std::vector<std::string> out;
  auto add = [&] {
    for (const auto& w : calibration::check_calibrations(in)) out.push_back(w.file + ": " + w.message);
  };
  add();  // the tracker's
  in.tracking = nullptr;
  for (const touch::TouchConfig* t : site_scanners(site)) {  // each film's scanner, with its film's size
    in.touch = t;
    add();
  }
  return out;
}

SiteReport check_site(const fs::path& installation, const CheckOptions& options) {
  SiteReport report;
  report.installation = installation;
  auto& out = report.problems;
  const std::string file = installation.string();
  ModelPass pass;
  pass.options = &options;
  auto site = load_site(installation);
  if (!site) {
    for (auto& p : problems_from_error(site.error().message, file)) out.push_back(std::move(p));
    std::vector<SceneRef> refs;
    scenes::AssetPathPolicy paths;
    raw_scene_refs(installation, refs, paths);
    report.scenes_checked = check_scenes(file, refs, paths, pass, out);
    report.models_checked = pass.models;
    return report;
  }
  pass.installation = &site->installation;
  report.scenes_checked = check_scenes(file, scene_refs(site->installation), site->installation.asset_paths, pass, out);
  report.models_checked = pass.models;

  // Calibration files: readable (an unreadable touch calibration leaves `run` without touch, and
  // a tracker's without the head source), and made for these devices and this film (warnings:
  // `run` goes on with them).
  std::vector<std::string> unreadable_touch_calibrations;
  for (const touch::TouchConfig* t : site_scanners(*site)) {
    if (t->calibration_file.empty()) continue;
    if (auto map = touch::touch_map_from_config(*t); !map) {
      unreadable_touch_calibrations.push_back(t->calibration_file.string());
      for (auto& p : problems_from_error(map.error().message, unreadable_touch_calibrations.back())) {
        out.push_back(std::move(p));
      }
    }
  }
  if (auto setup = make_site_devices(*site); !setup) {
    for (auto& p : problems_from_error(setup.error().message, file)) out.push_back(std::move(p));
  }
  for (const auto& w : calibration_warnings(*site)) {
    for (auto& p : problems_from_error(w, file, Severity::kWarning)) {
      if (std::find(unreadable_touch_calibrations.begin(), unreadable_touch_calibrations.end(), p.file) !=
          unreadable_touch_calibrations.end()) {
        continue;  // said above
      }
      out.push_back(std::move(p));
    }
  }
  if (options.devices) check_devices(*site, out);
  if (options.display) check_monitors(*site, options, out);
  return report;
}

std::string report_json(const SiteReport& report, bool strict) {
  Json problems = Json::array();
  for (const auto& p : report.problems) {
    problems.push_back(
        {{"severity", to_string(p.severity)}, {"file", p.file}, {"field", p.field}, {"message", p.message}});
  }
  Json j = {{"installation", report.installation.string()},
            {"ok", report.clean(strict)},
            {"errors", report.errors()},
            {"warnings", report.warnings()},
            {"scenes_checked", report.scenes_checked},
            {"models_checked", report.models_checked},
            {"problems", std::move(problems)}};
  // Messages quote file contents; bytes that are not UTF-8 are replaced, never thrown on.
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace fog::runtime
