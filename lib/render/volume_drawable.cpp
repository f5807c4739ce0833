#include "render/volume_drawable.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <variant>
#include <vector>

#include "render/ray_segments.hpp"
#include "render/volume_ray_integrator.hpp"
#include "render/volume_simd.hpp"
#include "render/volume_simd_march.hpp"

namespace tsubu::detail {

namespace {

bool shaded_pairs_enabled() {
  static const bool on = [] {
    const char* e = std::getenv("TSUBU_SHADED_PAIRS");
    return !(e && e[0] == '0');
  }();
  return on;
}

// Frame state that does not depend on the value type.
struct VolumeFrame {
  VolumeRenderParams params;
  VolumeMode mode = VolumeMode::Exact;
  FrameContext frame;
  std::vector<Light> lights;
  VolumeClassifier cls;
  MacroCellCache::Result cells;
  std::shared_ptr<const NodeGradients> gradients;  // shaded, VolumeGradient::NodeDifferences
  std::shared_ptr<const MarchValues> values;       // VolumeLayout::Padded (else the object's)
  std::shared_ptr<const MarchBricks> bricks;       // VolumeLayout::Bricked (the SIMD march's)
  // Bricked applies: the bricks are made by begin_passes (the tiles' march
  // reads them; an exact composite, which traces the object's array, never
  // pays for them). Holds the volume (shallow: its values are shared).
  std::optional<StructuredVolumeObject> brick_source;
  glm::mat4 inv_model{1.0f};
  Bounds box;  // object space, single-node axes one voxel thick
  bool shaded = false;
  bool simd = false;  // volume_simd_enabled() when prepared
};

template <class T, class Map>
class VolumeDrawable final : public Drawable, public RayTraversable {
 public:
  VolumeDrawable(VolumeFrame f, const T* values, glm::ivec3 dims, Map map, float ds,
                 MacroCellCache& cache)
      : f_(std::move(f)) {
    if (f_.values) {
      const NodeStrides st = f_.values->strides();
      view_.grid = GridSampler<T>(f_.values->template data<T>(), dims, st.y, st.z);
    } else {
      view_.grid = GridSampler<T>(values, dims);
    }
    view_.map = map;
    view_.cls = &f_.cls;
    if (f_.cells.cells) {
      view_.cells = f_.cells.cells.get();
      view_.empty = f_.cells.empty->data();
    }
    view_.ds = ds;
    view_.shading = &f_.params.shading;
    view_.lights = f_.lights.data();
    view_.light_count = f_.lights.size();
    view_.model = f_.frame.model;
    view_.normal_matrix = glm::transpose(glm::inverse(glm::mat3(f_.frame.model)));
    view_.node_gradients = f_.gradients.get();
    owner_ = cache.weak_from_this();
    // The SIMD march: exact, uniform grids, node indices in int32.
    simd_ = f_.simd && f_.mode == VolumeMode::Exact && std::is_same_v<Map, UniformMap> &&
            std::int64_t(view_.grid.stride_z) * dims.z < (std::int64_t(1) << 31) - 1;
  }

  // Called only when the passes are drawn one by one (not when the compositor
  // traces this volume exactly). Memory bound for sharing the march: images
  // up to 4096², and at most 2^25 stored fragments (512 MB); beyond, every
  // pass marches.
  void begin_passes(std::uint32_t passes, const Threading& threading) override {
    const std::size_t pixels =
        std::size_t(f_.frame.camera->width) * std::size_t(f_.frame.camera->height);
    auto cache = owner_.lock();
    if (cache && f_.brick_source && !f_.bricks) {
      f_.bricks = cache->march_bricks(*f_.brick_source, threading);
      view_.bricks = f_.bricks->data();
      view_.brick_count = f_.bricks->bricks();
    }
    if (cache && !store_.data && f_.mode == VolumeMode::Stochastic && f_.params.share_march &&
        passes > 1 && !f_.cls.all_transparent() && pixels <= 4096u * 4096u &&
        pixels * passes <= (std::size_t(1) << 25))
      share_march(passes, threading, *cache);
  }

