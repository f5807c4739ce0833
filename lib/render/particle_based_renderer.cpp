#include "tsubu/render/particle_based_renderer.hpp"

#include <algorithm>
#include <bit>
#include <limits>

#include <tbb/task_arena.h>

#include "render/particle_splat.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/object/packed_normal.hpp"
#include "tsubu/object/packed_point.hpp"

namespace tsubu {

namespace {

class ParticleDrawable final : public Drawable {
 public:
  ParticleDrawable(const PointObject& points, const ParticleBasedRenderer::Params& params,
                   const FrameContext& frame, std::shared_ptr<detail::SplatScratchPool> pool)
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
    detail::SplatFrame& f = splat_;
    f.cam = *frame.camera;
    f.cam.width *= L_;
    f.cam.height *= L_;
    f.model = m;
    f.scale = std::cbrt(std::abs(glm::determinant(glm::mat3(m)))) * params.size_scale;
    // sub.pixel_length_at(z) is pixel_h * z (perspective) or pixel_h.
    f.pixel_h = 2.0f * f.cam.half_h / float(f.cam.height);
    f.positions = points.positions.data();
    f.sizes = points.sizes.empty() ? nullptr : points.sizes.data();
    f.size = points.size;
    assign_passes(points.point_count());
    f.order = order_;
  }

  ~ParticleDrawable() override { pool_->release(std::move(scratch_)); }

  DrawableTraits traits() const override {
    DrawableTraits t;
    t.stochastic = ranges_->size() > 2;
    t.translucent = L_ > 1;
    t.shaded = shaded_;
    t.empty = ranges_->back() == 0;
    return t;
  }

  // Splats pass `pass`'s particles into the threads' key buffers (the work
  // every tile of the pass shares; particle_splat.hpp).
  void begin_pass(std::uint32_t pass, const Threading& threading) override {
    const std::size_t k = pass % (ranges_->size() - 1);
    pass_ = k;
    detail::SplatScratch& s = *scratch_;
    const std::size_t threads = std::size_t(std::max(thread_count(threading), 1));
    if (s.keys.size() < threads) s.keys.resize(threads);
    for (auto& b : s.keys)
      if (!b) b = std::make_unique<detail::ScratchBuffer<std::uint64_t>>();
    s.touched.assign(s.keys.size(), 0);
    const std::size_t slots = grid().size();
    const std::uint64_t j0 = (*ranges_)[k], j1 = (*ranges_)[k + 1];
    constexpr std::uint64_t kGrain = 1 << 16;
    parallel_for(j1 - j0, kGrain, threading, [&](std::size_t b, std::size_t e) {
      // The thread's slot in the loop's arena: one buffer per slot, each
      // written by one thread at a time.
      const int slot = tbb::this_task_arena::current_thread_index();
      if (slot < 0 || std::size_t(slot) >= s.keys.size())
        throw Error(ErrorKind::Unsupported,
                    "ParticleBasedRenderer: a thread outside the pass's task arena");
      std::uint64_t* keys = s.keys[std::size_t(slot)]->reserve(slots);
      if (!s.touched[std::size_t(slot)]) {
        std::fill(keys, keys + slots, detail::kNoParticle);
        s.touched[std::size_t(slot)] = 1;
      }
      detail::splat_range(splat_, j0 + b, j0 + e, keys, isa_);
    });
    used_.clear();
    for (std::size_t i = 0; i < s.keys.size(); ++i)
      if (s.touched[i]) used_.push_back(s.keys[i]->data());
  }

