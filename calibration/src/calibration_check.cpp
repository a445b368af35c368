#include "fog/calibration/calibration_check.hpp"

#include <cmath>

#include <fmt/format.h>

#include "fog/calibration/camera_intrinsics.hpp"
#include "fog/touch/touch_calibration.hpp"
#include "fog/touch/touch_config.hpp"
#include "fog/tracking/tracker_calibration.hpp"
#include "fog/tracking/tracking_config.hpp"

namespace fog::calibration {
namespace {

constexpr double kFilmSizeTolerance_m = 0.005;  // film sizes within 5 mm count as the same film

std::filesystem::path resolve(const std::filesystem::path& base, const std::string& p) {
  const std::filesystem::path path(p);
  return path.is_absolute() ? path : base / path;
}

}  // namespace

std::vector<CalibrationWarning> check_calibrations(const CalibrationCheckInput& input) {
  std::vector<CalibrationWarning> out;
  const auto& base = input.folder;
  if (const touch::TouchConfig* cfg = input.touch) {
    if (!cfg->calibration_file.empty()) {
      const auto file = cfg->calibration_file.string();
      auto cal = touch::load_touch_calibration(cfg->calibration_file);
      if (!cal.ok()) {
        out.push_back({file, cal.error().message + " (the placement is used instead)"});
      } else {
        if (!cal->scanner.empty() && cal->scanner != cfg->scanner.port) {
          out.push_back({file, fmt::format("made for scanner '{}' but the installation uses '{}': if the scanner "
                                           "was replaced or moved, re-run fogscreen-calibrate touch",
                                           cal->scanner, cfg->scanner.port)});
        }
        const auto& film = cfg->pipeline.film_size_m;
        if (cal->film_size_m[0] > 0 && (std::abs(cal->film_size_m[0] - film[0]) > kFilmSizeTolerance_m ||
                                        std::abs(cal->film_size_m[1] - film[1]) > kFilmSizeTolerance_m)) {
          out.push_back({file, fmt::format("made for a {:.3f} x {:.3f} m film but the installation's is {:.3f} x "
                                           "{:.3f} m: re-run fogscreen-calibrate touch",
                                           cal->film_size_m[0], cal->film_size_m[1], film[0], film[1])});
        }
      }
    }
  }
  if (const tracking::TrackingConfig* cfg = input.tracking) {
    {
      if (!cfg->calibration_file.empty()) {
        const auto path = resolve(base, cfg->calibration_file);
        auto cal = tracking::load_tracker_calibration(path);
        if (!cal.ok()) {
          out.push_back({path.string(), cal.error().message});
        } else if (!cal->made_for_source.empty() && cal->made_for_source != cfg->source) {
          out.push_back({path.string(), fmt::format("made for tracking source '{}' but the installation uses '{}': "
                                                    "re-run fogscreen-calibrate tracker",
                                                    cal->made_for_source, cfg->source)});
        }
      }
      const bool camera = cfg->source == "camera-face" || cfg->source == "camera-marker";
      if (camera && !cfg->camera.intrinsics_file.empty()) {
        const auto path = resolve(base, cfg->camera.intrinsics_file);
        auto in = read_camera_intrinsics(path);
        if (!in.ok()) {
          out.push_back({path.string(), in.error().message});
        } else if (in->image_width > 0 &&
                   (in->image_width != cfg->camera.width_px || in->image_height != cfg->camera.height_px)) {
          out.push_back({path.string(),
                         fmt::format("made for {}x{} images but the camera captures {}x{}: re-run "
                                     "fogscreen-calibrate camera at that size",
                                     in->image_width, in->image_height, cfg->camera.width_px, cfg->camera.height_px)});
        }
      }
    }
  }
  return out;
}

}  // namespace fog::calibration