  DrawableTraits traits() const override {
    DrawableTraits t;
    t.stochastic = f_.mode == VolumeMode::Stochastic;
    t.translucent = f_.mode == VolumeMode::Exact;
    t.shaded = f_.shaded;
    t.empty = f_.cls.all_transparent();
    t.skips_empty_space = view_.empty != nullptr;
    t.macro_cell_voxels = view_.empty ? f_.cells.cells->size : 0;
    t.layout_copy_bytes = f_.bricks ? f_.bricks->bytes() : f_.values ? f_.values->bytes() : 0;
    t.layout_bricked = f_.bricks != nullptr;
    return t;
  }

  const RayTraversable* ray_traversable() const override { return this; }
  // Fused compositing (docs/fused.md): the samples as layers.
  void trace(int x, int y, float t0, float t1, float stop_alpha, RayContent& out) const override {
    RayState r;
    if (!start_ray(*f_.frame.camera, glm::mat3(f_.inv_model), x, y, r)) return;
    if (f_.shaded)
      trace_volume_layers<true>(view_, r.ray, r.scale, t0, t1, stop_alpha, out.layers);
    else
      trace_volume_layers<false>(view_, r.ray, r.scale, t0, t1, stop_alpha, out.layers);
  }

  void render_tile(const TileContext& ctx, PassBuffer& out) const override {
    // A pass past the shared ones (a caller running more) marches.
    if (store_.data && ctx.pass < shared_passes_) {
      write_shared(ctx, out);
      return;
    }
    const auto write = [&](int x, int y, std::uint32_t, const glm::vec4& rgba, float z) {
      out.write(x, y, rgba, z);
    };
    if constexpr (std::is_same_v<Map, UniformMap>) {
      if (simd_) {
        if (f_.shaded)
          march_tile_simd<true>(ctx.tile, write);
        else
          march_tile_simd<false>(ctx.tile, write);
        return;
      }
    }
    if (f_.shaded)
      march_tile<true>(ctx.tile, ctx.pass, 1, write);
    else
      march_tile<false>(ctx.tile, ctx.pass, 1, write);
  }

  // Stochastic with several passes: one march per pixel answers every pass
  // (see acceptance_threshold), done here for the whole image and stored per
  // (pass, pixel); each pass then only writes its fragments.
  void share_march(std::uint32_t passes, const Threading& threading, MacroCellCache& cache) {
    const CameraFrame& cam = *f_.frame.camera;
    pixels_ = std::size_t(cam.width) * std::size_t(cam.height);
    store_ = cache.take_store(pixels_ * passes);
    shared_passes_ = passes;
    glm::vec4* shared = store_.data.get();
    const TileGrid grid{cam.width, cam.height, std::max(f_.frame.tile_size, kPacket)};
    parallel_for_tiles(grid, threading, [&](const Tile& t) {
      // Every entry of the tile first says "no fragment"; hits overwrite it.
      for (std::uint32_t p = 0; p < passes; ++p)
        for (int y = t.y0; y < t.y1; ++y)
          for (int x = t.x0; x < t.x1; ++x)
            shared[p * pixels_ + std::size_t(y) * cam.width + x].w = kNoFragment;
      const auto store = [&](int x, int y, std::uint32_t pass, const glm::vec4& rgba, float z) {
        shared[pass * pixels_ + std::size_t(y) * cam.width + x] = glm::vec4(glm::vec3(rgba), z);
      };
      if (f_.shaded)
        march_tile<true>(t, 0, passes, store);
      else
        march_tile<false>(t, 0, passes, store);
    });
  }

  ~VolumeDrawable() override {
    if (auto c = owner_.lock(); c && store_.data) c->give_back(std::move(store_));
  }

 private:
  static constexpr float kNoFragment = std::numeric_limits<float>::infinity();

  void write_shared(const TileContext& ctx, PassBuffer& out) const {
    const int w = f_.frame.camera->width;
    // Per entry: colour in xyz, depth in w (kNoFragment: no sample accepted).
    const glm::vec4* f = store_.data.get() + std::size_t(ctx.pass) * pixels_;
    for (int y = ctx.tile.y0; y < ctx.tile.y1; ++y)
      for (int x = ctx.tile.x0; x < ctx.tile.x1; ++x) {
        const glm::vec4& s = f[std::size_t(y) * w + x];
        if (s.w != kNoFragment) out.write(x, y, glm::vec4(glm::vec3(s), 1.0f), s.w);
      }
  }

