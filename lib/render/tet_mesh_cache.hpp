// A thread-safe cache of prepared tetrahedral meshes, keyed on the identity of
// the object's arrays (Array::identity()), so that a mesh drawn frame after
// frame is prepared once. An entry keeps shallow copies of the arrays it was
// built from: their storage cannot be freed and reused at the same address
// while the entry lives, so an identity never names two different arrays.
// Editing an array in place keeps its identity: call clear() after such an edit.
#pragma once

#include <list>
#include <memory>
#include <mutex>

#include "render/tet_mesh.hpp"

namespace tsubu::detail {

class TetMeshCache {
 public:
  explicit TetMeshCache(std::size_t capacity = 4) : capacity_(capacity) {}
  std::shared_ptr<const TetMesh> get(const UnstructuredVolumeObject& volume,
                                     const TetMeshOptions& options = {});
  void clear();
  std::size_t size() const;
  std::size_t preparations() const;  // how many times a mesh was built (for tests)

 private:
  struct Entry {
    UnstructuredVolumeObject source;  // shallow: holds the arrays alive
    bool morton;
    std::shared_ptr<const TetMesh> mesh;
  };
  mutable std::mutex mutex_;
  std::list<Entry> entries_;  // most recently used first
  std::size_t capacity_;
  std::size_t preparations_ = 0;
};

}  // namespace tsubu::detail
