#include "tsubu/render/transfer_function.hpp"

#include <algorithm>
#include <cmath>

namespace tsubu {

TransferFunction::TransferFunction() : TransferFunction(preset(ColorMapPreset::Rainbow)) {}

TransferFunction::TransferFunction(std::vector<ColorPoint> colors,
                                   std::vector<OpacityPoint> opacities, int resolution) {
  color_points_ = std::move(colors);
  opacity_points_ = std::move(opacities);
  color_table_.resize(std::size_t(std::max(resolution, 2)));
  opacity_table_.resize(color_table_.size());
  rebuild();
}

TransferFunction TransferFunction::preset(ColorMapPreset preset, int resolution) {
  std::vector<ColorPoint> c;
  switch (preset) {
    case ColorMapPreset::Rainbow:  // KVS's default: blue, cyan, green, yellow, red
      c = {{0.0f, {0, 0, 1}},
           {0.25f, {0, 1, 1}},
           {0.5f, {0, 1, 0}},
           {0.75f, {1, 1, 0}},
           {1.0f, {1, 0, 0}}};
      break;
    case ColorMapPreset::CoolWarm:  // Moreland's diverging map, end points and middle
      c = {{0.0f, {0.230f, 0.299f, 0.754f}},
           {0.5f, {0.865f, 0.865f, 0.865f}},
           {1.0f, {0.706f, 0.016f, 0.150f}}};
      break;
    case ColorMapPreset::Viridis:  // matplotlib's viridis at nine stops
      c = {{0.000f, {0.267f, 0.005f, 0.329f}}, {0.125f, {0.283f, 0.141f, 0.458f}},
           {0.250f, {0.254f, 0.265f, 0.530f}}, {0.375f, {0.207f, 0.372f, 0.553f}},
           {0.500f, {0.164f, 0.471f, 0.558f}}, {0.625f, {0.128f, 0.567f, 0.551f}},
           {0.750f, {0.135f, 0.659f, 0.518f}}, {0.875f, {0.478f, 0.821f, 0.318f}},
           {1.000f, {0.993f, 0.906f, 0.144f}}};
      break;
    case ColorMapPreset::Grayscale:
      c = {{0.0f, {0, 0, 0}}, {1.0f, {1, 1, 1}}};
      break;
  }
  return TransferFunction(std::move(c), {{0.0f, 0.0f}, {1.0f, 1.0f}}, resolution);
}

void TransferFunction::set_colors(std::vector<ColorPoint> points) {
  color_points_ = std::move(points);
  rebuild();
}
void TransferFunction::set_opacities(std::vector<OpacityPoint> points) {
  opacity_points_ = std::move(points);
  rebuild();
}
void TransferFunction::set_constant_opacity(float opacity) {
  set_opacities({{0.0f, opacity}, {1.0f, opacity}});
}
void TransferFunction::set_range(float min_value, float max_value) {
  min_ = min_value;
  max_ = max_value;
  has_range_ = true;
}
void TransferFunction::set_resolution(int resolution) {
  color_table_.resize(std::size_t(std::max(resolution, 2)));
  opacity_table_.resize(color_table_.size());
  rebuild();
}

namespace {
// Piecewise-linear interpolation of control points at u; flat beyond the ends.
template <class P, class V, class Get>
V interpolate(const std::vector<P>& pts, float u, Get get, V fallback) {
  if (pts.empty()) return fallback;
  if (u <= pts.front().value) return get(pts.front());
  if (u >= pts.back().value) return get(pts.back());
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (u <= pts[i].value) {
      const float span = pts[i].value - pts[i - 1].value;
      // Coincident control points make a step: take the right one.
      const float t = span > 0.0f ? (u - pts[i - 1].value) / span : 1.0f;
      return get(pts[i - 1]) + t * (get(pts[i]) - get(pts[i - 1]));
    }
  }
  return get(pts.back());
}

template <class P>
void sort_and_clamp(std::vector<P>& pts) {
  for (auto& p : pts) p.value = std::isfinite(p.value) ? std::clamp(p.value, 0.0f, 1.0f) : 0.0f;
  std::stable_sort(pts.begin(), pts.end(),
                   [](const P& a, const P& b) { return a.value < b.value; });
}
}  // namespace

void TransferFunction::rebuild() {
  sort_and_clamp(color_points_);
  sort_and_clamp(opacity_points_);
  const std::size_t n = opacity_table_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const float u = float(i) / float(n - 1);
    color_table_[i] = interpolate(
        color_points_, u, [](const ColorPoint& p) { return p.color; }, glm::vec3(1.0f));
    opacity_table_[i] =
        std::clamp(interpolate(
                       opacity_points_, u, [](const OpacityPoint& p) { return p.opacity; }, 1.0f),
                   0.0f, 1.0f);
  }
}

glm::vec4 TransferFunction::sample_normalized(float u) const {
  if (std::isnan(u)) return glm::vec4(0.0f);
  u = std::clamp(u, 0.0f, 1.0f);
  const float f = u * float(opacity_table_.size() - 1);
  const std::size_t i = std::min(std::size_t(f), opacity_table_.size() - 2);
  const float t = f - float(i);
  const glm::vec3 c = color_table_[i] + t * (color_table_[i + 1] - color_table_[i]);
  const float a = opacity_table_[i] + t * (opacity_table_[i + 1] - opacity_table_[i]);
  return {c, a};
}

glm::vec4 TransferFunction::sample(float value) const {
  return sample_normalized(normalize(value));
}

float TransferFunction::max_opacity_normalized(float u0, float u1) const {
  if (u0 > u1) std::swap(u0, u1);
  const float last = float(opacity_table_.size() - 1);
  const std::size_t i0 = std::size_t(std::floor(std::clamp(u0, 0.0f, 1.0f) * last));
  const std::size_t i1 = std::size_t(std::ceil(std::clamp(u1, 0.0f, 1.0f) * last));
  float m = 0.0f;
  for (std::size_t i = i0; i <= i1 && i < opacity_table_.size(); ++i)
    m = std::max(m, opacity_table_[i]);
  return m;
}

Validation TransferFunction::validate() const {
  if (has_range_ && !(min_ < max_) && !(min_ == max_))
    return invalid_argument("transfer function range min must not exceed max");
  if (!std::isfinite(min_) || !std::isfinite(max_))
    return invalid_argument("transfer function range must be finite");
  for (const auto& p : opacity_points_)
    if (!(p.opacity >= 0.0f && p.opacity <= 1.0f))
      return invalid_argument("opacity control points must lie in [0, 1]");
  return std::nullopt;
}

}  // namespace tsubu