  // Rays run in packets of kPacket x kPacket neighbouring pixels, advanced
  // one sample each in turn: neighbours read the same voxels at about the
  // same time, so the cache lines they share are loaded once (a ray alone
  // touches ~100 KB of a 256³ float volume, and a row-major order would bring
  // its neighbour below back only a tile row later, out of L2). Each ray's
  // result is the same as marching it alone.
  static constexpr int kPacket = 4;
  static constexpr int kRays = kPacket * kPacket;

  struct RayState {
    RayMarch<T, Map> march;
    VolumeRay ray;
    Ray world;
    float scale = 1.0f;  // object distance per world distance
    Composite sum;
    TransmittanceCrossing crossing;
    int x = 0, y = 0;
  };

  // Marches the tile's rays; emit(x, y, pass, rgba, depth) gets the exact
  // composite (pass unused) or, stochastic, the fragment of each of the
  // passes [first_pass, first_pass + passes) that accepts a sample.
  template <bool Shaded, class Emit>
  void march_tile(const Tile& tile, std::uint32_t first_pass, std::uint32_t passes,
                  Emit&& emit) const {
    const CameraFrame& cam = *f_.frame.camera;
    const glm::mat3 inv_lin(f_.inv_model);
    const bool exact = f_.mode == VolumeMode::Exact;
    const int np = int(passes);
    RayState st[kRays];
    int live[kRays];
    // Per ray its passes' thresholds in decreasing order, and the passes.
    std::vector<float> thr;
    std::vector<std::uint32_t> ids;
    std::vector<std::pair<float, std::uint32_t>> order;
    if (!exact) {
      thr.resize(std::size_t(kRays) * passes);
      ids.resize(std::size_t(kRays) * passes);
      order.resize(passes);
    }
    for (int by = tile.y0; by < tile.y1; by += kPacket) {
      for (int bx = tile.x0; bx < tile.x1; bx += kPacket) {
        int n = 0;
        int slot = 0;
        for (int y = by; y < std::min(by + kPacket, tile.y1); ++y)
          for (int x = bx; x < std::min(bx + kPacket, tile.x1); ++x) {
            RayState& r = st[slot];
            if (!start_ray(cam, inv_lin, x, y, r)) continue;
            if (!exact) {
              const std::uint32_t pixel =
                  std::uint32_t(y) * std::uint32_t(cam.width) + std::uint32_t(x);
              for (std::uint32_t p = 0; p < passes; ++p)
                order[p] = {acceptance_threshold(RandomStream(f_.frame.seed, first_pass + p, pixel,
                                                              f_.frame.object_id)),
                            first_pass + p};
              // Decreasing thresholds; ties in pass order (they cross together).
              std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
                return a.first > b.first || (a.first == b.first && a.second < b.second);
              });
              for (int p = 0; p < np; ++p) {
                thr[std::size_t(slot) * passes + p] = order[p].first;
                ids[std::size_t(slot) * passes + p] = order[p].second;
              }
            }
            live[n++] = slot++;
          }
        // Step every live ray once per round; drop rays as they finish.
        VolumeSample smp;
        while (n > 0) {
          for (int i = 0; i < n;) {
            const int k = live[i];
            RayState& r = st[k];
            const auto step = r.march.step(view_, smp);
            bool done = step == RayMarch<T, Map>::End;
            if (step == RayMarch<T, Map>::Hit) {
              if (exact) {
                if (r.sum.first_s < 0.0f) r.sum.first_s = smp.s;
                const glm::vec3 c = sample_color<Shaded>(view_, r.ray, smp);
                const float w = (1.0f - r.sum.rgba.a) * smp.alpha;
                r.sum.rgba += glm::vec4(w * c, w);
                done = r.sum.rgba.a >= f_.params.termination_alpha;
              } else {
                const float* t = thr.data() + std::size_t(k) * passes;
                const int c0 = r.crossing.crossed;
                if (r.crossing.add(smp.alpha, t, np) > 0) {
                  const glm::vec4 c(sample_color<Shaded>(view_, r.ray, smp), 1.0f);
                  const float z = cam.depth_along(r.world, smp.s / r.scale);
                  for (int p = c0; p < r.crossing.crossed; ++p)
                    emit(r.x, r.y, ids[std::size_t(k) * passes + p], c, z);
                  done = r.crossing.crossed == np;
                }
              }
            }
            if (done) {
              if (exact && r.sum.rgba.a > 0.0f)
                emit(r.x, r.y, 0u, r.sum.rgba, cam.depth_along(r.world, r.sum.first_s / r.scale));
              live[i] = live[--n];
              continue;
            }
            ++i;
          }
        }
      }
    }
  }

