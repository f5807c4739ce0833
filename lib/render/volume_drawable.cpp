#include "render/volume_drawable.hpp"

#include <cmath>
#include <variant>
#include <vector>

#include "render/volume_ray_integrator.hpp"

namespace tsubu::detail {

namespace {

// Frame state that does not depend on the value type.
struct VolumeFrame {
  VolumeRenderParams params;
  VolumeMode mode = VolumeMode::Exact;
  FrameContext frame;
  std::vector<Light> lights;
  VolumeClassifier cls;
  MacroCellCache::Result cells;
  glm::mat4 inv_model{1.0f};
  Bounds box;  // object space, single-node axes one voxel thick
  bool shaded = false;
};

template <class T, class Map>
class VolumeDrawable final : public Drawable {
 public:
  VolumeDrawable(VolumeFrame f, const T* values, glm::ivec3 dims, Map map, float ds)
      : f_(std::move(f)) {
    view_.grid = GridSampler<T>(values, dims);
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
  }

  DrawableTraits traits() const override {
    DrawableTraits t;
    t.stochastic = f_.mode == VolumeMode::Stochastic;
    t.translucent = f_.mode == VolumeMode::Exact;
    t.shaded = f_.shaded;
    t.empty = f_.cls.all_transparent();
    return t;
  }

  void render_tile(const TileContext& ctx, PassBuffer& out) const override {
    if (f_.shaded)
      render<true>(ctx, out);
    else
      render<false>(ctx, out);
  }

 private:
  template <bool Shaded>
  void render(const TileContext& ctx, PassBuffer& out) const {
    const CameraFrame& cam = *f_.frame.camera;
    const glm::mat3 inv_lin(f_.inv_model);
    for (int y = ctx.tile.y0; y < ctx.tile.y1; ++y) {
      for (int x = ctx.tile.x0; x < ctx.tile.x1; ++x) {
        const Ray wr = cam.ray(float(x) + 0.5f, float(y) + 0.5f);
        VolumeRay vr;
        vr.origin = glm::vec3(f_.inv_model * glm::vec4(wr.origin, 1.0f));
        glm::vec3 d = inv_lin * wr.direction;
        // Object distance per world distance along this ray.
        const float scale = glm::length(d);
        if (!(scale > 0.0f) || !std::isfinite(scale)) continue;
        vr.direction = d / scale;
        vr.view_dir = wr.direction;
        Ray orr;
        orr.origin = vr.origin;
        orr.direction = vr.direction;
        if (!clip_ray_to_box(orr, f_.box, vr.s0, vr.s1)) continue;
        // View-axis depth of an object distance s: world t = s / scale.
        const auto depth = [&](float s) { return cam.depth_along(wr, s / scale); };
        if (f_.mode == VolumeMode::Exact) {
          const Composite c = integrate_exact<Shaded>(view_, vr, f_.params.termination_alpha);
          if (c.rgba.a > 0.0f) out.write(x, y, c.rgba, depth(c.first_s));
        } else {
          const RandomStream rng(f_.frame.seed, ctx.pass,
                                 std::uint32_t(y) * std::uint32_t(cam.width) + std::uint32_t(x),
                                 f_.frame.object_id);
          const Fragment fr = first_accepted<Shaded>(view_, vr, rng);
          if (fr.hit) out.write(x, y, glm::vec4(fr.color, 1.0f), depth(fr.s));
        }
      }
    }
  }

  VolumeFrame f_;
  VolumeView<T, Map> view_;
};

void check_params(const VolumeRenderParams& p, const std::string& name) {
  if (!(p.step_voxels >= 1e-3f && p.step_voxels <= 1e4f))
    throw invalid_argument(name + ": step_voxels must be in [1e-3, 1e4], got " +
                           std::to_string(p.step_voxels));
  if (!(p.termination_alpha > 0.0f && p.termination_alpha <= 1.0f))
    throw invalid_argument(name + ": termination_alpha must be in (0, 1]");
  if (auto e = p.transfer_function.validate()) throw *e;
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
  f.inv_model = glm::inverse(frame.model);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(f.inv_model[c][r]))
        throw invalid_argument(name + ": the node's transform is not invertible");

  const TransferFunction& tf = params.transfer_function;
  const ValueRange range =
      tf.has_range() ? ValueRange{tf.min_value(), tf.max_value()} : vol->range();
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

  return std::visit(
      [&](const auto& arr) -> std::unique_ptr<Drawable> {
        using T = typename std::decay_t<decltype(arr)>::value_type;
        if (vol->grid == GridType::Uniform) {
          UniformMap m;
          m.origin = vol->origin;
          m.inv_spacing = 1.0f / vol->spacing;
          m.dims = dims;
          return std::make_unique<VolumeDrawable<T, UniformMap>>(std::move(f), arr.data(), dims, m,
                                                                 ds);
        }
        RectilinearMap m;
        for (int a = 0; a < 3; ++a) m.coords[a] = vol->coords[a].data();
        m.dims = dims;
        m.half_voxel = 0.5f * voxel;
        return std::make_unique<VolumeDrawable<T, RectilinearMap>>(std::move(f), arr.data(), dims,
                                                                   m, ds);
      },
      vol->values.variant());
}

}  // namespace tsubu::detail
