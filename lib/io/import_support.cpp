#include "io/import_support.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace tsubu::io {

namespace {

std::string list_names(const std::vector<DataArray>& arrays) {
  std::string s;
  for (const auto& a : arrays) {
    if (!s.empty()) s += ", ";
    s += "'" + a.name + "' (" + std::string(to_string(a.association)) + ")";
  }
  return s.empty() ? "none" : s;
}

bool is_volume(const Object& o) {
  return std::holds_alternative<StructuredVolumeObject>(o) ||
         std::holds_alternative<UnstructuredVolumeObject>(o);
}

// A surface, line set or point set holds colours, not scalars: RGB or RGBA.
bool colour_capable(const DataArray& a) {
  if (a.components != 3 && a.components != 4) return false;
  return a.role == ArrayRole::Colors || a.values.type() == DataType::U8;
}

Array<glm::u8vec3> to_colours(const DataArray& a) {
  const std::size_t n = a.tuples();
  Array<glm::u8vec3> out(n);
  const bool unit = a.values.type() != DataType::U8;  // VTK COLOR_SCALARS floats are in [0, 1]
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      double v = a.values.at(i * std::size_t(a.components) + std::size_t(c));
      if (unit) v *= 255.0;
      v = std::isfinite(v) ? std::clamp(v, 0.0, 255.0) : 0.0;
      out[i][c] = static_cast<std::uint8_t>(std::lround(v));
    }
  return out;
}

template <class T>
std::size_t replace_non_finite(Array<T>& a, double r) {
  std::size_t n = 0;
  if constexpr (std::is_floating_point_v<T>) {
    for (auto& v : a)
      if (!std::isfinite(v)) {
        v = static_cast<T>(r);
        ++n;
      }
  }
  return n;
}

// Range and non-finite count in one pass (the data may be hundreds of MB).
void scan(const ValueArray& values, ArrayReport& ar) {
  std::visit(
      [&](const auto& a) {
        using T = typename std::decay_t<decltype(a)>::value_type;
        const T* p = a.data();
        const std::size_t n = a.size();
        std::size_t bad = 0;
        T lo = std::numeric_limits<T>::max(), hi = std::numeric_limits<T>::lowest();
        if constexpr (std::is_floating_point_v<T>) {
          // Branch-free so that it vectorises: v - v is 0 for a finite v and NaN
          // for NaN or Inf; a non-finite value leaves lo and hi as they were.
          constexpr std::size_t kBlock = 4096;
          for (std::size_t b = 0; b < n; b += kBlock) {
            const std::size_t e = std::min(n, b + kBlock);
            std::uint32_t block_bad = 0;
            T blo = lo, bhi = hi;
            for (std::size_t i = b; i < e; ++i) {
              const T v = p[i];
              const bool finite = (v - v) == T(0);
              block_bad += finite ? 0u : 1u;
              const T vl = finite ? v : blo;
              const T vh = finite ? v : bhi;
              blo = vl < blo ? vl : blo;
              bhi = vh > bhi ? vh : bhi;
            }
            bad += block_bad;
            lo = std::min(lo, blo);
            hi = std::max(hi, bhi);
          }
        } else {
          for (std::size_t i = 0; i < n; ++i) {
            lo = p[i] < lo ? p[i] : lo;
            hi = p[i] > hi ? p[i] : hi;
          }
        }
        ar.non_finite = bad;
        if (n > bad) {
          ar.min = double(lo);
          ar.max = double(hi);
        } else {
          ar.min = ar.max = 0.0;
        }
      },
      values.variant());
}

void apply_policy(DataArray& a, std::size_t bad, const ImportOptions& o, ImportReport& r,
                  const ErrorLocation& where) {
  if (bad == 0) return;
  if (o.non_finite == NonFinitePolicy::Reject) {
    std::size_t first = 0;
    while (first < a.values.size() && std::isfinite(a.values.at(first))) ++first;
    throw Error(ErrorKind::Parse,
                "array '" + a.name + "' holds " + std::to_string(bad) +
                    " NaN or infinite values (the first at value " + std::to_string(first) +
                    "); expected finite values (policy: reject)",
                where);
  }
  if (o.non_finite == NonFinitePolicy::Replace) {
    if (!std::isfinite(o.non_finite_replacement))
      throw invalid_argument("non_finite_replacement must be finite");
    std::visit([&](auto& arr) { replace_non_finite(arr, o.non_finite_replacement); },
               a.values.variant());
    std::ostringstream m;
    m << "replaced " << bad << " NaN/Inf values of '" << a.name << "' by "
      << o.non_finite_replacement;
    r.notes.push_back(m.str());
  } else {
    r.notes.push_back("'" + a.name + "' holds " + std::to_string(bad) +
                      " NaN/Inf values, kept (ranges skip them; transfer functions map NaN "
                      "to transparent)");
  }
}