  // The exact march in SIMD lanes (volume_simd_march.hpp): the tile's rays in
  // the same 4x4 packet order as march_tile, each lane taking the next ray
  // when its own ends (unshaded: two samples of each ray per round). The
  // same bytes as march_tile.
  template <bool Shaded, class Emit>
  void march_tile_simd(const Tile& tile, Emit&& emit) const {
    const CameraFrame& cam = *f_.frame.camera;
    const glm::mat3 inv_lin(f_.inv_model);
    int bx = tile.x0, by = tile.y0, j = 0;  // packet corner, ray within the packet
    // The next 8 pixels of the tile in packet order are set up at once in
    // lanes (simd_start_rays); `pending` has the lanes not yet handed out,
    // `scalar` those the scalar start_ray takes.
    alignas(32) std::int32_t px[8] = {}, py[8] = {};
    SimdRayStarts starts;
    int pending = 0, scalar = 0;
    const float pf_ahead = float(volume_simd_prefetch_steps()) * view_.ds;
    const auto next = [&](RayState& r, SimdLanes& lanes, int lane) -> int {
      for (;;) {
        while (pending != 0) {
          const int l = __builtin_ctz(unsigned(pending));
          pending &= pending - 1;
          if (!(scalar >> l & 1)) {
            start_from_lanes(starts, l, px[l], py[l], r);
            simd_fill_lane<Shaded>(lanes, lane, starts, l);
            return kLaneFilled;
          }
          if (start_ray(cam, inv_lin, px[l], py[l], r)) return kStateStarted;
        }
        if (by >= tile.y1) return kNoRay;
        int want = 0;
        if (j % 8 == 0 && bx + kPacket <= tile.x1 && by + kPacket <= tile.y1) {
          // Half of a packet inside the tile: its 8 pixels in order.
          static_assert(kRays % 8 == 0 && 8 % kPacket == 0);
          const int y0 = by + j / kPacket;  // j is 0 or 8: whole rows
          for (int c = 0; c < 8; ++c) px[c] = bx + c % kPacket, py[c] = y0 + c / kPacket;
          want = 0xff;
          j += 8;
        }
        for (int c = 0; want != 0xff && c < 8 && by < tile.y1;) {
          const int x = bx + j % kPacket, y = by + j / kPacket;
          if (++j == kRays) {
            j = 0;
            bx += kPacket;
            if (bx >= tile.x1) bx = tile.x0, by += kPacket;
          }
          if (x < tile.x1 && y < tile.y1) {
            px[c] = x, py[c] = y;
            want |= 1 << c++;
          }
        }
        if (j == kRays) {
          j = 0;
          bx += kPacket;
          if (bx >= tile.x1) bx = tile.x0, by += kPacket;
        }
        simd_start_rays(cam, f_.inv_model, f_.box, view_.map, view_.ds, px, py, want, starts,
                        pending, scalar);
        simd_lane_counts(starts, pf_ahead, view_.grid.ox, view_.grid.oy, view_.grid.oz, pending,
                         scalar);
        pending |= scalar;
      }
    };
    const auto finish = [&](const RayState& r, const Composite& c) {
      if (c.rgba.a > 0.0f)
        emit(r.x, r.y, 0u, c.rgba, cam.depth_along(r.world, c.first_s / r.scale));
    };
    RayState st[16];
    const float term = f_.params.termination_alpha;
    const int ahead = volume_simd_prefetch_steps();
    if constexpr (Shaded) {
      // Two samples a round where the hits' node gradients come from float
      // values (march_exact_simd_pairs); else one (the gradient cache's reads
      // are prefetched there).
      if (view_.node_gradients && simd_values_give_node_gradients(view_.grid) &&
          shaded_pairs_enabled())
        march_exact_simd_pairs<true>(view_, term, ahead, st, next, finish);
      else
        march_exact_simd(view_, term, ahead, st, next, finish);
    } else {
      march_exact_simd_pairs<false>(view_, term, ahead, st, next, finish);
    }
  }

