#include "render/tet_footprint.hpp"

#include <algorithm>
#include <cmath>

#include "render/tet_mesh.hpp"

namespace tsubu::detail {

namespace {

double cross2(const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

}  // namespace

// The corners are projected in double, as CameraFrame::ray's inverse: pixel
// position x = (s_x / half_w + 1) w / 2 for the screen offset s_x = q . right
// (over q . forward for a perspective view, q the corner from the eye).
//
// The pad: the renderers' pixel rays are computed in float (the camera's
// direction, its normalisation, the mesh's inverse linear map and origin),
// so a pixel's ray is off the exact ray through its position by a few
// hundred ulps at most: a direction error delta relative to the screen's
// extent (1 + half_w + half_h at unit distance), and an origin error delta
// relative to the largest world magnitude involved (`reach`), which moves
// the ray by reach / z on the screen at depth z. With delta = 1e-5 (about
// 170 float ulps, room for a model transform far from orthogonal) and one
// whole pixel on top, no pixel ray that meets the bounds is left outside.
TetMeshFootprint::TetMeshFootprint(const TetMesh& mesh, const glm::dmat4& world_to_mesh,
                                   const CameraFrame& cam) {
  const Bounds& b = mesh.bounds;
  if (b.empty() || cam.width <= 0 || cam.height <= 0 || !(cam.half_w > 0.0f) ||
      !(cam.half_h > 0.0f))
    return;
  const bool perspective = cam.projection == Projection::Perspective;
  const glm::dmat4 to_world = glm::inverse(world_to_mesh);
  const glm::dvec3 eye(cam.eye), forward(cam.forward), right(cam.right), up(cam.up);
  const double half_w = cam.half_w, half_h = cam.half_h;
  const double w = cam.width, h = cam.height;
  std::array<glm::dvec2, 8> p;
  double z_min = INFINITY, z_far = 0.0, reach = glm::length(eye);
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 corner((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y,
                            (i & 4) ? b.max.z : b.min.z);
    const glm::dvec3 world(to_world * glm::dvec4(corner, 1.0));
    const glm::dvec3 q = world - eye;
    const double z = glm::dot(q, forward);
    double sx = glm::dot(q, right), sy = glm::dot(q, up);
    if (perspective) {
      if (!(z > 0.0)) return;  // the bounds reach the eye's plane: no polygon
      sx /= z, sy /= z;
    }
    p[std::size_t(i)] = {(sx / half_w + 1.0) * 0.5 * w, (1.0 - sy / half_h) * 0.5 * h};
    z_min = std::min(z_min, z);
    z_far = std::max(z_far, std::abs(z));
    reach = std::max(reach, glm::length(world));
  }
  const double delta = 1e-5;
  const double pixel = 2.0 * half_w / w;  // a pixel's width at unit distance, or in world units
  const double err = perspective ? delta * (1.0 + half_w + half_h + reach / z_min)
                                 : delta * (reach + z_far + half_w + half_h);
  const double pad = 1.0 + err / pixel;
  for (const glm::dvec2& q : p)
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) return;
  if (!std::isfinite(pad)) return;

  // The convex hull (Andrew's monotone chain), counter-clockwise in (x, y).
  std::sort(p.begin(), p.end(), [](const glm::dvec2& a, const glm::dvec2& c) {
    return a.x != c.x ? a.x < c.x : a.y < c.y;
  });
  std::array<glm::dvec2, 16> hull;
  int n = 0;
  for (int i = 0; i < 8; ++i) {
    while (n >= 2 && cross2(hull[n - 2], hull[n - 1], p[i]) <= 0.0) --n;
    hull[n++] = p[i];
  }
  for (int i = 6, lower = n + 1; i >= 0; --i) {
    while (n >= lower && cross2(hull[n - 2], hull[n - 1], p[i]) <= 0.0) --n;
    hull[n++] = p[i];
  }
  --n;  // the last point is the first
  glm::dvec2 centre(0.0);
  for (int i = 0; i < n; ++i) centre += hull[i];
  centre /= double(std::max(n, 1));
  x_min_ = p.front().x - pad, x_max_ = p.back().x + pad;
  y_min_ = INFINITY, y_max_ = -INFINITY;
  for (const glm::dvec2& q : p) y_min_ = std::min(y_min_, q.y), y_max_ = std::max(y_max_, q.y);
  y_min_ -= pad, y_max_ += pad;
  edges_ = 0;
  for (int i = 0; i < n && edges_ < int(edge_.size()); ++i) {
    const glm::dvec2 a = hull[i], d = hull[(i + 1) % n] - a;
    const double len = glm::length(d);
    if (!(len > 0.0)) continue;
    glm::dvec2 normal(-d.y / len, d.x / len);
    if (glm::dot(normal, centre - a) < 0.0) normal = -normal;  // inwards
    edge_[std::size_t(edges_++)] = {normal.x, normal.y, pad - glm::dot(normal, a)};
  }
  everywhere_ = false;
}

TetMeshFootprint::Cover TetMeshFootprint::cover(int x0, int y0, int x1, int y1) const {
  if (everywhere_) return Cover::All;
  if (x1 <= x0 || y1 <= y0) return Cover::None;
  // The pixels' positions span the rectangle of the corner pixels' positions.
  const double ax = double(x0) + 0.5, bx = double(x1) - 0.5;
  const double ay = double(y0) + 0.5, by = double(y1) - 0.5;
  if (bx < x_min_ || ax > x_max_ || by < y_min_ || ay > y_max_) return Cover::None;
  bool all = ax >= x_min_ && bx <= x_max_ && ay >= y_min_ && by <= y_max_;
  for (int e = 0; e < edges_; ++e) {
    const glm::dvec3& l = edge_[std::size_t(e)];
    // A linear function below 0 at the four corners is below 0 all over.
    const double v00 = l.x * ax + l.y * ay + l.z, v10 = l.x * bx + l.y * ay + l.z;
    const double v01 = l.x * ax + l.y * by + l.z, v11 = l.x * bx + l.y * by + l.z;
    if (v00 < 0.0 && v10 < 0.0 && v01 < 0.0 && v11 < 0.0) return Cover::None;
    if (v00 < 0.0 || v10 < 0.0 || v01 < 0.0 || v11 < 0.0) all = false;
  }
  return all ? Cover::All : Cover::Some;
}

}  // namespace tsubu::detail
