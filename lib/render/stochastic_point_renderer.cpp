#include "tsubu/render/stochastic_point_renderer.hpp"

#include <algorithm>

#include "render/point_splat.hpp"
#include "tsubu/core/random.hpp"

namespace tsubu {

namespace {

class PointDrawable final : public Drawable {
 public:
  PointDrawable(const PointObject& points, const StochasticPointRenderer::Params& params,
                const FrameContext& frame)
      : points_(points),
        params_(params),
        frame_(frame),
        lights_(frame.lights.begin(), frame.lights.end()) {
    const CameraFrame& cam = *frame.camera;
    const glm::mat4 m = frame.model;
    normal_matrix_ = glm::transpose(glm::inverse(glm::mat3(m)));
    shaded_ = params.shading.enabled() && !lights_.empty() && !points.normals.empty();
    TileGrid grid{cam.width, cam.height, std::max(frame.tile_size, 1)};
    const glm::vec3* pos = points.positions.data();
    const float* sizes = points.sizes.empty() ? nullptr : points.sizes.data();
    const float d = params.point_size_px;
    bins_ = detail::bin_points(
        points.positions.size(), cam, grid, frame.threading,
        [&](std::size_t i) { return glm::vec3(m * glm::vec4(pos[i], 1.0f)); },
        [&](std::size_t i) { return sizes ? sizes[i] : d; });
    if (!bins_.ids.empty()) shade_points(cam);
  }

  DrawableTraits traits() const override {
    DrawableTraits t;
    t.stochastic = params_.opacity < 1.0f || points_.set_count() > 1;
    t.shaded = shaded_;
    t.empty = bins_.ids.empty();
    return t;
  }

  void render_tile(const TileContext& ctx, PassBuffer& out) const override {
    const TileGrid& g = bins_.grid;
    // The bins use the compositor's tile size, but visit every bin tile that
    // overlaps ctx.tile in case they differ.
    const int bx0 = ctx.tile.x0 / g.tile_size, bx1 = (ctx.tile.x1 - 1) / g.tile_size;
    const int by0 = ctx.tile.y0 / g.tile_size, by1 = (ctx.tile.y1 - 1) / g.tile_size;
    // Which ids this pass draws: the pass's particle set, or all points.
    std::uint64_t lo = 0, hi = points_.positions.size();
    if (points_.set_count() > 1) {
      const std::size_t k = ctx.pass % points_.set_count();
      lo = points_.set_offsets[k];
      hi = points_.set_offsets[k + 1];
    }
    const bool thin = params_.opacity < 1.0f;
    const RandomStream rng(frame_.seed, ctx.pass, 0, frame_.object_id);
    for (int by = by0; by <= by1; ++by) {
      for (int bx = bx0; bx <= bx1; ++bx) {
        const int t = by * g.tiles_x() + bx;
        const std::uint32_t* ids = bins_.ids.data();
        // Ids in a bin are sorted: a set is a contiguous sub-range.
        const std::uint64_t first =
            std::lower_bound(ids + bins_.offsets[t], ids + bins_.offsets[t + 1], std::uint32_t(lo)) - ids;
        const std::uint64_t last =
            std::lower_bound(ids + first, ids + bins_.offsets[t + 1], std::uint32_t(hi)) - ids;
        for (std::uint64_t k = first; k != last; ++k) {
          const std::uint32_t id = ids[k];
          if (thin && !(rng.uniform(id) < params_.opacity)) continue;
          const detail::ProjectedPoint& p = bins_.binned[k];
          const glm::vec4& rgba = colors_[id];
          detail::for_each_covered_pixel(p, ctx.tile,
                                         [&](int x, int y) { out.write(x, y, rgba, p.z); });
        }
      }
    }
  }

 private:
  // A point's colour is the same in every pass of a frame (lights and camera
  // are fixed), so it is shaded once here, not once per pass and pixel.
  void shade_points(const CameraFrame& cam) {
    const std::size_t n = points_.positions.size();
    colors_.resize(n);
    parallel_for(n, 1 << 14, frame_.threading, [&](std::size_t b, std::size_t e) {
      for (std::size_t id = b; id < e; ++id) colors_[id] = glm::vec4(color_of(id, cam), 1.0f);
    });
  }

  glm::vec3 color_of(std::size_t id, const CameraFrame& cam) const {
    const glm::u8vec3 c8 = points_.colors.empty() ? points_.color : points_.colors[id];
    const glm::vec3 c = glm::vec3(c8) * (1.0f / 255.0f);
    if (!shaded_) return c;
    const glm::vec3 p = glm::vec3(frame_.model * glm::vec4(points_.positions[id], 1.0f));
    glm::vec3 n = normal_matrix_ * points_.normals[id];
    const float nl = glm::length(n);
    if (!(nl > 0.0f)) return c;
    n /= nl;
    const glm::vec3 v =
        cam.projection == Projection::Perspective ? glm::normalize(p - cam.eye) : cam.forward;
    return shade(params_.shading, c, n, p, v, lights_.data(), lights_.size());
  }

  const PointObject& points_;
  StochasticPointRenderer::Params params_;
  FrameContext frame_;
  std::vector<Light> lights_;
  glm::mat3 normal_matrix_{1.0f};
  bool shaded_ = false;
  detail::TileBins bins_;
  detail::RawBuffer<glm::vec4> colors_;  // per point, shaded for this frame
};

}  // namespace

std::unique_ptr<Drawable> StochasticPointRenderer::prepare(const Object& object,
                                                           const FrameContext& frame) const {
  const auto* points = std::get_if<PointObject>(&object);
  if (!points)
    throw Error(ErrorKind::InvalidArgument, "StochasticPointRenderer draws a PointObject, not a " +
                                                std::string(type_name(object)));
  if (!(params_.opacity >= 0.0f && params_.opacity <= 1.0f))
    throw invalid_argument("StochasticPointRenderer opacity must be in [0, 1]");
  if (!(params_.point_size_px > 0.0f) || params_.point_size_px > 256.0f)
    throw invalid_argument("StochasticPointRenderer point size must be in (0, 256] pixels");
  return std::make_unique<PointDrawable>(*points, params_, frame);
}

}  // namespace tsubu
