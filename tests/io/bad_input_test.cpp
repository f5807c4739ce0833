// The corpus of malformed files (tests/data/io/bad, made by make_bad_corpus.py):
// each must give a typed error naming the file, a line or byte, and what was
// expected; never a crash, never an object.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/io_test_util.hpp"

namespace tsubu {
namespace {

struct BadCase {
  const char* file;
  ErrorKind kind;
  const char* location;  // "file:line" or "byte N" as it must appear
  const char* message;   // what was expected, as it must appear
  NonFinitePolicy policy = NonFinitePolicy::Keep;
};

const BadCase kCases[] = {
    {"vtk_bad_magic.vtk", ErrorKind::Parse,
     "vtk_bad_magic.vtk:1:", "expected '# vtk DataFile Version"},
    {"vtk_bad_encoding.vtk", ErrorKind::Parse,
     "vtk_bad_encoding.vtk:3:", "expected ASCII or BINARY"},
    {"vtk_unknown_dataset.vtk", ErrorKind::Unsupported, ":4:", "unknown dataset 'HYPERCUBE'"},
    {"vtk_unknown_keyword.vtk", ErrorKind::Parse, ":7:", "unknown keyword 'BOGUS'"},
    {"vtk_unknown_type.vtk", ErrorKind::Parse, ":5:", "unknown data type 'quaternion'"},
    {"vtk_non_numeric.vtk", ErrorKind::Parse, ":7:", "expected a number (POINTS), got 'abc'"},
    {"vtk_truncated_ascii.vtk", ErrorKind::Parse,
     ":9:", "unexpected end of file: expected a number"},
    {"vtk_truncated_binary.vtk", ErrorKind::Parse, "byte 132",
     "claims 64 SCALARS s (at least 4 bytes each) but only 240 bytes remain"},
    {"vtk_count_too_large.vtk", ErrorKind::Parse, ":6:", "claims 300000000 point coordinates"},
    {"vtk_nan_point.vtk", ErrorKind::Parse, ":5:", "point 1 is NaN or infinite"},
    {"vtk_nan_values.vtk", ErrorKind::Parse, "byte ",
     "array 't' holds 1 NaN or infinite values (the first at value 2)", NonFinitePolicy::Reject},
    {"vtk_zero_dims.vtk", ErrorKind::Parse, ":5:", "DIMENSIONS must be three positive integers"},
    {"vtk_negative_dims.vtk", ErrorKind::Parse,
     ":5:", "DIMENSIONS must be three positive integers"},
    {"vtk_negative_count.vtk", ErrorKind::Parse, ":5:", "the point count must not be negative"},
    {"vtk_index_out_of_range.vtk", ErrorKind::Parse,
     ":10:", "cell 0 refers to point 99, but there are 4 points"},
    {"vtk_negative_index.vtk", ErrorKind::Parse,
     ":11:", "expected a non-negative integer (CELLS), got '-2'"},
    {"vtk_cell_overrun.vtk", ErrorKind::Parse,
     ":10:", "cell 1 claims 4 nodes but the list has 0 entries left"},
    {"vtk_cell_types_mismatch.vtk", ErrorKind::Parse,
     ":10:", "CELL_TYPES lists 2 cells, expected 1"},
    {"vtk_wrong_node_count.vtk", ErrorKind::Parse, ":10:", "has 3 nodes, expected 4"},
    {"vtk_offsets_decreasing.vtk", ErrorKind::Parse, ":11:", "OFFSETS[2] = 2 is out of order"},
    {"vtk_point_data_count.vtk", ErrorKind::Parse, ":14:", "POINT_DATA has 5 tuples, POINTS has 4"},
    {"vtk_missing_lookup_table.vtk", ErrorKind::Parse,
     ":12:", "expected 'LOOKUP_TABLE name' after SCALARS"},
    {"ply_missing_magic.ply", ErrorKind::Parse, ":1:", "expected 'ply' on the first line"},
    {"ply_wrong_endianness.ply", ErrorKind::Parse, ":2:", "unknown format 'binary_middle_endian'"},
    {"ply_missing_end_header.ply", ErrorKind::Parse, ":5:", "expected 'end_header'"},
    {"ply_unknown_property_type.ply", ErrorKind::Parse, ":4:", "unknown property type 'float128'"},
    {"ply_index_out_of_range.ply", ErrorKind::Parse,
     ":13:", "face 0 refers to vertex 7, but there are 3 vertices"},
    {"ply_count_too_large.ply", ErrorKind::Parse,
     ":8:", "claims 1000000000 vertices (at least 12 bytes each)"},
    {"ply_truncated_faces.ply", ErrorKind::Parse, "byte 219", "truncated face data: face 1 of 2"},
    {"stl_count_too_large.stl", ErrorKind::Parse, "byte 80",
     "claims 1000 triangles (50084 bytes), but the file has 134"},
    {"stl_ascii_non_numeric.stl", ErrorKind::Parse, ":5:", "expected a vertex coordinate, got 'O'"},
    {"stl_ascii_truncated.stl", ErrorKind::Parse,
     ":5:", "unexpected end of file: expected 'vertex' or 'endloop'"},
    {"obj_index_out_of_range.obj", ErrorKind::Parse,
     ":5:", "vertex index -4 is out of range: 3 defined so far"},
    {"obj_unknown_statement.obj", ErrorKind::Parse, ":2:", "unknown statement 'vertex'"},
    {"obj_non_numeric.obj", ErrorKind::Parse, ":2:", "expected a vertex coordinate, got 'zero'"},
    {"nrrd_bad_endian.nrrd", ErrorKind::Parse,
     ":5:", "endian: expected 'little' or 'big', got 'middle'"},
    {"nrrd_negative_size.nrrd", ErrorKind::Parse,
     ":4:", "sizes: expected positive sizes, got '-1'"},
    {"nrrd_missing_field.nrrd", ErrorKind::Parse, ":6:", "expected the required field 'dimension'"},
    {"nrrd_count_too_large.nrrd", ErrorKind::Parse, ":8:", "claims 1000000000 NRRD data"},
    {"nrrd_truncated_gzip.nrrd", ErrorKind::Parse, "byte ",
     "truncated gzip data in NRRD data: expected 4096 bytes"},
    {"nrrd_corrupt_gzip.nrrd", ErrorKind::Parse, "byte ", "corrupt gzip data in NRRD data"},
    {"vtkxml_not_xml.vti", ErrorKind::Parse, ":3: byte 41",
     "not well-formed XML: Start-end tags mismatch"},
    {"vtkxml_bad_byte_order.vti", ErrorKind::Parse, ":2: byte 23: VTKFile",
     "byte_order: expected LittleEndian or BigEndian, got 'MiddleEndian'"},
    {"vtkxml_bad_header_type.vti", ErrorKind::Parse,
     ":2:", "header_type: expected UInt32 or UInt64, got 'UInt16'"},
    {"vtkxml_unknown_type.vti", ErrorKind::Parse,
     ":6: byte 154: VTKFile/ImageData/Piece/PointData/DataArray[s]",
     "unknown data type 'Float128'"},
    {"vtkxml_bad_base64.vti", ErrorKind::Parse,
     ":6:", "invalid base64 character '*' at character 6"},
    {"vtkxml_header_mismatch.vti", ErrorKind::Parse,
     ":6:", "the binary header says 12 bytes, expected 8 (2 values of f32)"},
    {"vtkxml_offset_beyond.vti", ErrorKind::Parse,
     ":6:", "offset 1000 is beyond the appended data (41 bytes)"},
    {"vtkxml_truncated_appended.vti", ErrorKind::Parse,
     ":6:", "truncated data: expected 400 bytes, at most 69 remain"},
    {"vtkxml_zlib_too_many_blocks.vti", ErrorKind::Parse,
     ":6:", "the compression header claims 1000000000 blocks, but only 49 bytes remain"},
    {"vtkxml_corrupt_zlib.vti", ErrorKind::Parse,
     ":6:", "corrupt zlib block 0 of 1: expected 8 bytes"},
    {"vtkxml_count_too_large.vtu", ErrorKind::Parse,
     ":5: byte 143: VTKFile/UnstructuredGrid/Piece/Points/DataArray",
     "claims 3000000000 point coordinates"},
    {"vtkxml_index_out_of_range.vtu", ErrorKind::Parse,
     ":7:", "cell 0 refers to point 99, but there are 4 points"},
    {"vtkxml_offsets_decreasing.vtu", ErrorKind::Parse,
     ":9:", "offsets[1] = 2 is smaller than the one before (4)"},
    {"vtkxml_nan_point.vtu", ErrorKind::Parse, ":5:", "point 1 is NaN or infinite"},
    {"vtkxml_missing_points.vtp", ErrorKind::Parse, ":1: byte 36: VTKFile/PolyData/Piece",
     "expected a <Points> element"},
    {"avs_fld_bad_dim.fld", ErrorKind::Parse, ":3: byte 24",
     "dim1: expected an integer from 1 to 1073741824, got '-4'"},
    {"avs_fld_count_too_large.fld", ErrorKind::Parse,
     ":10:", "claims 1000000000 field data (at least 4 bytes each) but only 64 bytes remain"},
    {"avs_fld_one_form_feed.fld", ErrorKind::Parse, ":10: byte 90",
     "expected two form feeds before the binary data"},
    {"avs_fld_truncated_coords.fld", ErrorKind::Parse, "byte 97",
     "claims 6 coordinates (at least 4 bytes each) but only 12 bytes remain"},
    {"avs_fld_unknown_data.fld", ErrorKind::Unsupported, ":8:", "data: unknown type 'quaternion'"},
    {"kvsml_bad_resolution.kvsml", ErrorKind::Parse,
     ":4: byte 70: KVSML/Object/StructuredVolumeObject",
     "resolution: expected three positive integers, got '2 0 2'"},
    {"kvsml_count_too_large.kvsml", ErrorKind::Parse, ":5:", "claims 1000000000 <Value> data"},
    {"kvsml_unknown_object.kvsml", ErrorKind::Unsupported,
     ":3:", "Object type 'TableObject' is not supported"},
    {"kvsml_unknown_type.kvsml", ErrorKind::Parse, ":5:", "unknown type 'quad'"},
    {"kvsml_line_missing_line.kvsml", ErrorKind::Parse, ":4: byte 58: KVSML/Object/LineObject",
     "a polyline line needs a <Line> element"},
    {"kvsml_point_bad_colour.kvsml", ErrorKind::Parse,
     ":6:", "expected a non-negative integer (<Color> data), got '256'"},
    {"kvsml_polygon_bad_index.kvsml", ErrorKind::Parse,
     ":6:", "entry 2 refers to vertex 3, but there are 3 vertices"},
    {"kvsml_prism_truncated.kvsml", ErrorKind::Parse,
     ":6:", "claims 6 <Connection> data (at least 2 bytes each)"},
};

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, GivesATypedErrorWithFileLocationAndExpectation) {
  const BadCase& c = GetParam();
  const std::string path = test::io_data(std::string("bad/") + c.file);
  ImportOptions o;
  o.non_finite = c.policy;
  try {
    import_file(path, o);
    FAIL() << c.file << ": expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), c.kind) << e.what();
    EXPECT_EQ(e.where().file, path);
    EXPECT_TRUE(e.where().line || e.where().byte_offset) << e.what();
    EXPECT_TRUE(test::contains(e.what(), path)) << e.what();
    EXPECT_TRUE(test::contains(e.what(), c.location)) << e.what();
    EXPECT_TRUE(test::contains(e.what(), c.message)) << e.what();
  }
}

std::string case_name(const ::testing::TestParamInfo<BadCase>& i) {
  std::string n = i.param.file;
  for (auto& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(kCases), case_name);

TEST(BadInput, EveryCorpusFileHasACase) {
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::io_data("bad"))) {
    if (e.path().extension() == ".py") continue;
    ++files;
    bool listed = false;
    for (const auto& c : kCases) listed |= e.path().filename() == c.file;
    EXPECT_TRUE(listed) << e.path() << " has no case";
  }
  EXPECT_EQ(files, std::size(kCases));
}

TEST(BadInput, NanValuesAreKeptAndCountedByDefault) {
  const ImportResult r = import_file(test::io_data("bad/vtk_nan_values.vtk"));
  EXPECT_EQ(r.report.arrays[0].non_finite, 1u);
  EXPECT_DOUBLE_EQ(r.report.arrays[0].max, 3.0);
}

}  // namespace
}  // namespace tsubu