  // The ray through pixel (x, y) in object space, clipped to the box; false
  // when it misses.
  bool start_ray(const CameraFrame& cam, const glm::mat3& inv_lin, int x, int y,
                 RayState& r) const {
    if (!start_volume_ray(cam, f_.inv_model, inv_lin, f_.box, x, y, r.world, r.ray, r.scale))
      return false;
    r.march.begin(view_, r.ray);
    r.sum = Composite{};
    r.crossing = TransmittanceCrossing{};
    r.x = x;
    r.y = y;
    return true;
  }

  // What finish needs of lane l of simd_start_rays (a ray simd_fill_lane
  // puts in the march's lanes; its RayMarch and VolumeRay are not set, nor
  // the world ray's t range: depth_along reads only origin and direction).
  static void start_from_lanes(const SimdRayStarts& s, int l, int x, int y, RayState& r) {
    r.world.origin = glm::vec3(s.wox[l], s.woy[l], s.woz[l]);
    r.world.direction = glm::vec3(s.wdx[l], s.wdy[l], s.wdz[l]);
    r.scale = s.scale[l];
    r.x = x;
    r.y = y;
  }

  VolumeFrame f_;
  VolumeView<T, Map> view_;
  MacroCellCache::Store store_;  // [pass][pixel], when passes share a march
  std::uint32_t shared_passes_ = 0;
  std::weak_ptr<MacroCellCache> owner_;  // takes the store back for the next frame
  std::size_t pixels_ = 0;
  bool simd_ = false;
};

void check_params(const VolumeRenderParams& p, const std::string& name) {
  if (!(p.step_voxels >= 1e-3f && p.step_voxels <= 1e4f))
    throw invalid_argument(name + ": step_voxels must be in [1e-3, 1e4], got " +
                           std::to_string(p.step_voxels));
  if (!(p.termination_alpha > 0.0f && p.termination_alpha <= 1.0f))
    throw invalid_argument(name + ": termination_alpha must be in (0, 1]");
  if (p.gradient != VolumeGradient::Auto && p.gradient != VolumeGradient::SampleDifferences &&
      p.gradient != VolumeGradient::NodeDifferences)
    throw invalid_argument(name + ": unknown VolumeGradient " + std::to_string(int(p.gradient)));
  if (p.layout != VolumeLayout::Auto && p.layout != VolumeLayout::AsGiven &&
      p.layout != VolumeLayout::Padded && p.layout != VolumeLayout::Bricked)
    throw invalid_argument(name + ": unknown VolumeLayout " + std::to_string(int(p.layout)));
  if (auto e = p.transfer_function.validate()) throw *e;
}

// Auto: node gradients while their cache (16 bytes per node) stays within
// 1 GiB.
bool node_gradients_for(VolumeGradient g, const StructuredVolumeObject& v) {
  if (g == VolumeGradient::Auto) return v.node_count() <= (std::size_t(1) << 26);
  return g == VolumeGradient::NodeDifferences;
}

}  // namespace

