// The golden comparison tolerates rounding but not a real change.
#include "support/image_compare.hpp"

#include <gtest/gtest.h>

#include "tsubu/scene/demo_scene.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu {
namespace {

Image demo() {
  RenderOptions o;
  o.passes = 8;
  return render(demo_scene({200, 200, 1}), o).image;
}

TEST(ImageCompare, IdenticalMatches) {
  const Image a = demo();
  EXPECT_TRUE(test::compare_images(a, a).matches);
}

TEST(ImageCompare, RoundingNoisePasses) {
  const Image a = demo();
  Image b = a;
  for (std::size_t i = 0; i < b.color.size(); ++i)
    b.color[i] += glm::vec4((i % 3 == 0 ? 1.0f : -1.0f) / 255.0f, 0, 0, 0);
  EXPECT_TRUE(test::compare_images(b, a).matches) << test::compare_images(b, a).summary();
}

TEST(ImageCompare, OnePixelShiftFails) {
  const Image a = demo();
  EXPECT_FALSE(test::compare_images(test::shifted(a, 1, 0), a).matches);
  EXPECT_FALSE(test::compare_images(test::shifted(a, 0, 1), a).matches);
}

TEST(ImageCompare, VisiblyWrongImageFails) {
  // The same scene with the torus drawn in another colour.
  Scene s = demo_scene({200, 200, 1});
  Node* node = nullptr;
  for (Node& n : s.nodes)
    if (n.name == "surface") node = &n;
  ASSERT_NE(node, nullptr);
  auto torus = std::get<PolygonObject>(*node->object);
  torus.color = {90, 190, 255};
  node->object = make_object(torus);
  RenderOptions o;
  o.passes = 8;
  const Image wrong = render(s, o).image;
  const auto r = test::compare_images(wrong, demo());
  EXPECT_FALSE(r.matches) << r.summary();
  // And the golden check reports it (with a diff image) rather than passing.
  EXPECT_FALSE(test::matches_golden(wrong, "demo_200_wrong_colour_never_written"));
}

TEST(ImageCompare, SizeMismatchFails) {
  EXPECT_FALSE(test::compare_images(Image(4, 4), Image(4, 5)).matches);
}

}  // namespace
}  // namespace tsubu
