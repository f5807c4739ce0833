// Image stacks: slices VTK wrote (vtkTIFFWriter 16-bit, vtkPNGWriter 8-bit;
// tests/data/io/make_image_stack.py) must read back as the volume VTK held,
// which VTK also wrote as .vti.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/io_test_util.hpp"
#include "tsubu/io/image_io.hpp"
#include "support/scratch_dir.hpp"

namespace tsubu {
namespace {

using test::contains;
using test::io_data;
namespace fs = std::filesystem;

void expect_same_volume(const ImportResult& stack, const ImportResult& vti, DataType type) {
  const auto& a = std::get<StructuredVolumeObject>(stack.object);
  const auto& b = std::get<StructuredVolumeObject>(vti.object);
  EXPECT_EQ(stack.report.format, FileFormat::ImageStack);
  ASSERT_EQ(a.dims, glm::uvec3(12, 10, 11));
  ASSERT_EQ(a.dims, b.dims);
  ASSERT_EQ(a.values.type(), type);
  ASSERT_EQ(b.values.type(), type);
  for (std::size_t i = 0; i < a.values.size(); ++i)
    ASSERT_EQ(a.values.at(i), b.values.at(i)) << "value " << i;
}

TEST(ImageStack, FolderOfVtkTiffSlicesIsVtksVolume) {
  expect_same_volume(import_file(io_data("stack_u16")), import_file(io_data("stack_u16.vti")),
                     DataType::U16);
}

TEST(ImageStack, FolderOfVtkPngSlicesIsVtksVolume) {
  const ImportResult r = import_file(io_data("stack_u8"));
  expect_same_volume(r, import_file(io_data("stack_u8.vti")), DataType::U8);
  EXPECT_EQ(r.report.selected_array, "intensity");
}

TEST(ImageStack, ExplicitListInItsOrderWithSpacing) {
  ImportOptions o;
  o.stack.spacing = {0.5f, 0.5f, 2.0f};
  const std::string s0 = io_data("stack_u8/slice_0.png"), s9 = io_data("stack_u8/slice_9.png");
  const ImportResult r = import_image_stack({s9, s0}, o);
  const auto& v = std::get<StructuredVolumeObject>(r.object);
  EXPECT_EQ(v.dims, glm::uvec3(12, 10, 2));
  EXPECT_EQ(v.spacing, o.stack.spacing);
  const ImportResult whole = import_file(io_data("stack_u8"));
  const auto& all = std::get<StructuredVolumeObject>(whole.object);
  for (std::size_t i = 0; i < 120; ++i) {
    ASSERT_EQ(v.values.at(i), all.values.at(9 * 120 + i));
    ASSERT_EQ(v.values.at(120 + i), all.values.at(i));
  }
}

class ImageStackErrors : public ::testing::Test {
 protected:
  std::string write(const std::string& name, int w, int h, glm::vec4 colour) {
    Image img(w, h);
    for (auto& c : img.color) c = colour;
    const std::string p = (dir_ / name).string();
    write_image(p, img);
    return p;
  }
  static Error error_of(const std::vector<std::string>& slices) {
    try {
      import_image_stack(slices);
    } catch (const Error& e) {
      return e;
    }
    ADD_FAILURE() << "expected an error";
    return Error(ErrorKind::InvalidArgument, "none");
  }
  test::ScratchDir scratch_;
  const fs::path& dir_ = scratch_.path();
};

TEST_F(ImageStackErrors, SizeTypeColourAndEmptyFolder) {
  const std::string first = io_data("stack_u8/slice_0.png");
  const std::string small = write("small.png", 5, 4, glm::vec4(0.5f, 0.5f, 0.5f, 1));
  Error e = error_of({first, small});
  EXPECT_EQ(e.where().file, small);
  EXPECT_TRUE(contains(e.what(), "slice 1 is 5x4, the first slice (" + first + ") is 12x10"))
      << e.what();

  e = error_of({first, io_data("stack_u16/slice_0.tif")});
  EXPECT_TRUE(contains(e.what(), "slice 1 holds uint16 pixels")) << e.what();

  const std::string red = write("red.png", 12, 10, glm::vec4(1, 0, 0, 1));
  e = error_of({red});
  EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
  EXPECT_TRUE(contains(e.what(), "is coloured (R, G, B differ)")) << e.what();

  // RGBA grey (what tsubu's own writer makes) is fine: alpha is ignored.
  const ImportResult g = import_image_stack({small});
  const auto& grey = std::get<StructuredVolumeObject>(g.object);
  EXPECT_EQ(grey.values.at(0), 128.0);

  fs::remove_all(dir_);
  fs::create_directories(dir_ / "empty");
  e = error_of({});
  try {
    import_file((dir_ / "empty").string());
    ADD_FAILURE() << "expected an error";
  } catch (const Error& x) {
    EXPECT_TRUE(contains(x.what(), "no image slices")) << x.what();
  }
}

}  // namespace
}  // namespace tsubu
