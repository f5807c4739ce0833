#include "render/tet_pass_fragments.hpp"

namespace tsubu::detail {

TetPassFragments gather_pass_fragments(const TetVolumeFrame& f, std::uint64_t seed,
                                       std::uint32_t object, std::uint32_t passes, bool with_cells,
                                       const Threading& threading, TetPassFragments reuse) {
  TetPassFragments out = std::move(reuse);
  const int w = f.cam.width, h = f.cam.height;
  out.passes = passes;
  out.pixels = std::size_t(w) * std::size_t(h);
  const std::size_t n = out.pixels * passes;
  if (out.fragment_capacity < n) {
    out.fragments.reset();  // free the old array before allocating the new one
    out.fragments.reset(new TetFragment[n]);
    out.fragment_capacity = n;
  }
  if (with_cells && out.cell_capacity < n) {
    out.cells.reset();
    out.cells.reset(new std::uint32_t[n]);
    out.cell_capacity = n;
  }
  TetFragment* frags = out.fragments.get();
  std::uint32_t* cells = with_cells ? out.cells.get() : nullptr;
  const std::size_t pixels = out.pixels;
  parallel_for(std::size_t(h), 4, threading, [&](std::size_t y0, std::size_t y1) {
    std::vector<std::uint32_t> order(passes);
    EntryHint hint;  // the previous pixel's entry face
    for (std::size_t y = y0; y < y1; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t pixel = y * std::size_t(w) + std::size_t(x);
        Ray world;
        glm::vec3 o, d;
        f.pixel_ray(x, int(y), world, o, d);
        const RandomStream rng(seed, 0, std::uint32_t(pixel), object);
        const std::uint32_t found =
            sample_pass_fragments(f, rng, passes, o, d, order.data(),
                                  [&](std::uint32_t p, float t, float u, std::uint32_t cell) {
                                    const std::size_t i = std::size_t(p) * pixels + pixel;
                                    frags[i] = TetFragment{t, u};
                                    if (cells) cells[i] = cell;
                                  },
                                  &hint);
        // The passes the light went through: order[found, passes) after the walk.
        for (std::uint32_t k = found; k < passes; ++k)
          frags[std::size_t(order[k]) * pixels + pixel] = TetFragment{INFINITY, 0.0f};
      }
  });
  return out;
}

}  // namespace tsubu::detail
