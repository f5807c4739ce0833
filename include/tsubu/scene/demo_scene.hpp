// The built-in demo scene: made in code, needs no data file. Used by
// `tsubu render --demo`, the golden-image tests and the installed-package test.
#pragma once

#include "tsubu/scene/scene.hpp"

namespace tsubu {

struct DemoOptions {
  int width = 512;
  int height = 512;
  std::uint64_t seed = 1;
};

Scene demo_scene(const DemoOptions& options = {});

}  // namespace tsubu
