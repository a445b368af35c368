#include "fog/touch/touch_calibration.hpp"

#include <cmath>

#include "fog/core/config.hpp"
#include "fog/core/file.hpp"
#include "fog/core/config_version.hpp"

namespace fog::touch {
namespace {

// Below this the homography collapses the plane (or is numerically unusable).
constexpr double kMinAbsDeterminant = 1e-12;
const char* const kKind = "fogscreen-touch-calibration";

}  // namespace

Result<TouchCalibration> parse_touch_calibration(const std::string& text, const std::string& file_name) {
  auto json = parse_json(text, file_name);
  if (!json) return json.error();
  Diagnostics diag(file_name);
  JsonObject root(*json, "", diag);
  TouchCalibration cal;
  int version = 0;
  get_version(root, "version", version, kTouchCalibrationVersion, true, kTouchCalibrationVersion);
  std::string kind;
  if (root.get("kind", kind) && kind != kKind) {
    root.error("kind", std::string("expected \"") + kKind + "\", got \"" + kind + "\"");
  }
  root.get("scanner", cal.scanner);
  root.get("film_size_m", cal.film_size_m, false, 0.0, 1000.0);
  std::vector<std::vector<double>> rows;
  if (root.get_points("homography", 3, rows, 3, true)) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) cal.scan_to_screen(r, c) = rows[r][c];
    }
    double det = cal.scan_to_screen.determinant();
    if (!std::isfinite(det) || std::fabs(det) < kMinAbsDeterminant) {
      root.error("homography", "not invertible (determinant " + std::to_string(det) + ")");
    }
  }
  if (auto res = root.object("residuals")) {
    res->get("rms_m", cal.rms_residual_m, false, 0.0);
    res->get("max_m", cal.max_residual_m, false, 0.0);
    res->get("points", cal.points, false, 0);
    res->finish();
  }
  root.get("created_utc", cal.created_utc);
  root.finish();
  if (!diag.ok()) return diag.to_error();
  return cal;
}

Result<TouchCalibration> load_touch_calibration(const std::filesystem::path& path) {
  auto text = read_file(path, kMaxConfigFileBytes);
  if (!text) return text.error();
  return parse_touch_calibration(*text, path.string());
}

std::string format_touch_calibration(const TouchCalibration& cal) {
  Json j;
  j["version"] = kTouchCalibrationVersion;
  j["kind"] = kKind;
  j["scanner"] = cal.scanner;
  j["film_size_m"] = {cal.film_size_m[0], cal.film_size_m[1]};
  Json h = Json::array();
  for (int r = 0; r < 3; ++r) {
    h.push_back({cal.scan_to_screen(r, 0), cal.scan_to_screen(r, 1), cal.scan_to_screen(r, 2)});
  }
  j["homography"] = h;
  j["residuals"] = {{"rms_m", cal.rms_residual_m}, {"max_m", cal.max_residual_m}, {"points", cal.points}};
  j["created_utc"] = cal.created_utc;
  return j.dump(2) + "\n";
}

Status save_touch_calibration(const TouchCalibration& cal, const std::filesystem::path& path) {
  Status s = write_file_atomic(path, format_touch_calibration(cal));
  if (!s) return s.error().with_context("writing touch calibration " + path.string());
  return s;
}

}  // namespace fog::touch