  void render_tile(const TileContext& ctx, PassBuffer& out) const override {
    const std::size_t k = ctx.pass % (ranges_->size() - 1);
    if (k != pass_) {
      // An empty pass draws nothing; any other must have been splatted.
      if ((*ranges_)[k + 1] > (*ranges_)[k])
        throw Error(ErrorKind::Unsupported,
                    "ParticleBasedRenderer: render_tile of a pass that begin_pass did not splat");
      return;
    }
    if (used_.empty()) return;
    // The nearest particle of each (sub-)pixel over the threads' buffers,
    // shaded once.
    const Tile& t = ctx.tile;
    const detail::KeyGrid g = grid();
    const std::size_t nbuf = used_.size();
    auto nearest = [&](std::size_t p) {
      std::uint64_t key = used_[0][p];
      for (std::size_t b = 1; b < nbuf; ++b) key = std::min(key, used_[b][p]);
      return key;
    };
    auto depth_of = [](std::uint64_t key) {
      return std::bit_cast<float>(std::uint32_t(key >> 32));
    };
    if (L_ == 1) {
      for (int y = t.y0; y < t.y1; ++y)
        for (int x = t.x0; x < t.x1; ++x) {
          const std::uint64_t key = nearest(g.at(x, y));
          if (key != detail::kNoParticle)
            out.write(x, y, glm::vec4(colour(std::uint32_t(key)), 1.0f), depth_of(key));
        }
      return;
    }
    // Average each L x L block.
    constexpr float kFar = std::numeric_limits<float>::infinity();
    const float inv = 1.0f / float(L_ * L_);
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) {
        glm::vec3 sum(0.0f);
        int covered = 0;
        float zmin = kFar;
        for (int sy = 0; sy < L_; ++sy)
          for (int sx = 0; sx < L_; ++sx) {
            const std::uint64_t key = nearest(g.at(x * L_ + sx, y * L_ + sy));
            if (key == detail::kNoParticle) continue;
            sum += colour(std::uint32_t(key));
            ++covered;
            zmin = std::min(zmin, depth_of(key));
          }
        if (covered > 0) out.write(x, y, glm::vec4(sum * inv, float(covered) * inv), zmin);
      }
  }

 private:
  detail::KeyGrid grid() const { return {splat_.cam.width, splat_.cam.height}; }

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

  static std::uint32_t pack_rgba8(const glm::vec3& c) {
    return std::uint32_t(to_unorm8(c.r)) | std::uint32_t(to_unorm8(c.g)) << 8 |
           std::uint32_t(to_unorm8(c.b)) << 16;
  }
  static glm::vec3 unpack_rgba8(std::uint32_t v) {
    return glm::vec3(float(v & 0xffu), float((v >> 8) & 0xffu), float((v >> 16) & 0xffu)) *
           (1.0f / 255.0f);
  }

  // A particle's colour as drawn: 8 bits per channel (the particle's own
  // colour exactly, a shaded one to within 1/510). Unshaded, color_of is an
  // 8-bit colour already and the round trip gives it back bit for bit
  // (to_unorm8(c / 255) == c for every c:
  // ParticleBasedRenderer.EightBitColoursSurviveTheRoundTrip), so it is skipped.
  glm::vec3 colour(std::uint32_t id) const {
    return shaded_ ? unpack_rgba8(pack_rgba8(color_of(id))) : color_of(id);
  }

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
  detail::SplatFrame splat_;
  detail::SplatIsa isa_ = detail::best_splat_isa();
  std::shared_ptr<detail::SplatScratchPool> pool_;
  std::unique_ptr<detail::SplatScratch> scratch_;
  std::vector<std::uint64_t> own_ranges_;
  const std::vector<std::uint64_t>* ranges_ = &own_ranges_;
  const std::uint32_t* order_ = nullptr;    // drawing order -> particle, for one big set
  std::size_t pass_ = ~std::size_t(0);      // the pass splatted by begin_pass
  std::vector<const std::uint64_t*> used_;  // its threads' key buffers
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
  // Each thread splats into a whole-image buffer of 8 bytes per sub-pixel.
  if (sub_w > 65536 || sub_h > 65536 || sub_w * sub_h > (1ll << 26))
    throw invalid_argument(
        "ParticleBasedRenderer draws at most 65536 (sub-)pixels wide and high and 2^26 in all "
        "(8192 x 8192): the image size times the subpixel level is larger");
  if (points->point_count() > std::numeric_limits<std::uint32_t>::max())
    throw invalid_argument("ParticleBasedRenderer draws at most 2^32 - 1 particles per object");
  return std::make_unique<ParticleDrawable>(*points, params_, frame, scratch_);
}

ParticleBasedRenderer::ParticleBasedRenderer() : ParticleBasedRenderer(Params{}) {}

ParticleBasedRenderer::ParticleBasedRenderer(Params p)
    : params_(p), scratch_(std::make_shared<detail::SplatScratchPool>()) {}

}  // namespace tsubu
