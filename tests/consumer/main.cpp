// A program that embeds tsubu the way server code does: through the installed
// CMake package, no window, no global set-up. Renders the demo scene and
// writes it to the path given as its argument.
#include <cstdio>

#include <tsubu/io/image_io.hpp>
#include <tsubu/scene/demo_scene.hpp>
#include <tsubu/scene/stochastic_rendering_compositor.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer OUT.png\n");
    return 2;
  }
  try {
    const tsubu::Scene scene = tsubu::demo_scene({96, 96, 7});
    tsubu::RenderOptions options;
    options.passes = 4;
    const tsubu::RenderResult result = tsubu::render(scene, options);
    tsubu::write_image(argv[1], result.image);
    std::printf("rendered %dx%d in %u passes\n", result.image.width, result.image.height,
                result.stats.passes);
  } catch (const tsubu::Error& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
