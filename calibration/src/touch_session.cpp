#include "fog/calibration/touch_session.hpp"

#include "fog/core/log.hpp"

#include <mutex>

#include "fog/touch/pipeline.hpp"

namespace fog::calibration {

struct TouchSession::Impl {
  std::unique_ptr<touch::ScanSource> source;
  std::unique_ptr<touch::TouchPipeline> pipeline;
  mutable std::mutex mutex;
  std::unique_ptr<TouchProcedure> procedure;
  std::vector<Vec2> contacts_m;
  bool learning = true;
  uint64_t scans = 0;
  Time last_stamp{};
  bool running = false;

  void on_scan(const touch::Scan& scan) {
    const auto& frame = pipeline->process(scan);
    std::vector<Vec2> scan_points;
    for (const auto& c : frame.contacts)
      if (c.kind == touch::Contact::Kind::kTouch) scan_points.push_back(c.scanner_m);
    std::lock_guard lock(mutex);
    ++scans;
    learning = frame.learning;
    last_stamp = scan.stamp;
    contacts_m.clear();
    for (const auto& p : scan_points) contacts_m.push_back(apply_homography(procedure->guess(), p));
    if (!frame.learning) procedure->update(scan.stamp, scan_points);
  }
};

TouchSession::TouchSession(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TouchSession::~TouchSession() { stop(); }

Result<std::unique_ptr<TouchSession>> TouchSession::create(const touch::TouchConfig& config,
                                                           std::unique_ptr<touch::ScanSource> source,
                                                           std::vector<Vec2> targets_m, TouchProcedureOptions options,
                                                           double region_margin_m) {
  if (!source) return Error("touch calibration: no scan source");
  // The initial guess: the existing calibration when it loads (a re-calibration), else the
  // placement (a first calibration, whose calibration_file does not exist yet).
  auto map = touch::touch_map_from_config(config);
  if (!map.ok() && config.placement) {
    log().warn("touch calibration: {}; starting from the placement instead", map.error().message);
    map = touch::ScanToScreen::from_placement(*config.placement);
  }
  if (!map.ok()) return map.error().with_context("touch calibration: initial guess");
  auto impl = std::make_unique<Impl>();
  impl->source = std::move(source);
  touch::PipelineOptions po = config.pipeline;
  po.cluster.region_margin_m += region_margin_m;
  impl->pipeline = std::make_unique<touch::TouchPipeline>(po, *map);
  impl->procedure = std::make_unique<TouchProcedure>(std::move(targets_m), map->matrix(), options);
  return std::unique_ptr<TouchSession>(new TouchSession(std::move(impl)));
}

Status TouchSession::start() {
  if (impl_->running) return Error("touch calibration: already started");
  Impl* impl = impl_.get();
  auto s = impl_->source->start([impl](const touch::Scan& scan) { impl->on_scan(scan); });
  if (!s) return s;
  impl_->running = true;
  return Status::Ok();
}

void TouchSession::stop() {
  if (!impl_ || !impl_->running) return;
  impl_->source->stop();
  impl_->running = false;
}

TouchSessionSnapshot TouchSession::snapshot() const {
  std::lock_guard lock(impl_->mutex);
  const auto& p = *impl_->procedure;
  TouchSessionSnapshot s;
  s.step = p.step();
  s.current = p.current();
  s.targets_m = p.targets();
  for (const auto& t : p.taken()) s.taken.push_back(t.index);
  s.cursor_m = p.cursor_m();
  s.contacts_m = impl_->contacts_m;
  s.hold_progress = p.hold_progress(impl_->last_stamp);
  s.learning = impl_->learning;
  s.scans = impl_->scans;
  s.status = impl_->scans == 0 ? "waiting for scans"
             : impl_->learning ? "learning the background: keep the film clear"
                               : p.status_line(impl_->last_stamp);
  s.source = impl_->source->describe();
  return s;
}

void TouchSession::undo() {
  std::lock_guard lock(impl_->mutex);
  impl_->procedure->undo();
}
void TouchSession::abort() {
  std::lock_guard lock(impl_->mutex);
  impl_->procedure->abort();
}
void TouchSession::restart() {
  std::lock_guard lock(impl_->mutex);
  impl_->procedure->restart();
}
std::vector<TakenTarget> TouchSession::taken() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->procedure->taken();
}
Result<HomographyFit> TouchSession::fit() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->procedure->fit();
}

}  // namespace fog::calibration