std::unique_ptr<Drawable> make_volume_drawable(const Object& object,
                                               const VolumeRenderParams& params, VolumeMode mode,
                                               const FrameContext& frame, MacroCellCache& cache,
                                               const std::string& name) {
  const auto* vol = std::get_if<StructuredVolumeObject>(&object);
  if (!vol)
    throw invalid_argument(name + " draws a StructuredVolumeObject, not a " +
                           std::string(type_name(object)));
  if (vol->grid == GridType::Curvilinear)
    throw Error(ErrorKind::Unsupported,
                name +
                    ": curvilinear grids are drawn through the unstructured path (hexahedra), "
                    "not by this renderer");
  if (vol->veclen != 1)
    throw Error(ErrorKind::Unsupported, name + ": draws scalar volumes (veclen 1) only");
  if (auto e = vol->validate()) throw *e;
  check_params(params, name);

  VolumeFrame f;
  f.params = params;
  f.mode = mode;
  f.frame = frame;
  f.lights.assign(frame.lights.begin(), frame.lights.end());
  f.shaded = params.shading.enabled() && !f.lights.empty();
  f.simd = volume_simd_enabled();
  f.inv_model = glm::inverse(frame.model);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(f.inv_model[c][r]))
        throw invalid_argument(name + ": the node's transform is not invertible");

  const TransferFunction& tf = params.transfer_function;
  const ValueRange range =
      tf.has_range() ? ValueRange{tf.min_value(), tf.max_value()} : cache.range(*vol);
  f.cls = VolumeClassifier(tf, range.min, range.max, params.step_voxels);

  const glm::ivec3 dims(vol->dims);
  // One voxel: the smallest node spacing in object space (Δt₀, the unit the
  // transfer function's opacity refers to).
  float voxel = 0.0f;
  if (vol->grid == GridType::Uniform) {
    voxel = std::min({vol->spacing.x, vol->spacing.y, vol->spacing.z});
    const Bounds ib = index_box(dims);
    f.box.min = vol->origin + vol->spacing * ib.min;
    f.box.max = vol->origin + vol->spacing * ib.max;
  } else {
    voxel = std::numeric_limits<float>::infinity();
    for (int a = 0; a < 3; ++a)
      if (dims[a] > 1)
        voxel =
            std::min(voxel, (vol->coords[a][dims[a] - 1] - vol->coords[a][0]) / float(dims[a] - 1));
    if (!std::isfinite(voxel)) voxel = 1.0f;  // every axis a single node
    for (int a = 0; a < 3; ++a) {
      const float c0 = vol->coords[a][0], c1 = vol->coords[a][dims[a] - 1];
      f.box.min[a] = dims[a] > 1 ? c0 : c0 - 0.5f * voxel;
      f.box.max[a] = dims[a] > 1 ? c1 : c0 + 0.5f * voxel;
    }
  }
  if (!(voxel > 0.0f) || !std::isfinite(voxel))
    throw invalid_argument(name + ": the grid's voxel size must be finite and positive");
  const float ds = params.step_voxels * voxel;

  if (params.empty_space_skipping)
    f.cells = cache.get(*vol, params.macro_cell_voxels, f.cls, frame.threading);
  if (f.shaded && !f.cls.all_transparent() && node_gradients_for(params.gradient, *vol))
    f.gradients = cache.node_gradients(*vol, frame.threading);
  // Bricked: only the exact, unshaded SIMD march of a uniform grid reads the
  // bricks (the shaded gradients' stencil and the scalar marches read
  // strided values), so anything else takes the Padded rule below. The bricks
  // are made in begin_passes, when the compositor draws the volume's tiles;
  // until then (and in an exact composite) the grid is the object's array.
  constexpr std::size_t kCopyLimit = std::size_t(512) << 20;
  const bool bricked =
      (params.layout == VolumeLayout::Bricked || params.layout == VolumeLayout::Auto) &&
      !f.cls.all_transparent() && f.simd && mode == VolumeMode::Exact && !f.shaded &&
      vol->grid == GridType::Uniform && MarchBricks::applies(*vol) &&
      (params.layout == VolumeLayout::Bricked ||
       MarchBricks::bytes_for(glm::ivec3(vol->dims)) <= kCopyLimit);
  if (bricked) {
    f.brick_source = *vol;
  } else if (params.layout != VolumeLayout::AsGiven && !f.cls.all_transparent()) {
    const std::size_t element = size_of(vol->values.type());
    const NodeStrides padded = padded_strides(dims, element);
    const std::size_t bytes = std::size_t(padded.z) * std::size_t(dims.z) * element;
    if (padded != dense_strides(dims) &&
        (params.layout != VolumeLayout::Auto || bytes <= kCopyLimit))
      f.values = cache.march_values(*vol, padded, frame.threading);
  }

  return std::visit(
      [&](const auto& arr) -> std::unique_ptr<Drawable> {
        using T = typename std::decay_t<decltype(arr)>::value_type;
        if (vol->grid == GridType::Uniform) {
          UniformMap m;
          m.origin = vol->origin;
          m.inv_spacing = 1.0f / vol->spacing;
          m.dims = dims;
          return std::make_unique<VolumeDrawable<T, UniformMap>>(std::move(f), arr.data(), dims, m,
                                                                 ds, cache);
        }
        RectilinearMap m;
        for (int a = 0; a < 3; ++a) m.coords[a] = vol->coords[a].data();
        m.dims = dims;
        m.half_voxel = 0.5f * voxel;
        return std::make_unique<VolumeDrawable<T, RectilinearMap>>(std::move(f), arr.data(), dims,
                                                                   m, ds, cache);
      },
      vol->values.variant());
}

}  // namespace tsubu::detail
