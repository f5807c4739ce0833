// AVS Field (.fld): the native form (data after two form feeds) and the
// data-parsing form (variable/coord lines pointing at external files, with skip,
// offset and stride), for uniform, rectilinear and irregular fields.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/io_test_util.hpp"
#include "support/scratch_dir.hpp"

namespace tsubu {
namespace {

using test::contains;
namespace fs = std::filesystem;

template <class T>
std::string bytes(const std::vector<T>& v, bool big = false) {
  std::string s(v.size() * sizeof(T), '\0');
  std::memcpy(s.data(), v.data(), s.size());
  if (big != (std::endian::native == std::endian::big))
    for (std::size_t i = 0; i < v.size(); ++i)
      std::reverse(s.begin() + std::ptrdiff_t(i * sizeof(T)),
                   s.begin() + std::ptrdiff_t((i + 1) * sizeof(T)));
  return s;
}

const StructuredVolumeObject& volume(const ImportResult& r) {
  return std::get<StructuredVolumeObject>(r.object);
}

TEST(AvsFieldReader, NativeUniformWithExtents) {
  std::vector<float> v(3 * 2 * 2);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = float(i) * 0.5f;
  const std::string f =
      "# AVS field file\nndim = 3 # three axes\ndim1=3\ndim2=2\ndim3=2\n"
      "nspace=3\nveclen=1\ndata=float\nfield=uniform\nlabel=density\n\f\f" +
      bytes(v) + bytes(std::vector<float>{-1, 1, 0, 4, 2, 3});
  const ImportResult r = test::import_text("a.fld", f);
  EXPECT_EQ(r.report.format, FileFormat::AvsField);
  const auto& s = volume(r);
  EXPECT_EQ(s.dims, glm::uvec3(3, 2, 2));
  EXPECT_EQ(s.origin, glm::vec3(-1, 0, 2));
  EXPECT_EQ(s.spacing, glm::vec3(1, 4, 1));
  EXPECT_EQ(r.report.selected_array, "density");
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(s.values.at(i), v[i]);
}

TEST(AvsFieldReader, NativeXdrIrregularIsCurvilinear) {
  const std::vector<double> v = {1, 2};
  const std::vector<float> xyz = {0, 1, 0, 0, 5, 6};  // x of both, then y, then z
  const std::string f =
      "# AVS\nndim=1\ndim1=2\nnspace=3\nveclen=1\ndata=xdr_double\nfield=irregular\n\f\f" +
      bytes(v, true) + bytes(xyz, true);
  const ImportResult r = test::import_text("b.fld", f);
  const auto& s = volume(r);
  EXPECT_EQ(s.grid, GridType::Curvilinear);
  EXPECT_EQ(s.points[1], glm::vec3(1, 0, 6));
  EXPECT_EQ(s.values.type(), DataType::F64);
  EXPECT_EQ(s.values.at(1), 2.0);
}

using AvsFieldFiles = test::ScratchDirTest;

TEST_F(AvsFieldFiles, ExternalBinaryWithSkipOffsetStrideAndTwoVariables) {
  // 8 header bytes, then (a, b) pairs of shorts for 4 nodes.
  put("pairs.bin", "HEADER!!" + bytes(std::vector<std::int16_t>{1, -1, 2, -2, 3, -3, 4, -4}));
  const std::string fld =
      put("v.fld",
          "# AVS\nndim=2\ndim1=2\ndim2=2\nveclen=2\ndata=short\n"
          "label = speed depth\n"
          "variable 1 file=pairs.bin filetype=binary skip=8 offset=0 stride=2\n"
          "variable 2 file=pairs.bin filetype=binary skip=8 offset=1 stride=2\n");
  const ImportResult r = import_file(fld);
  ASSERT_EQ(r.report.arrays.size(), 2u);
  EXPECT_EQ(r.report.arrays[0].name, "speed");
  EXPECT_EQ(r.report.arrays[1].name, "depth");
  EXPECT_EQ(r.report.arrays[1].min, -4.0);
  const auto& s = volume(r);
  EXPECT_EQ(s.dims, glm::uvec3(2, 2, 1));
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(s.values.at(i), double(i + 1));
  ImportOptions o;
  o.array = "depth";
  EXPECT_EQ(volume(import_file(fld, o)).values.at(3), -4.0);
}

TEST_F(AvsFieldFiles, ExternalAsciiRectilinear) {
  put("table.txt", "# title line\nx y value\n0 10 1.5\n1 11 2.5\n2 12 3.5\n");
  put("x.txt", "0 0.5 2\n");
  const std::string fld = put("r.fld",
                              "# AVS\nndim=1\ndim1=3\nnspace=1\ndata=float\nfield=rectilinear\n"
                              "variable 1 file=table.txt filetype=ascii skip=2 offset=2 stride=3\n"
                              "coord 1 file=x.txt filetype=ascii\n");
  const auto r = import_file(fld);
  const auto& s = volume(r);
  EXPECT_EQ(s.grid, GridType::Rectilinear);
  EXPECT_EQ(s.coords[0][2], 2.0f);
  EXPECT_EQ(s.values.at(0), 1.5);
  EXPECT_EQ(s.values.at(2), 3.5);
}

TEST_F(AvsFieldFiles, ErrorsNameTheLineOrFile) {
  put("short.bin", std::string(10, '\0'));
  Error e = test::import_error("x.fld", "# AVS\nndim=3\ndim1=2\ndim2=2\ndata=float\n\f\f");
  EXPECT_TRUE(contains(e.what(), "x.fld:")) << e.what();
  EXPECT_TRUE(contains(e.what(), "expected the key 'dim3'")) << e.what();

  const std::string fld = put(
      "s.fld", "# AVS\nndim=1\ndim1=100\ndata=float\nvariable 1 file=short.bin filetype=binary\n");
  try {
    import_file(fld);
    FAIL();
  } catch (const Error& x) {
    EXPECT_TRUE(contains(x.what(), "s.fld:5:")) << x.what();
    EXPECT_TRUE(contains(x.what(), "the header claims 100 nodes but")) << x.what();
  }
  const std::string missing =
      put("m.fld", "# AVS\nndim=1\ndim1=2\ndata=float\nvariable 1 file=nowhere.bin\n");
  try {
    import_file(missing);
    FAIL();
  } catch (const Error& x) {
    EXPECT_EQ(x.kind(), ErrorKind::Io);
    EXPECT_TRUE(contains(x.what(), "cannot open the variable file")) << x.what();
  }
}

}  // namespace
}  // namespace tsubu
