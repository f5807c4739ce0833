#include "tsubu/object/unstructured_volume_object.hpp"

#include "object/validate_util.hpp"

namespace tsubu {

std::string_view to_string(CellType type) {
  switch (type) {
    case CellType::Tetrahedra:
      return "tetrahedra";
    case CellType::QuadraticTetrahedra:
      return "quadratic tetrahedra";
    case CellType::Hexahedra:
      return "hexahedra";
    case CellType::QuadraticHexahedra:
      return "quadratic hexahedra";
    case CellType::Pyramid:
      return "pyramid";
    case CellType::Prism:
      return "prism";
    case CellType::Mixed:
      return "mixed";
  }
  return "?";
}

int nodes_per_cell(CellType type) {
  switch (type) {
    case CellType::Tetrahedra:
      return 4;
    case CellType::QuadraticTetrahedra:
      return 10;
    case CellType::Hexahedra:
      return 8;
    case CellType::QuadraticHexahedra:
      return 20;
    case CellType::Pyramid:
      return 5;
    case CellType::Prism:
      return 6;
    case CellType::Mixed:
      return 0;
  }
  return 0;
}

std::size_t UnstructuredVolumeObject::cell_count() const {
  if (cell_type == CellType::Mixed) return cell_offsets.empty() ? 0 : cell_offsets.size() - 1;
  return connectivity.size() / std::size_t(nodes_per_cell(cell_type));
}

std::span<const std::uint32_t> UnstructuredVolumeObject::cell(std::size_t c) const {
  if (cell_type == CellType::Mixed)
    return {connectivity.data() + cell_offsets[c], cell_offsets[c + 1] - cell_offsets[c]};
  const std::size_t k = std::size_t(nodes_per_cell(cell_type));
  return {connectivity.data() + c * k, k};
}

ValueRange UnstructuredVolumeObject::range() const {
  if (value_range) return *value_range;
  const auto [lo, hi] = (values.empty() ? cell_values : values).finite_range();
  return {lo, hi};
}

Bounds UnstructuredVolumeObject::bounds() const {
  return detail::bounds_of_points(positions, xform);
}

Validation UnstructuredVolumeObject::validate() const {
  const std::size_t n = positions.size();
  if (auto e = detail::check_finite_positions(positions, "positions")) return e;
  if (veclen != 1 && veclen != 3) return invalid_object("veclen must be 1 or 3");
  std::size_t cells = 0;
  if (cell_type == CellType::Mixed) {
    if (cell_offsets.empty()) return invalid_object("a Mixed mesh needs cell_offsets");
    cells = cell_offsets.size() - 1;
    if (cell_types.size() != cells)
      return invalid_object(
          detail::count_message("cell_types", cell_types.size(), std::to_string(cells)));
    if (cell_offsets[0] != 0) return invalid_object("cell_offsets[0] must be 0");
    for (std::size_t c = 0; c < cells; ++c) {
      const CellType t = cell_types[c];
      if (t == CellType::Mixed || static_cast<int>(t) > static_cast<int>(CellType::Mixed))
        return invalid_object("cell_types[" + std::to_string(c) + "] is not a cell type");
      if (cell_offsets[c + 1] - cell_offsets[c] != std::uint64_t(nodes_per_cell(t)) ||
          cell_offsets[c + 1] < cell_offsets[c])
        return invalid_object("cell " + std::to_string(c) + " (" + std::string(to_string(t)) +
                              ") needs " + std::to_string(nodes_per_cell(t)) + " nodes");
    }
    if (cell_offsets[cells] != connectivity.size())
      return invalid_object("the last cell offset must equal the connectivity size (" +
                            std::to_string(connectivity.size()) + ")");
  } else {
    const std::size_t k = std::size_t(nodes_per_cell(cell_type));
    if (connectivity.size() % k != 0)
      return invalid_object("connectivity has " + std::to_string(connectivity.size()) +
                            " entries, not a multiple of " + std::to_string(k) + " (" +
                            std::string(to_string(cell_type)) + ")");
    cells = connectivity.size() / k;
  }
  if (const std::size_t i =
          detail::first_index_not_below(connectivity.data(), connectivity.size(), n);
      i < connectivity.size())
    return invalid_object("connectivity[" + std::to_string(i) +
                          "] = " + std::to_string(connectivity[i]) + " is out of range (" +
                          std::to_string(n) + " nodes)");
  if (!values.empty() && values.size() != n * std::size_t(veclen))
    return invalid_object(detail::count_message("values", values.size(),
                                                std::to_string(n * veclen) + " (nodes x veclen)"));
  if (!cell_values.empty() && cell_values.size() != cells * std::size_t(veclen))
    return invalid_object(detail::count_message(
        "cell_values", cell_values.size(), std::to_string(cells * veclen) + " (cells x veclen)"));
  if (value_range && !(value_range->min <= value_range->max))
    return invalid_object("value_range min must not exceed max");
  return std::nullopt;
}

UnstructuredVolumeObject UnstructuredVolumeObject::clone() const {
  UnstructuredVolumeObject o = *this;
  o.positions = positions.clone();
  o.connectivity = connectivity.clone();
  o.cell_types = cell_types.clone();
  o.cell_offsets = cell_offsets.clone();
  o.values = values.clone();
  o.cell_values = cell_values.clone();
  return o;
}

}  // namespace tsubu
