#include "support/image_compare.hpp"

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "tsubu/io/image_io.hpp"

namespace tsubu::test {

std::string CompareResult::summary() const {
  std::ostringstream s;
  if (!same_size) return "image sizes differ";
  s << wrong_pixels << " clearly wrong pixels (" << wrong_fraction * 100.0 << "%), mean difference "
    << mean_difference << "/255, max " << max_difference << "/255";
  return s.str();
}

CompareResult compare_images(const Image& actual, const Image& expected,
                             const CompareTolerance& tol) {
  CompareResult r;
  r.same_size = actual.width == expected.width && actual.height == expected.height;
  if (!r.same_size) return r;
  const auto a = actual.to_rgba8();
  const auto b = expected.to_rgba8();
  const std::size_t pixels = std::size_t(actual.width) * actual.height;
  double sum = 0.0;
  for (std::size_t i = 0; i < pixels; ++i) {
    int worst = 0;
    for (int c = 0; c < 4; ++c) {
      const int d = std::abs(int(a[4 * i + c]) - int(b[4 * i + c]));
      sum += d;
      worst = std::max(worst, d);
    }
    r.max_difference = std::max(r.max_difference, worst);
    if (worst > tol.pixel_tolerance) ++r.wrong_pixels;
  }
  r.wrong_fraction = pixels ? double(r.wrong_pixels) / double(pixels) : 0.0;
  r.mean_difference = pixels ? sum / double(pixels * 4) : 0.0;
  r.matches =
      r.wrong_fraction <= tol.max_wrong_fraction && r.mean_difference <= tol.max_mean_difference;
  return r;
}

namespace {
Image diff_image(const Image& a, const Image& b, int tolerance) {
  Image d(a.width, a.height);
  const auto pa = a.to_rgba8();
  const auto pb = b.to_rgba8();
  for (std::size_t i = 0; i < d.color.size(); ++i) {
    int worst = 0;
    for (int c = 0; c < 4; ++c)
      worst = std::max(worst, std::abs(int(pa[4 * i + c]) - int(pb[4 * i + c])));
    const float v = std::min(1.0f, float(worst) * 4.0f / 255.0f);
    d.color[i] = worst > tolerance ? glm::vec4(1.0f, 0.0f, 0.0f, 1.0f) : glm::vec4(v, v, v, 1.0f);
  }
  return d;
}
}  // namespace

::testing::AssertionResult matches_golden(const Image& actual, const std::string& name,
                                          const CompareTolerance& tol) {
  namespace fs = std::filesystem;
  const fs::path golden = fs::path(TSUBU_GOLDEN_DIR) / (name + ".png");
  const char* write = std::getenv("TSUBU_WRITE_GOLDEN");
  if (write && std::string(write) == "1") {
    write_image(golden.string(), actual);
    return ::testing::AssertionSuccess() << "wrote golden " << golden;
  }
  if (!fs::exists(golden))
    return ::testing::AssertionFailure()
           << "no golden image " << golden << " (see tests/golden/README.md to make one)";
  const Image expected = read_image(golden.string());
  const CompareResult r = compare_images(actual, expected, tol);
  if (r.matches) return ::testing::AssertionSuccess() << r.summary();
  const fs::path out_dir(TSUBU_TEST_OUTPUT_DIR);
  fs::create_directories(out_dir);
  const fs::path actual_path = out_dir / (name + ".actual.png");
  const fs::path diff_path = out_dir / (name + ".diff.png");
  write_image(actual_path.string(), actual);
  if (r.same_size)
    write_image(diff_path.string(), diff_image(actual, expected, tol.pixel_tolerance));
  return ::testing::AssertionFailure() << "golden " << name << " differs: " << r.summary()
                                       << "; see " << actual_path << " and " << diff_path;
}

Image shifted(const Image& img, int dx, int dy) {
  Image out(img.width, img.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const int sx = std::clamp(x - dx, 0, img.width - 1);
      const int sy = std::clamp(y - dy, 0, img.height - 1);
      out.color[std::size_t(y) * img.width + x] = img.color[std::size_t(sy) * img.width + sx];
    }
  return out;
}

}  // namespace tsubu::test
