#include "render/surface_geometry.hpp"

#include <cstring>

#include "tsubu/core/random.hpp"

namespace tsubu::detail {

namespace {

template <class T>
std::uint64_t fingerprint_of(const Array<T>& a, const Threading& threading) {
  return fingerprint(a.data(), a.size() * sizeof(T), threading);
}

// The vertex lists of a LineObject's lines, in order.
template <class F>
void for_each_line(const LineObject& o, F&& f) {
  const std::uint32_t* c = o.connections.data();
  std::vector<std::uint32_t> list;
  switch (o.type) {
    case LineType::Strip:
      list.resize(o.positions.size());
      for (std::uint32_t i = 0; i < list.size(); ++i) list[i] = i;
      f(0u, list);
      break;
    case LineType::Uniline:
      list.assign(c, c + o.connections.size());
      f(0u, list);
      break;
    case LineType::Polyline:
    case LineType::Segment:
      for (std::size_t l = 0; 2 * l + 1 < o.connections.size(); ++l) {
        list.clear();
        const std::uint32_t a = c[2 * l], b = c[2 * l + 1];
        if (o.type == LineType::Segment) {
          list = {a, b};
        } else {
          for (std::uint32_t v = a; v <= b; ++v) list.push_back(v);
        }
        f(std::uint32_t(l), list);
      }
      break;
  }
}

}  // namespace

std::shared_ptr<const SurfaceGeometry> polygon_geometry(const PolygonObject& o, SurfaceCache& cache,
                                                        const Threading& threading) {
  CacheKey key;
  key.identity = {o.positions.identity(), o.triangles.identity(), nullptr, nullptr};
  key.size = {o.positions.size(), o.triangles.size(), 0, 0};
  key.content =
      hash_combine(fingerprint_of(o.positions, threading), fingerprint_of(o.triangles, threading));
  return cache.get(key, {o.positions.watch(), o.triangles.watch()}, [&] {
    auto g = std::make_shared<SurfaceGeometry>();
    if (o.triangles.size() > 0)
      g->scene = EmbreeScene::triangles(o.positions.span(), o.triangles.span(), threading);
    return std::shared_ptr<const SurfaceGeometry>(std::move(g));
  });
}

std::shared_ptr<const SurfaceGeometry> line_geometry(const LineObject& o, CurveStyle style,
                                                     SurfaceCache& cache,
                                                     const Threading& threading) {
  CacheKey key;
  key.identity = {o.positions.identity(), o.connections.identity(), o.widths.identity(), nullptr};
  key.size = {o.positions.size(), o.connections.size(), o.widths.size(), 0};
  std::uint64_t h = hash_combine(fingerprint_of(o.positions, threading),
                                 fingerprint_of(o.connections, threading));
  h = hash_combine(h, fingerprint_of(o.widths, threading));
  std::uint32_t wbits;
  static_assert(sizeof(wbits) == sizeof(o.width));
  std::memcpy(&wbits, &o.width, sizeof(wbits));
  h = hash_combine(h, (std::uint64_t(o.type) << 40) | (std::uint64_t(style) << 32) | wbits);
  key.content = h;
  return cache.get(key, {o.positions.watch(), o.connections.watch(), o.widths.watch()}, [&] {
    auto g = std::make_shared<SurfaceGeometry>();
    g->curves = true;
    std::vector<glm::vec4> vertices;
    std::vector<std::uint8_t> flags;
    for_each_line(o, [&](std::uint32_t line, const std::vector<std::uint32_t>& list) {
      if (list.size() < 2) return;
      const std::uint32_t base = std::uint32_t(vertices.size());
      for (std::uint32_t v : list) {
        const float w = o.widths.empty() ? o.width : o.widths[v];
        vertices.emplace_back(o.positions[v], 0.5f * w);  // Embree takes a radius
        g->vertex_source.push_back(v);
      }
      const std::size_t segments = list.size() - 1;
      for (std::size_t k = 0; k < segments; ++k) {
        g->segment_first.push_back(base + std::uint32_t(k));
        g->segment_line.push_back(line);
        std::uint8_t f = 0;
        if (k > 0) f |= RTC_CURVE_FLAG_NEIGHBOR_LEFT;
        if (k + 1 < segments) f |= RTC_CURVE_FLAG_NEIGHBOR_RIGHT;
        flags.push_back(f);
      }
    });
    if (!g->segment_first.empty())
      g->scene = EmbreeScene::curves(vertices, g->segment_first, flags, style, threading);
    return std::shared_ptr<const SurfaceGeometry>(std::move(g));
  });
}

}  // namespace tsubu::detail
