#include "tsubu/render/particle_based_renderer.hpp"

#include <algorithm>
#include <limits>

#include "render/particle_bins.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/object/packed_normal.hpp"
#include "tsubu/object/packed_point.hpp"

namespace tsubu {

namespace {

class ParticleDrawable final : public Drawable {
 public:
  ParticleDrawable(const PointObject& points, const ParticleBasedRenderer::Params& params,
                   const FrameContext& frame, std::shared_ptr<detail::ScratchPool> pool)
      : points_(points),
        params_(params),
        frame_(frame),
        lights_(frame.lights.begin(), frame.lights.end()),
        L_(params.subpixel_level),
        pool_(std::move(pool)),
        scratch_(pool_->acquire()) {
    const glm::mat4 m = frame.model;
    normal_matrix_ = glm::transpose(glm::inverse(glm::mat3(m)));
    const bool has_normals = !points.normals.empty() || !points.packed_normals.empty() ||
                             !points.packed_color_normals.empty();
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
    const std::uint32_t* order = order_;
    const TileGrid grid{sub_.width, sub_.height, std::max(frame.tile_size, 1) * L_};
    const float pixel_h = 2.0f * sub_.half_h / float(sub_.height);
    const bool perspective = sub_.projection == Projection::Perspective;
    bins_ = detail::bin_particles(*scratch_, grid, *ranges_, frame.threading,
                                  [&](std::uint64_t j, detail::SplatRecord& r) {
                                    const std::size_t i = order ? order[j] : j;
                                    r.id = std::uint32_t(i);
                                    const glm::vec3 p(m * glm::vec4(pos[i], 1.0f));
                                    const glm::vec3 s = detail::project_point(sub_, p);
                                    r.x = s.x;
                                    r.y = s.y;
                                    r.z = s.z;
                                    if (!(s.z > 0.0f)) return false;
                                    const float world = (sizes ? sizes[i] : size) * scale;
                                    // sub_.pixel_length_at(z), inline: pixel_h * z (perspective) or
                                    // pixel_h.
                                    const float len = perspective ? pixel_h * s.z : pixel_h;
                                    const float px = s.z > 0.0f ? world / len : 1.0f;
                                    // At least one (sub-)pixel; NaN (size 0 at z 0) becomes one
                                    // too.
                                    r.radius = 0.5f * (px > 1.0f ? std::min(px, 4096.0f) : 1.0f);
                                    return true;
                                  });
  }

  ~ParticleDrawable() override { pool_->release(std::move(scratch_)); }

  DrawableTraits traits() const override {
    DrawableTraits t;
    t.stochastic = ranges_->size() > 2;
    t.translucent = L_ > 1;
    t.shaded = shaded_;
    t.empty = bins_.total == 0;
    return t;
  }

  void render_tile(const TileContext& ctx, PassBuffer& out) const override {
    const std::size_t k = ctx.pass % (ranges_->size() - 1);
    // Splat the nearest particle id into the tile's (sub-)pixels, then shade
    // each covered one once.
    const Tile& t = ctx.tile;
    const Tile st{t.x0 * L_, t.y0 * L_, t.x1 * L_, t.y1 * L_, t.index};
    const int sw = st.width(), sh = st.height();
    constexpr float kFar = std::numeric_limits<float>::infinity();
    std::vector<float> depth(std::size_t(sw) * sh, kFar);
    std::vector<std::uint32_t> id(depth.size());
    splat(st, k, [&](int x, int y, std::uint32_t i, float z) {
      const std::size_t p = std::size_t(y - st.y0) * sw + (x - st.x0);
      if (z < depth[p]) {
        depth[p] = z;
        id[p] = i;
      }
    });
    if (L_ == 1) {
      for (int y = t.y0; y < t.y1; ++y)
        for (int x = t.x0; x < t.x1; ++x) {
          const std::size_t p = std::size_t(y - t.y0) * sw + (x - t.x0);
          if (depth[p] < kFar) out.write(x, y, glm::vec4(colour(id[p]), 1.0f), depth[p]);
        }
      return;
    }
    // Average each L x L block.
    const float inv = 1.0f / float(L_ * L_);
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) {
        glm::vec3 sum(0.0f);
        int covered = 0;
        float zmin = kFar;
        for (int sy = 0; sy < L_; ++sy)
          for (int sx = 0; sx < L_; ++sx) {
            const std::size_t p = std::size_t((y - t.y0) * L_ + sy) * sw + (x - t.x0) * L_ + sx;
            if (!(depth[p] < kFar)) continue;
            sum += colour(id[p]);
            ++covered;
            zmin = std::min(zmin, depth[p]);
          }
        if (covered > 0) out.write(x, y, glm::vec4(sum * inv, float(covered) * inv), zmin);
      }
  }

