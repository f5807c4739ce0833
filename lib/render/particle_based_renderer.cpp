#include "tsubu/render/particle_based_renderer.hpp"

#include <algorithm>
#include <limits>

#include "render/point_splat.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/object/packed_normal.hpp"

namespace tsubu {

namespace {

class ParticleDrawable final : public Drawable {
 public:
  ParticleDrawable(const PointObject& points, const ParticleBasedRenderer::Params& params,
                   const FrameContext& frame)
      : points_(points),
        params_(params),
        frame_(frame),
        lights_(frame.lights.begin(), frame.lights.end()),
        L_(params.subpixel_level) {
    const glm::mat4 m = frame.model;
    normal_matrix_ = glm::transpose(glm::inverse(glm::mat3(m)));
    const bool has_normals = !points.normals.empty() || !points.packed_normals.empty();
    shaded_ = params.shading.enabled() && !lights_.empty() && has_normals;
    // The sub-pixel camera: the same view, L times the pixels.
    sub_ = *frame.camera;
    sub_.width *= L_;
    sub_.height *= L_;
    const std::size_t n = points.point_count();
    assign_passes(n);
    const float scale = std::cbrt(std::abs(glm::determinant(glm::mat3(m)))) * params.size_scale;
    const glm::vec3* pos = points.positions.data();
    const float* sizes = points.sizes.empty() ? nullptr : points.sizes.data();
    const float size = points.size;
    const std::uint32_t* order = order_.empty() ? nullptr : order_.data();
    const TileGrid grid{sub_.width, sub_.height, std::max(frame.tile_size, 1) * L_};
    bins_ = detail::bin_points(
        n, sub_, grid, frame.threading,
        [&](std::size_t j) {
          const std::size_t i = order ? order[j] : j;
          return glm::vec3(m * glm::vec4(pos[i], 1.0f));
        },
        [&](std::size_t j) {
          const std::size_t i = order ? order[j] : j;
          const glm::vec3 p(m * glm::vec4(pos[i], 1.0f));
          const float z = glm::dot(p - sub_.eye, sub_.forward);
          const float world = (sizes ? sizes[i] : size) * scale;
          const float px = z > 0.0f ? world / sub_.pixel_length_at(z) : 1.0f;
          // At least one (sub-)pixel; NaN (size 0 at z 0) becomes one too.
          return px > 1.0f ? std::min(px, 4096.0f) : 1.0f;
        });
    colour_bins();
  }

  DrawableTraits traits() const override {
    DrawableTraits t;
    t.stochastic = pass_ranges_.size() > 2;
    t.translucent = L_ > 1;
    t.shaded = shaded_;
    t.empty = bins_.ids.empty();
    return t;
  }

  void render_tile(const TileContext& ctx, PassBuffer& out) const override {
    const std::size_t k = ctx.pass % (pass_ranges_.size() - 1);
    const std::uint32_t lo = std::uint32_t(pass_ranges_[k]),
                        hi = std::uint32_t(pass_ranges_[k + 1]);
    if (L_ == 1) {
      splat(ctx.tile, lo, hi, [&](int x, int y, const glm::vec3& c, float z) {
        out.write(x, y, glm::vec4(c, 1.0f), z);
      });
      return;
    }
    // Splat into the tile's sub-pixels, then average each L x L block.
    const Tile& t = ctx.tile;
    const Tile st{t.x0 * L_, t.y0 * L_, t.x1 * L_, t.y1 * L_, t.index};
    const int sw = st.width(), sh = st.height();
    std::vector<glm::vec3> color(std::size_t(sw) * sh, glm::vec3(0.0f));
    std::vector<float> depth(color.size(), std::numeric_limits<float>::infinity());
    splat(st, lo, hi, [&](int x, int y, const glm::vec3& c, float z) {
      const std::size_t i = std::size_t(y - st.y0) * sw + (x - st.x0);
      if (z < depth[i]) {
        depth[i] = z;
        color[i] = c;
      }
    });
    const float inv = 1.0f / float(L_ * L_);
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) {
        glm::vec3 sum(0.0f);
        int covered = 0;
        float zmin = std::numeric_limits<float>::infinity();
        for (int sy = 0; sy < L_; ++sy)
          for (int sx = 0; sx < L_; ++sx) {
            const std::size_t i = std::size_t((y - t.y0) * L_ + sy) * sw + (x - t.x0) * L_ + sx;
            if (!(depth[i] < std::numeric_limits<float>::infinity())) continue;
            sum += color[i];
            ++covered;
            zmin = std::min(zmin, depth[i]);
          }
        if (covered > 0) out.write(x, y, glm::vec4(sum * inv, float(covered) * inv), zmin);
      }
  }

 private:
  // pass_ranges_[k] .. [k+1]: the ids (positions in binning order) of pass k.
  void assign_passes(std::size_t n) {
    const std::size_t sets = points_.set_count();
    if (sets > 1) {
      pass_ranges_.assign(points_.set_offsets.begin(), points_.set_offsets.end());
      return;
    }
    const std::uint32_t passes = std::max<std::uint32_t>(frame_.pass_count, 1);
    if (passes == 1) {
      pass_ranges_ = {0, n};
      return;
    }
    // One big set: a counting sort of the particles by their hashed pass.
    const RandomStream rng(frame_.seed, 0, 0, frame_.object_id);
    std::vector<std::uint32_t> pass_of(n);
    pass_ranges_.assign(std::size_t(passes) + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      pass_of[i] = std::uint32_t(rng.hash(i, 0x70617373u) % passes);
      ++pass_ranges_[pass_of[i] + 1];
    }
    for (std::uint32_t p = 0; p < passes; ++p) pass_ranges_[p + 1] += pass_ranges_[p];
    std::vector<std::uint64_t> cur(pass_ranges_.begin(), pass_ranges_.end() - 1);
    order_.resize(n);
    for (std::size_t i = 0; i < n; ++i) order_[cur[pass_of[i]]++] = std::uint32_t(i);
  }

