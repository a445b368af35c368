#include "fog/runtime/devices.hpp"

#include <algorithm>
#include <chrono>

#include <fmt/format.h>

#include "fog/core/log.hpp"
#include "fog/runtime/site.hpp"
#include "fog/touch/lms200_source.hpp"
#include "fog/touch/touch_runtime.hpp"
#include "fog/tracking/head_tracker.hpp"
#include "fog/tracking/tracking_config.hpp"

namespace fog::runtime {

Result<DeviceSetup> make_site_devices(const Site& site) {
  DeviceSetup setup;
  setup.touch = site.touch;
  setup.touch_film = site.touch_film;
  setup.device_retry_s = site.runtime.device_retry_s;
  // Several films: each scanner is named after its film ("touch left"); one film: "touch".
  const auto& films = site.installation.films;
  auto name_of = [&](size_t film) {
    return films.size() > 1 && film < films.size() ? "touch " + films[film].name : std::string("touch");
  };
  if (site.touch) setup.touch_name = name_of(site.touch_film);
  for (const auto& ft : site.film_touch) {
    if (site.touch && ft.film == site.touch_film) continue;
    setup.film_scanners.push_back({ft.film, name_of(ft.film), ft.config, nullptr});
  }
  if (site.has_tracker()) {
    const auto& file = site.installation.file.string();
    auto source = tracking::make_head_source(*site.tracking, site.folder());
    if (!source) return Error(file + ": tracking: " + source.error().message);
    auto filter = tracking::resolve_filter_options(*site.tracking, site.folder());
    if (!filter) return Error(file + ": tracking: " + filter.error().message);
    setup.head_source = std::move(*source);
    setup.head_filter = *filter;
    if (site.tracking->max_viewers > 1) {
      auto multi = tracking::resolve_multi_head_options(*site.tracking, site.folder());
      if (!multi) return Error(file + ": tracking: " + multi.error().message);
      setup.viewers = std::move(*multi);
      for (const auto& v : site.tracking->viewers) setup.viewer_ipd_m.push_back(v.ipd_m);
    }
  }
  return setup;
}

Result<std::unique_ptr<Devices>> Devices::create(DeviceSetup setup) {
  std::unique_ptr<Devices> d(new Devices());
  d->setup_ = std::move(setup);
  if (d->setup_.head_source && d->setup_.viewers) {
    d->tracker_ = std::make_unique<tracking::HeadTracker>(std::move(d->setup_.head_source), *d->setup_.viewers);
  } else if (d->setup_.head_source) {
    d->tracker_ = std::make_unique<tracking::HeadTracker>(std::move(d->setup_.head_source), d->setup_.head_filter);
  }
  if (d->setup_.touch) {
    d->add_scanner(d->setup_.touch_film, d->setup_.touch_name.empty() ? "touch" : d->setup_.touch_name,
                   *d->setup_.touch, std::move(d->setup_.scan_source));
  }
  for (auto& f : d->setup_.film_scanners) {
    d->add_scanner(f.film, f.name.empty() ? "touch" : f.name, f.touch, std::move(f.scan_source));
  }
  return d;
}

void Devices::add_scanner(size_t film, std::string name, touch::TouchConfig config,
                          std::unique_ptr<touch::ScanSource> source) {
  auto sc = std::make_unique<Scanner>();
  sc->film = film;
  sc->name = std::move(name);
  sc->default_side = side_of_z(config.pipeline.plane_z_m);
  sc->config = config;
  // Live: events are stamped when the pipeline makes them. Fixed-step frames use the scan
  // stamps (arrival), which is what their frame clock compares against.
  if (!setup_.frame_clock) config.pipeline.clock = [] { return now(); };
  if (!source) source = touch::make_lms200_source(config.scanner);
  auto runtime = touch::TouchRuntime::create(config, std::move(source), setup_.touch_options);
  if (runtime) {
    sc->runtime = std::move(*runtime);
    Scanner* self = sc.get();
    sc->runtime->set_frame_callback(
        [self](const touch::Scan&, const touch::TouchFrame& frame) { self->learning = frame.learning; });
  } else {
    // The exhibit still runs (without this scanner) on what is valid; the HUD and the log say why.
    sc->error = runtime.error().message;
    log().error("{}: {} (running without touch)", sc->name, sc->error);
  }
  scanners_.push_back(std::move(sc));
}

bool Devices::has_touch() const {
  return std::any_of(scanners_.begin(), scanners_.end(), [](const auto& s) { return s->runtime != nullptr; });
}

touch::TouchRuntime* Devices::touch_runtime() {
  return scanners_.empty() || !setup_.touch ? nullptr : scanners_.front()->runtime.get();
}

touch::TouchRuntime* Devices::touch_runtime_of_film(size_t film) {
  for (auto& s : scanners_)
    if (s->film == film) return s->runtime.get();
  return nullptr;
}

Side Devices::default_touch_side(size_t film) const {
  for (const auto& s : scanners_)
    if (s->film == film) return s->default_side;
  return scanners_.empty() ? Side::kFront : scanners_.front()->default_side;
}

Devices::~Devices() { stop(); }

void Devices::on_head_sample(const tracking::HeadSample& s) {
  std::lock_guard lock(head_mutex_);
  tracks_[viewer_of(s)].newest = s;
  // Bounded: a frame loop that lags by more than 60000 samples per viewer (1000 s at 60 Hz) loses
  // the oldest ones.
  if (setup_.frame_clock) {
    const size_t viewers = setup_.viewers ? size_t(std::max(1, setup_.viewers->max_viewers)) : 1;
    if (head_history_.size() >= 60 * 1000 * viewers)
      head_history_.erase(head_history_.begin(), head_history_.begin() + static_cast<std::ptrdiff_t>(1000 * viewers));
    head_history_.push_back(s);
  }
}

double Devices::ipd_of(int id) const {
  return id >= 0 && size_t(id) < setup_.viewer_ipd_m.size() ? setup_.viewer_ipd_m[size_t(id)] : 0.0;
}

const viewer::ViewerSample* Devices::Heads::find(int id) const {
  for (const auto& v : viewers)
    if (v.id == id) return &v;
  return nullptr;
}

void Devices::start() {
  stopping_ = false;
  for (auto& sc : scanners_) {
    if (!sc->runtime) continue;
    if (Status s = sc->runtime->start(); !s) log().error("{}: {} (running without touch)", sc->name, s.error().message);
    for (const auto& e : sc->runtime->output_errors()) log().warn("{}: {}", sc->name, e);
    log().info("{}: outputs: {}", sc->name, touch::describe_outputs(sc->config, *sc->runtime));
  }
  if (tracker_) {
    auto try_start = [this]() -> bool {
      Status s = tracker_->start(
          [this](const tracking::HeadSample& sample) { on_head_sample(sample); },
          setup_.viewers ? tracking::HeadTracker::Deliver::kEvery : tracking::HeadTracker::Deliver::kPrimary);
      std::lock_guard lock(head_mutex_);
      head_start_error_ = s.ok() ? "" : s.error().message;
      return s.ok();
    };
    if (try_start()) {
      head_started_ = true;
      log().info("head: started {}", tracker_->source().describe());
    } else {
      log().warn("head: {} (retrying every {:.1f} s; default eyes meanwhile)", head_start_error_,
                 setup_.device_retry_s);
      head_retry_ = std::thread([this, try_start] {
        while (!stopping_) {
          for (double waited = 0; waited < setup_.device_retry_s && !stopping_; waited += 0.05) {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
          }
          if (stopping_) return;
          if (try_start()) {
            head_started_ = true;
            log().info("head: started {}", tracker_->source().describe());
            return;
          }
        }
      });
    }
  }
}

void Devices::stop() {
  stopping_ = true;
  if (head_retry_.joinable()) head_retry_.join();
  if (tracker_) tracker_->stop();
  for (auto& sc : scanners_)
    if (sc->runtime) sc->runtime->stop();
}

namespace {
// Never extrapolate a frame-clock sample further than this (the head filter's own default cap).
constexpr double kMaxExtrapolationS = 0.2;
// A viewer whose newest sample is older than this is forgotten (several viewers).
constexpr double kForgetViewerS = 60.0;

// `newest` moved by the velocity from `previous` to it over (display_t - newest.stamp).
Vec3 extrapolate(const tracking::HeadSample& newest, const std::optional<tracking::HeadSample>& previous,
                 Time display_t) {
  if (!previous) return newest.position_m;
  const double dt = to_seconds(newest.stamp - previous->stamp);
  if (!(dt > 1e-4) || dt > kMaxExtrapolationS) return newest.position_m;
  const double ahead = std::clamp(to_seconds(display_t - newest.stamp), 0.0, kMaxExtrapolationS);
  return newest.position_m + (newest.position_m - previous->position_m) * (ahead / dt);
}
}  // namespace

Devices::Heads Devices::heads_at(Time t, std::optional<Time> display_t) {
  Heads out;
  if (!tracker_) return out;
  const Time display = display_t.value_or(t);
  std::lock_guard lock(head_mutex_);
  std::optional<Time> newest;
  if (setup_.frame_clock) {
    // Each viewer's newest sample that had arrived by t; later ones wait for their frame.
    size_t used = 0;
    while (used < head_history_.size() && head_history_[used].stamp <= t) {
      ViewerTrack& track = tracks_[viewer_of(head_history_[used])];
      track.frame_prev = track.frame;
      track.frame = head_history_[used++];
    }
    head_history_.erase(head_history_.begin(), head_history_.begin() + static_cast<std::ptrdiff_t>(used));
    for (const auto& [id, track] : tracks_) {
      if (!track.frame) continue;
      out.viewers.push_back({id, track.frame->stamp, extrapolate(*track.frame, track.frame_prev, display), ipd_of(id)});
      if (!newest || track.frame->stamp > *newest) newest = track.frame->stamp;
    }
  } else {
    // The filter's prediction for the display time while it tracks a viewer; else the viewer's
    // last sample with its real stamp, so the view planner holds it and then times out.
    std::map<int, Vec3> predicted;
    if (setup_.viewers) {
      for (const auto& v : tracker_->viewers(display)) predicted[v.id] = v.sample.position_m;
    } else if (const auto p = tracker_->at(display)) {
      predicted[0] = p->position_m;
    }
    for (const auto& [id, track] : tracks_) {
      if (!track.newest) continue;
      const auto p = predicted.find(id);
      out.viewers.push_back(
          {id, track.newest->stamp, p != predicted.end() ? p->second : track.newest->position_m, ipd_of(id)});
      if (!newest || track.newest->stamp > *newest) newest = track.newest->stamp;
    }
  }
  if (newest) out.age_s = std::max(0.0, to_seconds(t - *newest));
  // Viewers silent for a minute are gone for good (ids are not reused; the map stays small).
  if (setup_.viewers) {
    std::erase_if(tracks_, [&](const auto& kv) {
      const auto& last = kv.second.newest;
      return last && to_seconds(t - last->stamp) > kForgetViewerS;
    });
  }
  return out;
}

Devices::Head Devices::head_at(Time t, std::optional<Time> display_t) {
  Head out;
  const Heads heads = heads_at(t, display_t);
  if (heads.viewers.empty()) return out;
  const auto& v = heads.viewers.front();
  out.sample = viewer::HeadSample{v.stamp, v.eye_m};
  out.age_s = std::max(0.0, to_seconds(t - v.stamp));
  return out;
}

std::optional<viewer::HeadSample> Devices::head_late(Time arrival_by, Time display_t, int id) {
  if (!tracker_) return std::nullopt;
  std::lock_guard lock(head_mutex_);
  const auto track = tracks_.find(id);
  if (setup_.frame_clock) {
    std::optional<tracking::HeadSample> newest, previous;
    if (track != tracks_.end()) {
      newest = track->second.frame;
      previous = track->second.frame_prev;
    }
    for (const auto& s : head_history_) {
      if (s.stamp > arrival_by) break;
      if (viewer_of(s) != id) continue;
      previous = newest;
      newest = s;
    }
    if (!newest) return std::nullopt;
    return viewer::HeadSample{newest->stamp, extrapolate(*newest, previous, display_t)};
  }
  if (track == tracks_.end() || !track->second.newest) return std::nullopt;
  std::optional<Vec3> predicted;
  if (setup_.viewers) {
    for (const auto& v : tracker_->viewers(display_t))
      if (v.id == id) predicted = v.sample.position_m;
  } else if (const auto p = tracker_->at(display_t)) {
    predicted = p->position_m;
  }
  if (!predicted) return std::nullopt;
  return viewer::HeadSample{track->second.newest->stamp, *predicted};
}

std::vector<Devices::FilmTouchEvent> Devices::touches_until(Time t) {
  std::vector<FilmTouchEvent> out;
  for (auto& sc : scanners_) {
    if (!sc->runtime) continue;
    auto fresh = sc->runtime->events().drain();
    auto& pending = sc->pending;
    pending.insert(pending.end(), fresh.begin(), fresh.end());
    size_t n = 0;
    if (setup_.frame_clock) {
      while (n < pending.size() && pending[n].event_stamp <= t) ++n;
    } else {
      n = pending.size();
    }
    for (size_t i = 0; i < n; ++i) out.push_back({sc->film, pending[i]});
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(n));
  }
  // Several scanners: one time line (each scanner's own order kept).
  if (scanners_.size() > 1) {
    std::stable_sort(out.begin(), out.end(), [](const FilmTouchEvent& a, const FilmTouchEvent& b) {
      return a.event.event_stamp < b.event.event_stamp;
    });
  }
  for (const auto& e : out) {
    if (!newest_touch_scan_ || e.event.scan_stamp > *newest_touch_scan_) newest_touch_scan_ = e.event.scan_stamp;
  }
  return out;
}

