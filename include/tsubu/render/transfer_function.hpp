// A transfer function: a colour map and an opacity map over a value range, each
// built from control points and tabulated at a fixed resolution (as in KVS's
// TransferFunction, ColorMap and OpacityMap).
#pragma once

#include <string_view>
#include <vector>

#include "tsubu/core/error.hpp"
#include "tsubu/core/math.hpp"

namespace tsubu {

struct ColorPoint {
  float value;  // in the map's own [0, 1] coordinate
  glm::vec3 color;
};
struct OpacityPoint {
  float value;  // in [0, 1]
  float opacity;
};

enum class ColorMapPreset : std::uint8_t { Rainbow, CoolWarm, Viridis, Grayscale };

class TransferFunction {
 public:
  // The default: rainbow colours and a linear opacity ramp from 0 to 1, on [0, 1].
  TransferFunction();
  TransferFunction(std::vector<ColorPoint> colors, std::vector<OpacityPoint> opacities,
                   int resolution = 256);

  static TransferFunction preset(ColorMapPreset preset, int resolution = 256);

  // Replaces the maps; the control points are sorted by value and clamped to [0, 1].
  void set_colors(std::vector<ColorPoint> points);
  void set_opacities(std::vector<OpacityPoint> points);
  void set_constant_opacity(float opacity);
  void set_range(float min_value, float max_value);
  void set_resolution(int resolution);

  float min_value() const { return min_; }
  float max_value() const { return max_; }
  bool has_range() const { return has_range_; }
  int resolution() const { return static_cast<int>(opacity_table_.size()); }

  // Colour and opacity at a data value, linearly interpolated in the tables;
  // values outside the range clamp to its ends; NaN maps to transparent black.
  glm::vec4 sample(float value) const;
  float opacity(float value) const { return sample(value).a; }
  // The same with the value already normalised to [0, 1].
  glm::vec4 sample_normalized(float u) const;

  // The table entries, resolution() each: for kernels that index directly.
  const std::vector<glm::vec3>& color_table() const { return color_table_; }
  const std::vector<float>& opacity_table() const { return opacity_table_; }
  const std::vector<ColorPoint>& color_points() const { return color_points_; }
  const std::vector<OpacityPoint>& opacity_points() const { return opacity_points_; }

  // The largest opacity over [u0, u1] (normalised), for empty-space skipping: an
  // interval whose maximum is 0 can be skipped without changing the image.
  float max_opacity_normalized(float u0, float u1) const;

  // A value in [0, 1] along the range (before clamping).
  float normalize(float value) const {
    const float span = max_ - min_;
    return span > 0.0f ? (value - min_) / span : 0.0f;
  }

  Validation validate() const;

 private:
  void rebuild();

  std::vector<ColorPoint> color_points_;
  std::vector<OpacityPoint> opacity_points_;
  std::vector<glm::vec3> color_table_;
  std::vector<float> opacity_table_;
  float min_ = 0.0f, max_ = 1.0f;
  bool has_range_ = false;
};

}  // namespace tsubu