[[noreturn]] void cannot_hold(const Object& o, const DataArray& a, const std::string& why,
                              const ErrorLocation& where) {
  throw Error(
      ErrorKind::Unsupported,
      "array '" + a.name + "' cannot be attached to a " + std::string(type_name(o)) + ": " + why,
      where);
}

void attach_volume(Object& o, DataArray& a, const ErrorLocation& where) {
  if (a.components != 1 && a.components != 3)
    cannot_hold(o, a, "volumes hold 1 or 3 components, it has " + std::to_string(a.components),
                where);
  if (auto* s = std::get_if<StructuredVolumeObject>(&o)) {
    if (a.association != Association::Point)
      cannot_hold(o, a, "structured volumes hold node values only", where);
    s->values = a.values;
    s->veclen = a.components;
  } else if (auto* u = std::get_if<UnstructuredVolumeObject>(&o)) {
    if (a.association == Association::Point)
      u->values = a.values;
    else
      u->cell_values = a.values;
    u->veclen = a.components;
  }
}

void attach_colours(Object& o, const DataArray& a, const ErrorLocation& where) {
  const ColorBinding b =
      a.association == Association::Point ? ColorBinding::Vertex : ColorBinding::Primitive;
  if (auto* p = std::get_if<PolygonObject>(&o)) {
    p->colors = to_colours(a);
    p->color_binding = b;
  } else if (auto* l = std::get_if<LineObject>(&o)) {
    l->colors = to_colours(a);
    l->color_binding = b;
  } else if (auto* pt = std::get_if<PointObject>(&o)) {
    if (b != ColorBinding::Vertex) cannot_hold(o, a, "points hold per-point colours only", where);
    pt->colors = to_colours(a);
  }
}

}  // namespace

void attach_arrays(Object& object, std::vector<DataArray>& arrays, const ImportOptions& options,
                   ImportReport& report, const ErrorLocation& where) {
  for (const auto& a : arrays) {
    ArrayReport ar;
    ar.name = a.name;
    ar.association = a.association;
    ar.components = a.components;
    ar.file_type = a.file_type;
    ar.type = a.values.type();
    ar.tuples = a.tuples();
    scan(a.values, ar);
    report.arrays.push_back(ar);
  }
  const bool volume = is_volume(object);
  // Normals come along with surfaces and points whatever is selected.
  if (!volume) {
    for (const auto& a : arrays) {
      if (a.role != ArrayRole::Normals || a.association != Association::Point || a.components != 3)
        continue;
      Array<glm::vec3> n(a.tuples());
      for (std::size_t i = 0; i < n.size(); ++i)
        for (int c = 0; c < 3; ++c) n[i][c] = float(a.values.at(i * 3 + std::size_t(c)));
      if (auto* p = std::get_if<PolygonObject>(&object)) {
        p->normals = n;
        p->normal_binding = NormalBinding::Vertex;
      } else if (auto* pt = std::get_if<PointObject>(&object)) {
        pt->normals = n;
      }
      report.notes.push_back("normals from '" + a.name + "'");
      break;
    }
  }

  DataArray* chosen = nullptr;
  if (!options.array.empty()) {
    for (auto& a : arrays)
      if (a.name == options.array) chosen = &a;
    if (!chosen)
      throw Error(ErrorKind::InvalidArgument,
                  "no array named '" + options.array + "'; the file has " + list_names(arrays),
                  where);
  } else {
    auto fits = [&](const DataArray& a) {
      if (volume) {
        if (std::holds_alternative<StructuredVolumeObject>(object) &&
            a.association != Association::Point)
          return false;
        return a.components == 1 || a.components == 3;
      }
      if (std::holds_alternative<PointObject>(object) && a.association != Association::Point)
        return false;
      return colour_capable(a);
    };
    for (auto assoc : {Association::Point, Association::Cell}) {
      for (auto& a : arrays)
        if (!chosen && a.association == assoc && fits(a)) chosen = &a;
    }
  }
  if (!chosen) {
    const bool only_normals = std::all_of(arrays.begin(), arrays.end(), [](const DataArray& a) {
      return a.role == ArrayRole::Normals;
    });
    if (!only_normals)
      report.notes.push_back(volume ? "no array of 1 or 3 components to attach"
                                    : "scalar arrays are reported only: a " +
                                          std::string(type_name(object)) +
                                          " holds colours, not scalars");
    return;
  }
  if (volume) {
    const std::size_t index = std::size_t(chosen - arrays.data());
    apply_policy(*chosen, report.arrays[report.arrays.size() - arrays.size() + index].non_finite,
                 options, report, where);
    attach_volume(object, *chosen, where);
  } else {
    if (!colour_capable(*chosen))
      cannot_hold(object, *chosen, "it holds colours (3 or 4 components), not scalars", where);
    attach_colours(object, *chosen, where);
  }
  report.selected_array = chosen->name;
}

