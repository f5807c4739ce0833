#include "tsubu/io/image_io.hpp"

#include <filesystem>

#include <gtest/gtest.h>

#include "tsubu/core/error.hpp"

namespace tsubu {
namespace {

namespace fs = std::filesystem;

Image gradient() {
  Image img(17, 9);
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 17; ++x) {
      img.color[std::size_t(y) * 17 + x] = {x / 16.0f, y / 8.0f, 0.25f, 1.0f};
      img.depth[std::size_t(y) * 17 + x] = 1.0f + x + 100.0f * y;
    }
  return img;
}

fs::path out_dir() {
  const fs::path d = fs::path(TSUBU_TEST_OUTPUT_DIR) / "image_io";
  fs::create_directories(d);
  return d;
}

TEST(ImageIO, PngAndTiffRoundTripAt8Bits) {
  const Image img = gradient();
  for (const char* ext : {".png", ".tif"}) {
    const fs::path p = out_dir() / (std::string("gradient") + ext);
    write_image(p.string(), img);
    const Image back = read_image(p.string());
    ASSERT_EQ(back.width, 17);
    ASSERT_EQ(back.height, 9);
    EXPECT_EQ(back.to_rgba8(), img.to_rgba8()) << ext;
    EXPECT_TRUE(back.depth.empty()) << ext;
  }
}

TEST(ImageIO, ExrKeepsFloatColourAndDepth) {
  Image img = gradient();
  img.color[3].r = 1.0f / 3.0f;
  const fs::path p = out_dir() / "gradient.exr";
  write_image(p.string(), img);
  const Image back = read_image(p.string());
  EXPECT_EQ(back.color[3].r, 1.0f / 3.0f);
  ASSERT_EQ(back.depth.size(), img.depth.size());
  EXPECT_EQ(back.depth, img.depth);
}

TEST(ImageIO, ErrorsNameThePath) {
  const Image img = gradient();
  try {
    write_image("/nonexistent-dir/x.png", img);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.png"), std::string::npos);
  }
  EXPECT_THROW(write_image((out_dir() / "x.unknownext").string(), img), Error);
  EXPECT_THROW(read_image((out_dir() / "missing.png").string()), Error);
  EXPECT_THROW(write_image((out_dir() / "empty.png").string(), Image()), Error);
}

TEST(ImageIO, NoPartialFileLeftBehind) {
  const Image img = gradient();
  write_image((out_dir() / "whole.png").string(), img);
  EXPECT_TRUE(fs::exists(out_dir() / "whole.png"));
  EXPECT_FALSE(fs::exists(out_dir() / "whole.partial.png"));
}

}  // namespace
}  // namespace tsubu