std::optional<double> Devices::touch_age_s(Time t) const {
  if (!newest_touch_scan_) return std::nullopt;
  return std::max(0.0, to_seconds(t - *newest_touch_scan_));
}

std::vector<viewer::HudDevice> Devices::status(Time t, bool tracked) {
  std::vector<viewer::HudDevice> out;
  if (tracker_) {
    viewer::HudDevice d{"head", false, ""};
    const auto st = tracker_->source_stats();
    std::string start_error;
    {
      std::lock_guard lock(head_mutex_);
      start_error = head_start_error_;
    }
    if (!head_started_) {
      d.status = "cannot start: " + start_error + " (retrying)";
    } else if (!st.connected) {
      d.status = tracker_->source().describe() + ": disconnected";
    } else {
      d.ok = true;
      d.status = fmt::format("{}: {:.0f} Hz, {}", tracker_->source().describe(), st.rate_hz,
                             tracked ? "tracking" : "nobody tracked");
    }
    // Why inputs were refused or connections dropped, per reason (a version mismatch, garbage).
    if (st.rejected > 0) d.status += " (rejected: " + tracking::describe_reason_counts(st.rejected_by_reason) + ")";
    if (!st.dropped_by_reason.empty())
      d.status += " (dropped: " + tracking::describe_reason_counts(st.dropped_by_reason) + ")";
    out.push_back(d);
  } else {
    out.push_back({"head", true, "off (no tracking source): default eyes"});
  }
  for (const auto& sc : scanners_) {
    if (sc->runtime) {
      const auto st = sc->runtime->stats();
      viewer::HudDevice d{sc->name, st.source.connected, ""};
      d.status = fmt::format("{} {:.1f} Hz, {} scans{}", st.source.state.empty() ? "?" : st.source.state,
                             st.source.scan_rate_hz, st.scans,
                             st.source.connected && sc->learning ? ", learning background" : "");
      out.push_back(d);
    } else {
      out.push_back({sc->name, false, "not running: " + sc->error});
    }
  }
  if (scanners_.empty()) out.push_back({"touch", true, "off (no touch section)"});
  if (last_ok_.size() != out.size()) {
    // The first look is the baseline: a device still connecting is news, not a failure.
    last_ok_.assign(out.size(), true);
    last_logged_.assign(out.size(), t);
    for (size_t i = 0; i < out.size(); ++i) {
      if (!out[i].ok) log().info("{}: {}", out[i].name, out[i].status);
      last_ok_[i] = out[i].ok;
    }
  }
  for (size_t i = 0; i < out.size(); ++i) {
    if (out[i].ok != last_ok_[i]) {
      if (out[i].ok) {
        log().info("{}: back: {}", out[i].name, out[i].status);
      } else {
        log().warn("{}: down: {} (rendering goes on{})", out[i].name, out[i].status,
                   out[i].name == "head" ? " with the default eyes" : " without touch");
      }
      last_ok_[i] = out[i].ok;
      last_logged_[i] = t;
    } else if (!out[i].ok && reminder_s > 0 && to_seconds(t - last_logged_[i]) >= reminder_s) {
      log().warn("{}: still down: {}", out[i].name, out[i].status);
      last_logged_[i] = t;
    }
  }
  return out;
}

}  // namespace fog::runtime
