#include "render/tet_mesh_cache.hpp"

namespace tsubu::detail {

namespace {
bool same_arrays(const UnstructuredVolumeObject& a, const UnstructuredVolumeObject& b) {
  return a.cell_type == b.cell_type && a.veclen == b.veclen &&
         a.positions.identity() == b.positions.identity() &&
         a.positions.size() == b.positions.size() &&
         a.connectivity.identity() == b.connectivity.identity() &&
         a.connectivity.size() == b.connectivity.size() &&
         a.cell_types.identity() == b.cell_types.identity() &&
         a.cell_offsets.identity() == b.cell_offsets.identity() &&
         a.values.identity() == b.values.identity() && a.values.size() == b.values.size() &&
         a.cell_values.identity() == b.cell_values.identity() &&
         a.cell_values.size() == b.cell_values.size();
}
}  // namespace

std::shared_ptr<const TetMesh> TetMeshCache::get(const UnstructuredVolumeObject& volume,
                                                 const TetMeshOptions& options) {
  // One lock around look-up and build: a second thread asking for the same
  // mesh waits for the first instead of building it again.
  std::lock_guard lock(mutex_);
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if (it->morton == options.morton_order && same_arrays(it->source, volume)) {
      entries_.splice(entries_.begin(), entries_, it);
      return entries_.front().mesh;
    }
  }
  auto mesh = prepare_tet_mesh(volume, options);
  ++preparations_;
  entries_.push_front(Entry{volume, options.morton_order, mesh});
  if (entries_.size() > capacity_) entries_.pop_back();
  return mesh;
}

void TetMeshCache::clear() {
  std::lock_guard lock(mutex_);
  entries_.clear();
}
std::size_t TetMeshCache::size() const {
  std::lock_guard lock(mutex_);
  return entries_.size();
}
std::size_t TetMeshCache::preparations() const {
  std::lock_guard lock(mutex_);
  return preparations_;
}

}  // namespace tsubu::detail