  template <class Write>
  void splat(const Tile& tile, std::uint32_t lo, std::uint32_t hi, Write&& write) const {
    const TileGrid& g = bins_.grid;
    const int bx0 = tile.x0 / g.tile_size, bx1 = (tile.x1 - 1) / g.tile_size;
    const int by0 = tile.y0 / g.tile_size, by1 = (tile.y1 - 1) / g.tile_size;
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx) {
        const int t = by * g.tiles_x() + bx;
        const std::uint32_t* first = bins_.ids.data() + bins_.offsets[t];
        const std::uint32_t* last = bins_.ids.data() + bins_.offsets[t + 1];
        // Ids in a bin are sorted: a pass's ids are a contiguous sub-range.
        first = std::lower_bound(first, last, lo);
        last = std::lower_bound(first, last, hi);
        const std::size_t k0 = std::size_t(first - bins_.ids.data()),
                          k1 = std::size_t(last - bins_.ids.data());
        // Bin-ordered copies: the tile streams through memory.
        for (std::size_t k = k0; k < k1; ++k) {
          const detail::ProjectedPoint& p = bins_.binned[k];
          const glm::vec3 c = unpack_rgba8(colors_[k]);
          detail::for_each_covered_pixel(p, tile, [&](int x, int y) { write(x, y, c, p.z); });
        }
      }
  }

  static std::uint32_t pack_rgba8(const glm::vec3& c) {
    return std::uint32_t(to_unorm8(c.r)) | std::uint32_t(to_unorm8(c.g)) << 8 |
           std::uint32_t(to_unorm8(c.b)) << 16;
  }
  static glm::vec3 unpack_rgba8(std::uint32_t v) {
    return glm::vec3(float(v & 0xffu), float((v >> 8) & 0xffu), float((v >> 16) & 0xffu)) *
           (1.0f / 255.0f);
  }

  // Each bin entry's colour, shaded once per frame (8 bits per channel: the
  // particle's own colour exactly, a shaded one to within 1/510).
  void colour_bins() {
    colors_.resize(bins_.ids.size());
    parallel_for(colors_.size(), 1 << 15, frame_.threading, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        const std::uint32_t j = bins_.ids[k];
        colors_[k] = pack_rgba8(color_of(order_.empty() ? j : order_[j]));
      }
    });
  }

  glm::vec3 color_of(std::uint32_t id) const {
    const glm::u8vec3 c8 = points_.colors.empty() ? points_.color : points_.colors[id];
    const glm::vec3 c = glm::vec3(c8) * (1.0f / 255.0f);
    if (!shaded_) return c;
    glm::vec3 n =
        points_.normals.empty() ? unpack_normal(points_.packed_normals[id]) : points_.normals[id];
    n = normal_matrix_ * n;
    const float nl = glm::length(n);
    if (!(nl > 0.0f)) return c;  // no gradient there: unshaded
    n /= nl;
    const CameraFrame& cam = *frame_.camera;
    const glm::vec3 p = glm::vec3(frame_.model * glm::vec4(points_.positions[id], 1.0f));
    const glm::vec3 d = p - cam.eye;
    const float dl = glm::length(d);
    const glm::vec3 v =
        cam.projection == Projection::Perspective && dl > 0.0f ? d / dl : cam.forward;
    return shade(params_.shading, c, n, p, v, lights_.data(), lights_.size());
  }

  const PointObject& points_;
  ParticleBasedRenderer::Params params_;
  FrameContext frame_;
  std::vector<Light> lights_;
  glm::mat3 normal_matrix_{1.0f};
  bool shaded_ = false;
  int L_ = 1;
  CameraFrame sub_;
  std::vector<std::uint64_t> pass_ranges_;
  std::vector<std::uint32_t> order_;   // binning order -> particle, for one big set
  detail::RawBuffer<std::uint32_t> colors_;  // RGB8 per bin entry
  detail::TileBins bins_;
};

}  // namespace

std::unique_ptr<Drawable> ParticleBasedRenderer::prepare(const Object& object,
                                                         const FrameContext& frame) const {
  const auto* points = std::get_if<PointObject>(&object);
  if (!points)
    throw Error(ErrorKind::InvalidArgument, "ParticleBasedRenderer draws a PointObject, not a " +
                                                std::string(type_name(object)));
  if (params_.subpixel_level < 1 || params_.subpixel_level > 8)
    throw invalid_argument("ParticleBasedRenderer subpixel level must be in [1, 8]");
  if (!(params_.size_scale > 0.0f) || !std::isfinite(params_.size_scale))
    throw invalid_argument("ParticleBasedRenderer size scale must be finite and positive");
  if (points->point_count() > std::numeric_limits<std::uint32_t>::max())
    throw invalid_argument("ParticleBasedRenderer draws at most 2^32 - 1 particles per object");
  return std::make_unique<ParticleDrawable>(*points, params_, frame);
}

}  // namespace tsubu
