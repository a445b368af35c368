#include "fog/tracking/tracker_calibration.hpp"

#include <chrono>
#include <cmath>
#include <ctime>

#include "fog/core/config.hpp"
#include "fog/core/file.hpp"
#include "fog/core/config_version.hpp"

namespace fog::tracking {
namespace {

constexpr const char* kFormat = "fogscreen-tracker-calibration";
// Rounding in a JSON round trip and in a least-squares fit stay far below this.
constexpr double kOrthonormalTolerance = 1e-6;

std::string utc_now_iso() {
  std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

const char* kind_name(TrackerCalibration::Kind k) {
  return k == TrackerCalibration::Kind::kRigid ? "rigid" : "similarity";
}

}  // namespace

double TrackerCalibration::scale() const {
  return std::cbrt(std::fabs(tracker_to_screen.topLeftCorner<3, 3>().determinant()));
}

Status validate_tracker_calibration(const TrackerCalibration& c) {
  const Mat4& m = c.tracker_to_screen;
  if (!m.allFinite()) return Error("tracker_to_screen: contains a non-finite number");
  if (std::fabs(m(3, 0)) > kOrthonormalTolerance || std::fabs(m(3, 1)) > kOrthonormalTolerance ||
      std::fabs(m(3, 2)) > kOrthonormalTolerance || std::fabs(m(3, 3) - 1) > kOrthonormalTolerance) {
    return Error("tracker_to_screen: last row must be [0, 0, 0, 1]");
  }
  Mat3 a = m.topLeftCorner<3, 3>();
  double det = a.determinant();
  if (!(det > 0)) return Error("tracker_to_screen: rotation part has determinant <= 0 (a reflection or degenerate)");
  double s = std::cbrt(det);
  if (c.kind == TrackerCalibration::Kind::kRigid && std::fabs(s - 1) > kOrthonormalTolerance) {
    return Error("tracker_to_screen: kind \"rigid\" but the matrix scales by " + std::to_string(s) +
                 " (use kind \"similarity\")");
  }
  Mat3 r = a / s;
  double err = (r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (err > kOrthonormalTolerance) {
    return Error("tracker_to_screen: the 3x3 part is not a (scaled) rotation (orthonormality error " +
                 std::to_string(err) + ")");
  }
  if (c.residual_rms_m < 0 || c.residual_max_m < 0 || c.sample_count < 0) {
    return Error("residuals and sample_count must be non-negative");
  }
  return Status::Ok();
}

Result<TrackerCalibration> parse_tracker_calibration(const std::string& text, const std::string& file_name) {
  auto json = parse_json(text, file_name);
  if (!json) return json.error();
  Diagnostics diag(file_name);
  JsonObject root(*json, "", diag);
  TrackerCalibration c;
  std::string format;
  root.get("format", format, true);
  if (diag.ok() && format != kFormat)
    root.error("format", "expected \"" + std::string(kFormat) + "\", got \"" + format + "\"");
  int version = 0;
  get_version(root, "version", version, kTrackerCalibrationVersion, true, kTrackerCalibrationVersion);
  std::string kind = "rigid";
  root.get_enum("kind", kind, {"rigid", "similarity"}, true);
  c.kind = kind == "similarity" ? TrackerCalibration::Kind::kSimilarity : TrackerCalibration::Kind::kRigid;
  std::vector<std::vector<double>> rows;
  if (root.get_points("tracker_to_screen", 4, rows, 4, true)) {
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) c.tracker_to_screen(r, k) = rows[size_t(r)][size_t(k)];
  }
  double scale = 1;
  root.get("scale", scale, false, 0, 1e6);
  root.get("residual_rms_m", c.residual_rms_m, false, 0, 1e3);
  root.get("residual_max_m", c.residual_max_m, false, 0, 1e3);
  root.get("sample_count", c.sample_count, false, 0);
  if (auto made = root.object("made_for")) {
    made->get("installation", c.made_for_installation);
    made->get("source", c.made_for_source);
    made->get("tracker", c.made_for_tracker);
    made->finish();
  }
  root.get("created_utc", c.created_utc);
  root.get("notes", c.notes);
  root.finish();
  if (!diag.ok()) return diag.to_error();
  if (auto st = validate_tracker_calibration(c); !st) return st.error().with_context(file_name);
  if (std::fabs(c.scale() - scale) > 1e-6 * std::max(1.0, scale)) {
    return Error(file_name + ": scale: " + std::to_string(scale) + " disagrees with the matrix's scale " +
                 std::to_string(c.scale()));
  }
  return c;
}

Result<TrackerCalibration> load_tracker_calibration(const std::filesystem::path& path) {
  auto text = read_file(path, kMaxConfigFileBytes);
  if (!text) return text.error();
  return parse_tracker_calibration(*text, path.string());
}

std::string serialize_tracker_calibration(const TrackerCalibration& c) {
  Json j;
  j["format"] = kFormat;
  j["version"] = kTrackerCalibrationVersion;
  j["kind"] = kind_name(c.kind);
  Json rows = Json::array();
  for (int r = 0; r < 4; ++r) {
    Json row = Json::array();
    for (int k = 0; k < 4; ++k) row.push_back(c.tracker_to_screen(r, k));
    rows.push_back(row);
  }
  j["tracker_to_screen"] = rows;
  j["scale"] = c.scale();
  j["residual_rms_m"] = c.residual_rms_m;
  j["residual_max_m"] = c.residual_max_m;
  j["sample_count"] = c.sample_count;
  j["made_for"] = {
      {"installation", c.made_for_installation}, {"source", c.made_for_source}, {"tracker", c.made_for_tracker}};
  j["created_utc"] = c.created_utc;
  j["notes"] = c.notes;
  return j.dump(2) + "\n";
}

Status save_tracker_calibration(const std::filesystem::path& path, TrackerCalibration c) {
  if (auto st = validate_tracker_calibration(c); !st) return st.error().with_context(path.string());
  if (c.created_utc.empty()) c.created_utc = utc_now_iso();
  return write_file_atomic(path, serialize_tracker_calibration(c));
}

}  // namespace fog::tracking
