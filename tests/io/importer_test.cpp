#include <gtest/gtest.h>

#include "io/io_test_util.hpp"

namespace tsubu {
namespace {

using test::contains;
using test::import_error;
using test::import_text;

const std::string kTinyVtk =
    "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 1 float\n0 0 0\n";

TEST(Importer, ContentDecidesOverAMisleadingExtension) {
  const ImportResult r = import_text("points.ply", kTinyVtk);
  EXPECT_EQ(r.report.format, FileFormat::VtkLegacy);
  ASSERT_FALSE(r.report.notes.empty());
  EXPECT_TRUE(contains(r.report.notes[0], "extension ply")) << r.report.notes[0];
}

TEST(Importer, ExplicitFormatWins) {
  ImportOptions o;
  o.format = FileFormat::VtkLegacy;
  EXPECT_EQ(import_text("noext", kTinyVtk, o).report.format, FileFormat::VtkLegacy);
}

TEST(Importer, UnknownFormatIsUnsupportedWithTheFile) {
  const Error e = import_error("mystery.xyz", "hello world\n");
  EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
  EXPECT_TRUE(contains(e.what(), "mystery.xyz")) << e.what();
  EXPECT_TRUE(contains(e.what(), "'.xyz'")) << e.what();
}

TEST(Importer, MissingFileIsIoError) {
  try {
    import_file("/nonexistent/dir/file.vtk");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_EQ(e.where().file, "/nonexistent/dir/file.vtk");
  }
}

TEST(Importer, FormatNamesRoundTrip) {
  for (FileFormat f : {FileFormat::VtkLegacy, FileFormat::Ply, FileFormat::Stl, FileFormat::Obj,
                       FileFormat::Nrrd, FileFormat::Raw})
    EXPECT_EQ(parse_file_format(to_string(f)), f);
  EXPECT_THROW(parse_file_format("nope"), Error);
}

TEST(Importer, ReportTextListsArraysAndSelection) {
  const std::string text = kTinyVtk + "POINT_DATA 1\nSCALARS s float\nLOOKUP_TABLE default\n2\n";
  const std::string s = to_string(import_text("t.vtk", text).report);
  EXPECT_TRUE(contains(s, "object    PointObject")) << s;
  EXPECT_TRUE(contains(s, "selected  (none)")) << s;  // points hold colours, not scalars
  EXPECT_TRUE(contains(s, "s  point, 1 component, 1 tuples, float -> f32, range [2, 2]")) << s;
}

}  // namespace
}  // namespace tsubu