 private:
  // ranges_[k] .. [k+1]: the particles (in drawing order) of pass k.
  void assign_passes(std::size_t n) {
    const std::size_t sets = points_.set_count();
    if (sets > 1) {
      own_ranges_.assign(points_.set_offsets.begin(), points_.set_offsets.end());
      return;
    }
    const std::uint32_t passes = std::max<std::uint32_t>(frame_.pass_count, 1);
    if (passes == 1) {
      own_ranges_ = {0, n};
      return;
    }
    // One big set: a counting sort of the particles by their hashed pass,
    // kept in the scratch while the count, passes, seed and object stay.
    ranges_ = &scratch_->order_ranges;
    order_ = scratch_->order.data();
    const std::uint64_t key[4] = {n, passes, frame_.seed, frame_.object_id};
    if (std::equal(key, key + 4, scratch_->order_key)) return;
    const RandomStream rng(frame_.seed, 0, 0, frame_.object_id);
    std::vector<std::uint32_t> pass_of(n);
    std::vector<std::uint64_t>& r = scratch_->order_ranges;
    r.assign(std::size_t(passes) + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      pass_of[i] = std::uint32_t(rng.hash(i, 0x70617373u) % passes);
      ++r[pass_of[i] + 1];
    }
    for (std::uint32_t p = 0; p < passes; ++p) r[p + 1] += r[p];
    std::vector<std::uint64_t> cur(r.begin(), r.end() - 1);
    scratch_->order.resize(n);
    for (std::size_t i = 0; i < n; ++i) scratch_->order[cur[pass_of[i]]++] = std::uint32_t(i);
    order_ = scratch_->order.data();
    std::copy(key, key + 4, scratch_->order_key);
  }

  template <class Write>
  void splat(const Tile& tile, std::size_t pass, Write&& write) const {
    const TileGrid& g = bins_.grid;
    const std::size_t tiles = std::size_t(g.count());
    const int bx0 = tile.x0 / g.tile_size, bx1 = (tile.x1 - 1) / g.tile_size;
    const int by0 = tile.y0 / g.tile_size, by1 = (tile.y1 - 1) / g.tile_size;
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx) {
        const std::size_t b = pass * tiles + std::size_t(by * g.tiles_x() + bx);
        const detail::SplatRecord* first = bins_.records + bins_.offsets[b];
        const detail::SplatRecord* last = bins_.records + bins_.offsets[b + 1];
        for (const detail::SplatRecord* p = first; p != last; ++p)
          detail::for_each_record_pixel(*p, tile, [&](int x, int y) { write(x, y, p->id, p->z); });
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

  // A particle's colour as drawn: 8 bits per channel (the particle's own
  // colour exactly, a shaded one to within 1/510).
  glm::vec3 colour(std::uint32_t id) const { return unpack_rgba8(pack_rgba8(color_of(id))); }

  // A particle's colour, shaded.
  glm::vec3 color_of(std::size_t id) const {
    const bool word = !points_.packed_color_normals.empty();
    const glm::u8vec3 c8 = word                     ? unpack_color(points_.packed_color_normals[id])
                           : points_.colors.empty() ? points_.color
                                                    : points_.colors[id];
    const glm::vec3 c = glm::vec3(c8) * (1.0f / 255.0f);
    if (!shaded_) return c;
    glm::vec3 n = !points_.normals.empty() ? points_.normals[id]
                  : word                   ? unpack_normal_of(points_.packed_color_normals[id])
                                           : unpack_normal(points_.packed_normals[id]);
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
  std::shared_ptr<detail::ScratchPool> pool_;
  std::unique_ptr<detail::ParticleBinScratch> scratch_;
  std::vector<std::uint64_t> own_ranges_;
  const std::vector<std::uint64_t>* ranges_ = &own_ranges_;
  const std::uint32_t* order_ = nullptr;  // drawing order -> particle, for one big set
  detail::ParticleBins bins_;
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
  const long long sub_w = (long long)frame.camera->width * params_.subpixel_level,
                  sub_h = (long long)frame.camera->height * params_.subpixel_level;
  if (sub_w > 65536 || sub_h > 65536)
    throw invalid_argument(
        "ParticleBasedRenderer draws at most 65536 x 65536 (sub-)pixels: the image width or "
        "height times the subpixel level is larger");
  if (points->point_count() > std::numeric_limits<std::uint32_t>::max())
    throw invalid_argument("ParticleBasedRenderer draws at most 2^32 - 1 particles per object");
  return std::make_unique<ParticleDrawable>(*points, params_, frame, scratch_);
}

ParticleBasedRenderer::ParticleBasedRenderer() : ParticleBasedRenderer(Params{}) {}

ParticleBasedRenderer::ParticleBasedRenderer(Params p)
    : params_(p), scratch_(std::make_shared<detail::ScratchPool>()) {}

}  // namespace tsubu
