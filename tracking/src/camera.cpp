#include "fog/tracking/camera.hpp"

#include <atomic>
#include <cmath>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <opencv2/videoio.hpp>

#include "fog/core/log.hpp"
#include "fog/core/units.hpp"
#include "source_base.hpp"

namespace fog::tracking {
namespace {

constexpr double kRoiGrowth = 1.6;           // ROI = last face box grown by this factor
constexpr double kRoiMinSizeFraction = 0.6;  // ROI search accepts faces down to this fraction of the last
constexpr double kDuplicateOverlap = 0.5;    // a face box covered this much by a larger one is the same face
constexpr double kFullConfidence = 1.0;
constexpr double kRoiConfidence = 0.8;
constexpr int kVideoRetryLimit = 30;  // consecutive failed grabs before a camera is declared lost
constexpr double kReopenIntervalS = 1.0;

cv::Mat wrap(const GrayImage& g) {
  return cv::Mat(g.height, g.width, CV_8UC1, const_cast<uint8_t*>(g.data), size_t(g.stride));
}

const std::vector<std::pair<std::string, int>>& dictionaries() {
  static const std::vector<std::pair<std::string, int>> k = {{"DICT_4X4_50", cv::aruco::DICT_4X4_50},
                                                             {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
                                                             {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
                                                             {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
                                                             {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
                                                             {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
                                                             {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
                                                             {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
                                                             {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
                                                             {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
                                                             {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
                                                             {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
                                                             {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
                                                             {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
                                                             {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
                                                             {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
                                                             {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
                                                             {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
                                                             {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
                                                             {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
                                                             {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11}};
  return k;
}

cv::Matx33d camera_matrix(const CameraIntrinsics& k) { return {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1}; }

}  // namespace

Result<CameraIntrinsics> load_camera_intrinsics(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return Error(path.string() + ": camera intrinsics file not found");
  cv::FileStorage fs;
  try {
    if (!fs.open(path.string(), cv::FileStorage::READ))
      return Error(path.string() + ": not an OpenCV FileStorage file");
  } catch (const cv::Exception& e) {
    return Error(path.string() + ": cannot parse as OpenCV FileStorage (" + e.err + ")");
  }
  cv::Mat m, d;
  try {
    fs["camera_matrix"] >> m;
    if (!fs["distortion_coefficients"].empty()) fs["distortion_coefficients"] >> d;
  } catch (const cv::Exception& e) {
    return Error(path.string() + ": camera_matrix/distortion_coefficients: " + e.err);
  }
  if (m.empty()) return Error(path.string() + ": camera_matrix: missing");
  if (m.rows != 3 || m.cols != 3) return Error(path.string() + ": camera_matrix: expected a 3x3 matrix");
  m.convertTo(m, CV_64F);
  CameraIntrinsics k;
  k.fx = m.at<double>(0, 0);
  k.fy = m.at<double>(1, 1);
  k.cx = m.at<double>(0, 2);
  k.cy = m.at<double>(1, 2);
  if (!(k.fx > 0 && k.fy > 0 && std::isfinite(k.cx) && std::isfinite(k.cy)))
    return Error(path.string() + ": camera_matrix: focal lengths must be positive");
  if (!d.empty()) {
    d.convertTo(d, CV_64F);
    d = d.reshape(1, 1);
    for (int i = 0; i < d.cols; ++i) k.distortion.push_back(d.at<double>(0, i));
    if (k.distortion.size() < 4) return Error(path.string() + ": distortion_coefficients: expected at least 4");
  }
  if (!fs["image_width"].empty()) fs["image_width"] >> k.width_px;
  if (!fs["image_height"].empty()) fs["image_height"] >> k.height_px;
  return k;
}

CameraIntrinsics guess_intrinsics(int w, int h, double fov_deg) {
  CameraIntrinsics k;
  k.fx = k.fy = 0.5 * w / std::tan(0.5 * deg_to_rad(fov_deg));
  k.cx = 0.5 * (w - 1);
  k.cy = 0.5 * (h - 1);
  k.width_px = w;
  k.height_px = h;
  return k;
}

CameraIntrinsics scale_intrinsics(const CameraIntrinsics& k, int w, int h) {
  if (k.width_px <= 0 || k.height_px <= 0 || (k.width_px == w && k.height_px == h)) return k;
  CameraIntrinsics s = k;
  double sx = double(w) / k.width_px, sy = double(h) / k.height_px;
  s.fx *= sx;
  s.cx = (k.cx + 0.5) * sx - 0.5;
  s.fy *= sy;
  s.cy = (k.cy + 0.5) * sy - 0.5;
  s.width_px = w;
  s.height_px = h;
  return s;
}

Vec3 face_box_to_eye(const FaceBox& b, const CameraIntrinsics& k, const FaceConfig& face) {
  double z = k.fx * face.face_width_m / b.width;
  double u = b.x + 0.5 * b.width;
  double v = b.y + face.eye_height_fraction * b.height;
  return {(u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z};
}

// ---- face ------------------------------------------------------------------------------------

struct FaceTracker::Impl {
  FaceConfig face;
  CameraIntrinsics k;
  cv::CascadeClassifier cascade;
  std::vector<FaceBox> last;  // faces of the previous frame, largest first
  int frames_since_full = 0;
  cv::Mat small;

  // Every face, largest (nearest) first, overlapping detections of one face merged.
  std::vector<FaceBox> detect_full(const cv::Mat& img) {
    double s = face.detect_scale;
    cv::resize(img, small, cv::Size(), s, s, cv::INTER_AREA);
    std::vector<cv::Rect> faces;
    int min_px = std::max(12, int(face.min_face_px * s));
    cascade.detectMultiScale(small, faces, 1.1, 3, 0, cv::Size(min_px, min_px));
    std::vector<FaceBox> out;
    for (const auto& f : faces) out.push_back(FaceBox{f.x / s, f.y / s, f.width / s, f.height / s});
    return largest_first(std::move(out));
  }

  std::optional<FaceBox> detect_roi(const cv::Mat& img, const FaceBox& prev) {
    double cx = prev.x + prev.width / 2, cy = prev.y + prev.height / 2;
    double half = prev.width * kRoiGrowth / 2;
    cv::Rect roi(int(cx - half), int(cy - half), int(2 * half), int(2 * half));
    roi &= cv::Rect(0, 0, img.cols, img.rows);
    if (roi.width < 24 || roi.height < 24) return std::nullopt;
    std::vector<cv::Rect> faces;
    int min_px = std::max(12, int(prev.width * kRoiMinSizeFraction));
    int max_px = int(prev.width * kRoiGrowth);
    cascade.detectMultiScale(img(roi), faces, 1.1, 3, 0, cv::Size(min_px, min_px), cv::Size(max_px, max_px));
    if (faces.empty()) return std::nullopt;
    auto best = *std::max_element(faces.begin(), faces.end(), [](auto& a, auto& b) { return a.area() < b.area(); });
    return FaceBox{double(best.x + roi.x), double(best.y + roi.y), double(best.width), double(best.height)};
  }

  // Sorts by area, largest first, dropping a box that mostly overlaps a larger one (the
  // cascade's duplicate of one face, or two ROI searches that found the same face).
  static std::vector<FaceBox> largest_first(std::vector<FaceBox> boxes) {
    std::stable_sort(boxes.begin(), boxes.end(),
                     [](const FaceBox& a, const FaceBox& b) { return a.width * a.height > b.width * b.height; });
    std::vector<FaceBox> out;
    for (const auto& b : boxes) {
      bool duplicate = false;
      for (const auto& k : out) {
        const double ix = std::max(0.0, std::min(b.x + b.width, k.x + k.width) - std::max(b.x, k.x));
        const double iy = std::max(0.0, std::min(b.y + b.height, k.y + k.height) - std::max(b.y, k.y));
        if (ix * iy > kDuplicateOverlap * b.width * b.height) duplicate = true;
      }
      if (!duplicate) out.push_back(b);
    }
    return out;
  }
};

FaceTracker::FaceTracker(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FaceTracker::~FaceTracker() = default;

Result<std::unique_ptr<FaceTracker>> FaceTracker::create(const FaceConfig& face, const CameraIntrinsics& k) {
  auto impl = std::make_unique<Impl>();
  impl->face = face;
  impl->k = k;
  if (!(face.face_width_m > 0)) return Error("face.face_width_m must be positive");
  if (!(face.detect_scale > 0 && face.detect_scale <= 1)) return Error("face.detect_scale must be in (0, 1]");
  if (!std::filesystem::exists(face.cascade))
    return Error(face.cascade + ": face cascade not found (install opencv-data)");
  try {
    if (!impl->cascade.load(face.cascade)) return Error(face.cascade + ": not a cascade classifier file");
  } catch (const cv::Exception& e) {
    return Error(face.cascade + ": cannot load cascade (" + e.err + ")");
  }
  return std::unique_ptr<FaceTracker>(new FaceTracker(std::move(impl)));
}

std::optional<FaceBox> FaceTracker::last_box() const {
  if (impl_->last.empty()) return std::nullopt;
  return impl_->last.front();
}

const std::vector<FaceBox>& FaceTracker::last_boxes() const { return impl_->last; }

std::optional<HeadSample> FaceTracker::process(const GrayImage& frame, Time stamp) {
  auto all = process_all(frame, stamp, 1);
  if (all.empty()) return std::nullopt;
  return all.front();
}

std::vector<HeadSample> FaceTracker::process_all(const GrayImage& frame, Time stamp, int max_faces) {
  cv::Mat img = wrap(frame);
  std::vector<FaceBox> boxes;
  double confidence = kFullConfidence;
  auto& I = *impl_;
  max_faces = std::max(1, max_faces);
  if (!I.last.empty() && I.frames_since_full < I.face.full_detect_interval) {
    for (const auto& prev : I.last)
      if (auto b = I.detect_roi(img, prev)) boxes.push_back(*b);
    boxes = Impl::largest_first(std::move(boxes));
    confidence = kRoiConfidence;
    ++I.frames_since_full;
  }
  if (boxes.empty()) {
    boxes = I.detect_full(img);
    confidence = kFullConfidence;
    I.frames_since_full = 0;
  }
  if (boxes.size() > size_t(max_faces)) boxes.resize(size_t(max_faces));
  I.last = boxes;
  std::vector<HeadSample> out;
  for (const auto& box : boxes) {
    HeadSample s;
    s.stamp = stamp;
    s.position_m = face_box_to_eye(box, I.k, I.face);
    s.confidence = confidence;
    out.push_back(s);
  }
  return out;
}

// ---- marker ----------------------------------------------------------------------------------

struct MarkerTracker::Impl {
  MarkerConfig marker;
  CameraIntrinsics k;
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  cv::Ptr<cv::aruco::DetectorParameters> params;
  cv::Mat K, dist;
  std::vector<cv::Point3d> object;
};

MarkerTracker::MarkerTracker(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MarkerTracker::~MarkerTracker() = default;

Result<std::unique_ptr<MarkerTracker>> MarkerTracker::create(const MarkerConfig& marker, const CameraIntrinsics& k) {
  auto impl = std::make_unique<Impl>();
  impl->marker = marker;
  impl->k = k;
  int dict = -1;
  for (auto& [name, id] : dictionaries())
    if (name == marker.dictionary) dict = id;
  if (dict < 0) return Error("marker.dictionary: unknown dictionary \"" + marker.dictionary + "\"");
  if (!(marker.size_m > 0)) return Error("marker.size_m must be positive");
  impl->dictionary = cv::aruco::getPredefinedDictionary(dict);
  impl->params = cv::aruco::DetectorParameters::create();
  // Sub-pixel corners: the depth error at 3 m is dominated by corner localisation.
  impl->params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  impl->K = cv::Mat(camera_matrix(k));
  impl->dist = k.distortion.empty() ? cv::Mat() : cv::Mat(k.distortion, true).reshape(1, 1);
  double h = marker.size_m / 2;
  // Corner order of detectMarkers (clockwise from top-left), as SOLVEPNP_IPPE_SQUARE expects.
  impl->object = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  return std::unique_ptr<MarkerTracker>(new MarkerTracker(std::move(impl)));
}

std::optional<HeadSample> MarkerTracker::process(const GrayImage& frame, Time stamp) {
  std::vector<int> ids;
  if (impl_->marker.id >= 0) ids.push_back(impl_->marker.id);
  auto all = process_all(frame, stamp, ids);
  if (all.empty()) return std::nullopt;
  return all.front();
}

std::vector<HeadSample> MarkerTracker::process_all(const GrayImage& frame, Time stamp, const std::vector<int>& wanted) {
  auto& I = *impl_;
  cv::Mat img = wrap(frame);
  std::vector<std::vector<cv::Point2f>> corners, rejected;
  std::vector<int> ids;
  cv::aruco::detectMarkers(img, I.dictionary, corners, ids, I.params, rejected);
  std::vector<HeadSample> out;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), ids[i]) == wanted.end()) continue;
    // One viewer per id: a second copy of an id in the frame is ignored.
    if (std::any_of(out.begin(), out.end(), [&](const HeadSample& s) { return s.target == ids[i]; })) continue;
    std::vector<cv::Point2d> image(corners[i].begin(), corners[i].end());
    cv::Mat rvec, tvec;
    if (!cv::solvePnP(I.object, image, I.K, I.dist, rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE)) continue;
    // IPPE's closed form is exact for exact corners; a Levenberg-Marquardt pass spreads the noise
    // of the four corners over all six parameters.
    cv::solvePnPRefineLM(I.object, image, I.K, I.dist, rvec, tvec);
    cv::Mat Rcv;
    cv::Rodrigues(rvec, Rcv);
    Mat3 R;
    cv::cv2eigen(Rcv, R);
    // The marker's object frame above has y up; the documented marker frame (OpenCV's
    // estimatePoseSingleMarkers convention) is the same, so the offset applies directly.
    Vec3 t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    Vec3 offset(I.marker.marker_to_eye_m[0], I.marker.marker_to_eye_m[1], I.marker.marker_to_eye_m[2]);
    HeadSample s;
    s.stamp = stamp;
    s.position_m = R * offset + t;
    s.orientation = Eigen::Quaterniond(R);
    s.confidence = 1.0;
    s.target = ids[i];
    if (s.position_m.allFinite()) out.push_back(s);
  }
  return out;
}

// ---- the source ------------------------------------------------------------------------------

namespace {

class CameraSource final : public detail::SourceBase {
 public:
  CameraSource(const TrackingConfig& c, std::filesystem::path video, std::optional<CameraIntrinsics> k)
      : c_(c), video_(std::move(video)), k_file_(std::move(k)), face_mode_(c.source == "camera-face") {
    marker_ids_ = camera_marker_ids(c);
  }
  ~CameraSource() override { stop(); }

  Status start(SampleCallback cb) override {
    if (auto st = open(); !st) return st;
    return launch(std::move(cb));
  }
  std::string describe() const override {
    std::string what;
    if (face_mode_) {
      what = c_.max_viewers > 1 ? "camera faces (up to " + std::to_string(c_.max_viewers) + ")" : "camera face";
    } else {
      what = "camera marker " + c_.marker.dictionary;
      if (marker_ids_.empty()) what += " (any id)";
      for (size_t i = 0; i < marker_ids_.size(); ++i) what += (i ? ", #" : " #") + std::to_string(marker_ids_[i]);
    }
    return what + " (" + (video_.empty() ? "/dev/video" + std::to_string(c_.camera.device) : video_.string()) + ")";
  }

 private:
  Status open() {
    bool ok = false;
    try {
      if (video_.empty()) {
        ok = cap_.open(c_.camera.device, cv::CAP_V4L2);
        if (ok) {
          cap_.set(cv::CAP_PROP_FRAME_WIDTH, c_.camera.width_px);
          cap_.set(cv::CAP_PROP_FRAME_HEIGHT, c_.camera.height_px);
          cap_.set(cv::CAP_PROP_FPS, c_.camera.fps);
        }
      } else {
        ok = cap_.open(video_.string());
      }
    } catch (const cv::Exception& e) {
      return Error(describe() + ": cannot open: " + e.err);
    }
    if (!ok) return Error(describe() + ": cannot open the camera or video file");
    counter_.set_connected(true);
    return Status::Ok();
  }

  Status make_trackers(int w, int h) {
    CameraIntrinsics k =
        k_file_ ? scale_intrinsics(*k_file_, w, h) : guess_intrinsics(w, h, c_.camera.horizontal_fov_deg);
    if (face_mode_) {
      auto f = FaceTracker::create(c_.face, k);
      if (!f) return f.error();
      face_ = std::move(*f);
    } else {
      auto m = MarkerTracker::create(c_.marker, k);
      if (!m) return m.error();
      marker_ = std::move(*m);
    }
    return Status::Ok();
  }

  void run() override {
    cv::Mat frame, gray;
    int failures = 0;
    while (!stop_requested()) {
      bool got = cap_.read(frame);
      Time stamp = now();
      if (!got || frame.empty()) {
        if (!video_.empty() && c_.camera.loop_video && cap_.set(cv::CAP_PROP_POS_FRAMES, 0)) continue;
        if (++failures >= kVideoRetryLimit || !video_.empty()) {
          counter_.set_connected(false);
          if (!video_.empty()) {
            while (sleep_for(kReopenIntervalS)) {
            }  // end of the file: idle until stop()
            return;
          }
          cap_.release();
          if (!sleep_for(kReopenIntervalS)) return;
          if (open()) failures = 0;
        }
        continue;
      }
      failures = 0;
      if (frame.channels() == 3)
        cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
      else if (frame.channels() == 4)
        cv::cvtColor(frame, gray, cv::COLOR_BGRA2GRAY);
      else
        gray = frame;
      if (!face_ && !marker_) {
        if (auto st = make_trackers(gray.cols, gray.rows); !st) {
          counter_.reject("setup");
          fog::log().error("{}: {}", describe(), st.error().message);
          return;
        }
      }
      GrayImage g{gray.data, gray.cols, gray.rows, int(gray.step)};
      auto heads = face_ ? face_->process_all(g, stamp, c_.max_viewers) : marker_->process_all(g, stamp, marker_ids_);
      if (heads.empty()) counter_.reject("not-detected");
      for (const auto& s : heads) deliver(s);
      // A video file plays at its own rate, as a camera would deliver it.
      if (!video_.empty()) {
        double fps = cap_.get(cv::CAP_PROP_FPS);
        if (fps > 0) sleep_for(std::max(0.0, 1.0 / fps - to_seconds(now() - stamp)));
      }
    }
  }

  TrackingConfig c_;
  std::filesystem::path video_;
  std::optional<CameraIntrinsics> k_file_;
  bool face_mode_;
  cv::VideoCapture cap_;
  std::unique_ptr<FaceTracker> face_;
  std::unique_ptr<MarkerTracker> marker_;
  std::vector<int> marker_ids_;  // empty: any
};

std::filesystem::path resolve(const std::string& p, const std::filesystem::path& base) {
  if (p.empty()) return {};
  std::filesystem::path path(p);
  return path.is_absolute() ? path : base / path;
}

}  // namespace

std::vector<int> camera_marker_ids(const TrackingConfig& c) {
  std::vector<int> ids;
  for (const auto& v : c.viewers)
    if (v.target >= 0) ids.push_back(v.target);
  if (ids.empty() && c.marker.id >= 0 && c.max_viewers <= 1) ids.push_back(c.marker.id);
  return ids;
}

Result<std::unique_ptr<HeadSource>> make_camera_source(const TrackingConfig& c, const std::filesystem::path& base) {
  std::optional<CameraIntrinsics> k;
  if (!c.camera.intrinsics_file.empty()) {
    auto r = load_camera_intrinsics(resolve(c.camera.intrinsics_file, base));
    if (!r) return r.error();
    k = *r;
  }
  auto video = resolve(c.camera.video_file, base);
  if (!video.empty() && !std::filesystem::exists(video)) return Error(video.string() + ": video file not found");
  // Validate the tracker settings now, so a typo is reported before the thread starts.
  CameraIntrinsics probe =
      k ? *k : guess_intrinsics(c.camera.width_px, c.camera.height_px, c.camera.horizontal_fov_deg);
  if (c.source == "camera-face") {
    if (auto f = FaceTracker::create(c.face, probe); !f) return f.error();
  } else {
    if (auto m = MarkerTracker::create(c.marker, probe); !m) return m.error();
  }
  return std::unique_ptr<HeadSource>(std::make_unique<CameraSource>(c, video, k));
}

}  // namespace fog::tracking
