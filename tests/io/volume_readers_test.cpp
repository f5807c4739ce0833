// NRRD and raw importers beyond the round trips: headers other tools write.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/io_test_util.hpp"

namespace tsubu {
namespace {

using test::contains;
using test::import_error;
using test::import_text;

std::string out_dir() {
  const std::string d = std::string(TSUBU_TEST_OUTPUT_DIR) + "/io";
  std::filesystem::create_directories(d);
  return d;
}

TEST(NrrdReader, DetachedHeaderWithByteSkipAndBigEndian) {
  const std::string data = out_dir() + "/detached.raw";
  {
    std::ofstream f(data, std::ios::binary);
    f << "JUNK";  // 4 bytes skipped
    for (std::uint16_t v : {1, 2, 3, 258, 5, 6}) {
      const char b[2] = {char(v >> 8), char(v & 0xff)};
      f.write(b, 2);
    }
  }
  const std::string header = out_dir() + "/detached.nhdr";
  {
    std::ofstream f(header);
    f << "NRRD0005\n# a comment\ntype: unsigned short\ndimension: 2\nsizes: 3 2\n"
         "spacings: 0.5 2\nendian: big\nencoding: raw\nbyte skip: 4\nkey:=value\n"
         "data file: detached.raw\n";
  }
  const ImportResult r = import_file(header);
  const auto& v = std::get<StructuredVolumeObject>(r.object);
  EXPECT_EQ(v.dims, glm::uvec3(3, 2, 1));
  EXPECT_EQ(v.spacing, glm::vec3(0.5f, 2, 1));
  EXPECT_EQ(v.values.type(), DataType::U16);
  EXPECT_DOUBLE_EQ(v.values.at(3), 258.0);
}

TEST(NrrdReader, TextEncodingAndSpaceDirections) {
  const auto r = import_text("t.nrrd",
                             "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 1 1\n"
                             "space directions: (0,3,0) (1,0,0) (0,0,1)\nspace origin: (1, 2, 3)\n"
                             "encoding: ascii\n\n1.5 -2\n");
  const auto& v = std::get<StructuredVolumeObject>(r.object);
  EXPECT_EQ(v.origin, glm::vec3(1, 2, 3));
  EXPECT_FLOAT_EQ(v.spacing.x, 3.0f);
  EXPECT_DOUBLE_EQ(v.values.at(1), -2.0);
  ASSERT_FALSE(r.report.notes.empty());
  EXPECT_TRUE(contains(r.report.notes[0], "not axis-aligned")) << r.report.notes[0];
}

TEST(NrrdReader, MissingEndianForMultiByteData) {
  const Error e = import_error("e.nrrd",
                               "NRRD0004\ntype: short\ndimension: 3\nsizes: 1 1 1\n"
                               "encoding: raw\n\nab");
  EXPECT_TRUE(contains(e.what(), "expected the field 'endian'")) << e.what();
  EXPECT_TRUE(contains(e.what(), "e.nrrd:7")) << e.what();
}

TEST(RawReader, NeedsDimsAndEnoughBytes) {
  ImportOptions o;
  o.format = FileFormat::Raw;
  EXPECT_EQ(import_error("v.raw", "abcd", o).kind(), ErrorKind::InvalidArgument);
  o.raw.dims = {2, 2, 2};
  const Error e = import_error("v.raw", "abcd", o);
  EXPECT_TRUE(contains(e.what(), "needs 0 + 8 bytes (8 u8 values), the file has 4")) << e.what();
  o.raw.dims = {2, 1, 1};
  o.raw.header_bytes = 2;
  o.raw.type = DataType::I16;
  o.raw.endian = Endian::Big;
  const std::string bytes = std::string("hd") + char(0xff) + char(0xfe) + char(0x01) + char(0x00);
  const auto v = std::get<StructuredVolumeObject>(import_text("v.raw", bytes, o).object);
  EXPECT_DOUBLE_EQ(v.values.at(0), -2.0);
  EXPECT_DOUBLE_EQ(v.values.at(1), 256.0);
}

TEST(RawReader, NonFinitePolicies) {
  ImportOptions o;
  o.raw.dims = {3, 1, 1};
  o.raw.type = DataType::F32;
  const float f[3] = {1.0f, std::numeric_limits<float>::quiet_NaN(),
                      std::numeric_limits<float>::infinity()};
  const std::string bytes(reinterpret_cast<const char*>(f), sizeof f);
  const ImportResult keep = import_text("n.raw", bytes, o);
  EXPECT_EQ(keep.report.arrays[0].non_finite, 2u);
  EXPECT_EQ(std::get<StructuredVolumeObject>(keep.object).values.non_finite_count(), 2u);
  o.non_finite = NonFinitePolicy::Replace;
  o.non_finite_replacement = -1.0;
  const ImportResult rep = import_text("n.raw", bytes, o);
  EXPECT_DOUBLE_EQ(std::get<StructuredVolumeObject>(rep.object).values.at(2), -1.0);
  o.non_finite = NonFinitePolicy::Reject;
  const Error e = import_error("n.raw", bytes, o);
  EXPECT_TRUE(contains(e.what(), "2 NaN or infinite values (the first at value 1)")) << e.what();
}

}  // namespace
}  // namespace tsubu
