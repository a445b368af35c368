#include "fog/tracking/multi_head_filter.hpp"

#include <algorithm>
#include <limits>

namespace fog::tracking {

MultiHeadFilter::MultiHeadFilter(MultiHeadOptions options) : options_(std::move(options)) { reset(); }

void MultiHeadFilter::reset() {
  tracks_.clear();
  next_id_ = int(options_.fixed_targets.size());
  retired_ = {};
  stats_ = {};
}

const HeadFilter* MultiHeadFilter::filter(int id) const {
  for (const auto& t : tracks_)
    if (t.id == id && id >= 0) return &t.filter;
  return nullptr;
}

HeadFilterStats MultiHeadFilter::filter_stats() const {
  HeadFilterStats sum = retired_;
  for (const auto& t : tracks_) {
    sum.accepted += t.filter.stats().accepted;
    sum.rejected_jumps += t.filter.stats().rejected_jumps;
    sum.reseeds += t.filter.stats().reseeds;
  }
  return sum;
}

void MultiHeadFilter::prune(Time t) {
  auto gone = [&](const Track& tr) {
    const Time newest = tr.last_raw ? tr.last_raw->stamp : tr.first_seen;
    const double age_s = to_seconds(t - newest);
    // An unconfirmed head that stopped being seen was a false detection: drop it at once.
    return age_s > (tr.id < 0 ? options_.filter.timeout_s : options_.forget_after_s);
  };
  for (const auto& tr : tracks_) {
    if (!gone(tr)) continue;
    retired_.accepted += tr.filter.stats().accepted;
    retired_.rejected_jumps += tr.filter.stats().rejected_jumps;
    retired_.reseeds += tr.filter.stats().reseeds;
  }
  std::erase_if(tracks_, gone);
}

int MultiHeadFilter::active_count(Time t) const {
  return int(std::count_if(tracks_.begin(), tracks_.end(), [&](const Track& tr) { return tr.filter.tracking(t); }));
}

MultiHeadFilter::Track* MultiHeadFilter::find_by_target(int target) {
  for (auto& t : tracks_)
    if (t.target == target) return &t;
  return nullptr;
}

double MultiHeadFilter::match_distance(const Track& t, const Vec3& source_m) const {
  Vec3 d = source_m - t.last_source_m;
  d.z() *= options_.depth_weight;
  return d.norm();
}

MultiHeadFilter::Track* MultiHeadFilter::find_by_position(const HeadSample& s, const Vec3& source_m) {
  Track* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  for (auto& t : tracks_) {
    if (t.target >= 0 || !t.last_raw || t.last_raw->stamp >= s.stamp) continue;  // taken in this frame
    const double dt = to_seconds(s.stamp - t.last_raw->stamp);
    const double gate =
        options_.filter.max_jump_m + options_.filter.max_speed_mps * std::min(dt, options_.filter.timeout_s);
    const double d = match_distance(t, source_m);
    if (d <= gate && d < best_d) {
      best = &t;
      best_d = d;
    }
  }
  return best;
}

MultiHeadFilter::Track& MultiHeadFilter::add(int id, int target, const HeadSample& s) {
  Track t{.id = id, .target = target, .filter = HeadFilter(options_.filter), .first_seen = s.stamp};
  if (id >= 0) ++stats_.new_viewers;
  tracks_.push_back(std::move(t));
  return tracks_.back();
}

std::optional<HeadSample> MultiHeadFilter::update(const HeadSample& raw, SampleFrame frame) {
  HeadSample s = to_screen(raw, frame, options_.filter.tracker_to_screen);
  if (!s.position_m.allFinite()) return std::nullopt;
  prune(s.stamp);

  Track* tr = nullptr;
  if (raw.viewer_id >= 0) {
    // A replay of filtered samples: the recorded id is the identity.
    for (auto& t : tracks_)
      if (t.id == raw.viewer_id) tr = &t;
    if (!tr) {
      tr = &add(raw.viewer_id, raw.target, s);
      next_id_ = std::max(next_id_, raw.viewer_id + 1);
    }
  } else if (raw.target >= 0) {
    const auto& fixed = options_.fixed_targets;
    if (!fixed.empty()) {
      const auto it = std::find(fixed.begin(), fixed.end(), raw.target);
      if (it == fixed.end()) {
        ++stats_.refused_target;
        return std::nullopt;
      }
      tr = find_by_target(raw.target);
      if (!tr) tr = &add(int(it - fixed.begin()), raw.target, s);
    } else {
      tr = find_by_target(raw.target);
      if (!tr) {
        if (active_count(s.stamp) >= options_.max_viewers) {
          ++stats_.refused_target;
          return std::nullopt;
        }
        tr = &add(next_id_++, raw.target, s);
      }
    }
  } else {
    tr = find_by_position(s, raw.position_m);
    if (tr && tr->id >= 0 && !tr->filter.tracking(s.stamp)) ++stats_.regained;
    if (!tr && active_count(s.stamp) < options_.max_viewers) {
      const bool confirmed = options_.confirm_samples <= 1;
      tr = &add(confirmed ? next_id_++ : -1, -1, s);
    }
    if (!tr) {
      // Everybody's slot is taken: the nearest viewer's filter decides (a jump it rejects, or a
      // new person in that place once the jump is confirmed).
      double best_d = std::numeric_limits<double>::infinity();
      for (auto& t : tracks_) {
        if (t.target >= 0 || !t.filter.tracking(s.stamp) || (t.last_raw && t.last_raw->stamp >= s.stamp)) continue;
        const double d = t.last_raw ? match_distance(t, raw.position_m) : 0.0;
        if (d < best_d) {
          best_d = d;
          tr = &t;
        }
      }
      if (!tr) return std::nullopt;
    }
  }

  auto out = tr->filter.update(s, SampleFrame::kScreen);
  if (!out) return std::nullopt;
  // A re-seed (a confirmed jump, or a return after a timeout) moves the reference too.
  tr->last_raw = s;
  tr->last_source_m = raw.position_m;
  if (tr->id < 0) {
    if (++tr->pending < options_.confirm_samples) return std::nullopt;
    tr->id = next_id_++;
    ++stats_.new_viewers;
  }
  out->viewer_id = tr->id;
  out->target = tr->target;
  return out;
}

std::vector<TrackedViewer> MultiHeadFilter::predict(Time t) const {
  std::vector<TrackedViewer> out;
  for (const auto& tr : tracks_) {
    if (tr.id < 0) continue;
    auto p = tr.filter.predict(t);
    if (!p) continue;
    p->viewer_id = tr.id;
    p->target = tr.target;
    out.push_back({tr.id, tr.target, tr.first_seen, *p});
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

std::optional<int> MultiHeadFilter::primary(Time t) const {
  const Track* best = nullptr;
  for (const auto& tr : tracks_) {
    if (tr.id < 0 || !tr.filter.tracking(t)) continue;
    if (!best || tr.first_seen < best->first_seen || (tr.first_seen == best->first_seen && tr.id < best->id))
      best = &tr;
  }
  if (!best) return std::nullopt;
  return best->id;
}

std::optional<HeadSample> MultiHeadFilter::predict_primary(Time t) const {
  const auto id = primary(t);
  if (!id) return std::nullopt;
  for (const auto& tr : tracks_) {
    if (tr.id != *id) continue;
    auto p = tr.filter.predict(t);
    if (p) {
      p->viewer_id = tr.id;
      p->target = tr.target;
    }
    return p;
  }
  return std::nullopt;
}

}  // namespace fog::tracking
