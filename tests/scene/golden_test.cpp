// Golden images of the foundation's scenes. Regenerate only on purpose, with
// tools/regenerate_goldens.sh, and look at every image it writes.
#include <gtest/gtest.h>

#include "support/image_compare.hpp"
#include "tsubu/scene/demo_scene.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu {
namespace {

RenderResult demo_256() {
  RenderOptions o;
  o.passes = 32;
  return render(demo_scene({256, 256, 1}), o);
}

TEST(Golden, Demo256) {
  EXPECT_TRUE(test::matches_golden(demo_256().image, "demo_256"));
}

}  // namespace
}  // namespace tsubu