ImportResult finish_import(Object object, ImportReport report, const ErrorLocation& where) {
  if (auto e = validate(object))
    throw Error(ErrorKind::Parse, "the file describes an invalid object: " + e->message(), where);
  report.object_type = std::string(type_name(object));
  std::visit(
      [&](const auto& o) {
        using T = std::decay_t<decltype(o)>;
        if constexpr (std::is_same_v<T, PointObject>) {
          report.points = o.point_count();
        } else if constexpr (std::is_same_v<T, LineObject>) {
          report.points = o.positions.size();
          report.lines = o.line_count();
        } else if constexpr (std::is_same_v<T, PolygonObject>) {
          report.points = o.positions.size();
          report.triangles = o.triangle_count();
        } else if constexpr (std::is_same_v<T, StructuredVolumeObject>) {
          report.points = o.node_count();
          report.dims = o.dims;
          report.grid = o.grid == GridType::Uniform       ? "uniform"
                        : o.grid == GridType::Rectilinear ? "rectilinear"
                                                          : "curvilinear";
          report.origin = o.origin;
          report.spacing = o.spacing;
        } else {
          report.points = o.node_count();
          report.cells = o.cell_count();
          report.cell_type = std::string(to_string(o.cell_type));
        }
      },
      object);
  return {std::move(object), std::move(report)};
}

void check_finite_positions(const Array<glm::vec3>& p, const ErrorLocation& where,
                            std::string_view what) {
  // One branch-free pass (v - v is 0 only for finite v); the slow search for
  // the first bad point runs only when there is one.
  const float* f = reinterpret_cast<const float*>(p.data());
  const std::size_t n = p.size() * 3;
  int all_finite = 1;
  for (std::size_t i = 0; i < n; ++i) all_finite &= (f[i] - f[i]) == 0.0f;
  if (all_finite) return;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i].x) || !std::isfinite(p[i].y) || !std::isfinite(p[i].z))
      throw Error(ErrorKind::Parse,
                  std::string(what) + " " + std::to_string(i) +
                      " is NaN or infinite (or beyond float range); expected finite coordinates",
                  where);
}

void triangulate_fan(const std::uint32_t* ids, std::size_t n, std::uint32_t cell,
                     ArrayStorage<glm::uvec3>& out, std::vector<std::uint32_t>& source) {
  for (std::size_t i = 2; i < n; ++i) {
    out.emplace_back(ids[0], ids[i - 1], ids[i]);
    source.push_back(cell);
  }
}

ValueArray gather_tuples(const ValueArray& values, int components,
                         const std::vector<std::uint32_t>& keep) {
  return std::visit(
      [&](const auto& a) {
        using T = typename std::decay_t<decltype(a)>::value_type;
        const std::size_t k = std::size_t(components);
        Array<T> out(keep.size() * k);
        for (std::size_t i = 0; i < keep.size(); ++i)
          for (std::size_t c = 0; c < k; ++c) out[i * k + c] = a[std::size_t(keep[i]) * k + c];
        return ValueArray(std::move(out));
      },
      values.variant());
}

}  // namespace tsubu::io
