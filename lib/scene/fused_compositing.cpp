#include "scene/fused_compositing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tsubu::detail {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// u at t on a segment (t1 > t0 for every segment a drawable gives; a zero
// length keeps u0 rather than divide by 0).
float u_at(const RaySegment& s, float t) {
  const float len = s.t1 - s.t0;
  return len > 0.0f ? s.u0 + (s.u1 - s.u0) * ((t - s.t0) / len) : s.u0;
}

// Adds a premultiplied piece behind what is composited so far.
void over(FusedPixel& p, const glm::vec3& c, float alpha, float t) {
  if (!(alpha > 0.0f)) return;
  if (!p.any) p.any = true, p.t_first = t;
  p.color += p.transmittance * c;
  p.transmittance *= 1.0f - std::min(alpha, 1.0f);
}

// Overlapping media on [a, b]: sub-steps no longer than the smallest
// max_step() of them (at most 256), each with the summed optical depth and
// the extinction-weighted colour at its middle. This is the limit of the
// stochastic mode: the first accepted fragment among independent media has
// density Σσ_i exp(-∫Σσ) and is medium i's with probability σ_i / Σσ.
void overlapped(FusedPixel& p, std::span<const RaySegment* const> active, float a, float b) {
  float h = kInf;
  for (const RaySegment* s : active) h = std::min(h, s->medium->max_step());
  const float len = b - a;
  const int n =
      h > 0.0f && std::isfinite(h) ? int(std::clamp(std::ceil(len / h), 1.0f, 256.0f)) : 1;
  const float dl = len / float(n);
  for (int k = 0; k < n; ++k) {
    const float p0 = a + float(k) * dl, p1 = p0 + dl, mid = 0.5f * (p0 + p1);
    float depth = 0.0f;
    glm::vec3 weighted(0.0f);
    for (const RaySegment* s : active) {
      const float d = dl * s->medium->mean_extinction(u_at(*s, p0), u_at(*s, p1));
      if (!(d > 0.0f)) continue;
      depth += d;
      weighted += d * s->medium->color(u_at(*s, mid));
    }
    if (!(depth > 0.0f)) continue;
    const float alpha = -std::expm1(-depth);
    over(p, alpha * weighted / depth, alpha, p0);
  }
}

}  // namespace

FusedPixel RayMerger::composite(std::span<const RayTraversable* const> objects, int x, int y,
                                float t1, float stop_alpha) {
  const std::size_t n = objects.size();
  if (content_.size() < n) content_.resize(n);
  cursor_.assign(n, 0);
  layers_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    content_[i].clear();
    objects[i]->trace(x, y, 0.0f, t1, stop_alpha, content_[i]);
    const auto& ls = content_[i].layers;
    for (std::size_t k = 0; k < ls.size(); ++k)
      if (ls[k].t < t1) layers_.push_back({ls[k].t, std::uint32_t(i), std::uint32_t(k)});
  }
  // Stable: equal t keeps object order, then each object's own order.
  std::stable_sort(layers_.begin(), layers_.end(),
                   [](const LayerRef& a, const LayerRef& b) { return a.t < b.t; });

  FusedPixel p;
  std::size_t li = 0;
  float cur = 0.0f;
  for (;;) {
    // Layers at the current position (or before it, which only a drawable
    // giving t < 0 could cause) come first.
    while (li < layers_.size() && !(layers_[li].t > cur)) {
      const LayerRef& r = layers_[li++];
      const RayLayer& l = content_[r.object].layers[r.index];
      over(p, glm::vec3(l.rgba), l.rgba.a, std::max(l.t, 0.0f));
      p.t_end = std::max(cur, l.t);
      if (1.0f - p.transmittance >= stop_alpha) return p;
    }
    // The next event, and the segments that cover [cur, next).
    float next = li < layers_.size() ? layers_[li].t : kInf;
    active_.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const auto& segs = content_[i].segments;
      std::size_t& c = cursor_[i];
      while (c < segs.size() && !(segs[c].t1 > cur)) ++c;
      if (c == segs.size()) continue;
      const RaySegment& s = segs[c];
      if (s.t0 <= cur) {
        active_.push_back(&s);
        next = std::min(next, s.t1);
      } else {
        next = std::min(next, s.t0);
      }
    }
    next = std::min(next, t1);
    if (!(next > cur)) return p;         // at t1: the layers here were taken above
    if (!std::isfinite(next)) return p;  // no content left
    if (!active_.empty()) {
      if (active_.size() == 1) {
        const RaySegment& s = *active_[0];
        const glm::vec4 c = s.medium->piece(u_at(s, cur), u_at(s, next), next - cur);
        over(p, glm::vec3(c), c.a, cur);
      } else {
        overlapped(p, active_, cur, next);
      }
    }
    cur = next;
    p.t_end = cur;
    if (1.0f - p.transmittance >= stop_alpha) return p;
  }
}

}  // namespace tsubu::detail
