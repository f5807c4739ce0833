#!/usr/bin/env python3
"""Writes tsubu's corpus of malformed files, one per failure kind.
tests/io/bad_input_test.cpp lists what each must report. Run from this folder."""
import gzip
import struct

H = "# vtk DataFile Version 3.0\nbad\nASCII\n"
HB = "# vtk DataFile Version 3.0\nbad\nBINARY\n"
TET = "DATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"

files = {
    "vtk_bad_magic.vtk": "# VTK file\nbad\nASCII\nDATASET POLYDATA\n",
    "vtk_bad_encoding.vtk": "# vtk DataFile Version 3.0\nbad\nBINARYY\nDATASET POLYDATA\n",
    "vtk_unknown_dataset.vtk": H + "DATASET HYPERCUBE\n",
    "vtk_unknown_keyword.vtk": H + "DATASET POLYDATA\nPOINTS 1 float\n0 0 0\nBOGUS 3\n",
    "vtk_unknown_type.vtk": H + "DATASET POLYDATA\nPOINTS 1 quaternion\n0 0 0\n",
    "vtk_non_numeric.vtk": H + "DATASET POLYDATA\nPOINTS 2 float\n0 0 0\n1 abc 0\n",
    "vtk_truncated_ascii.vtk": H + "DATASET POLYDATA\nPOINTS 3 float\n0 0 0\n1 0 0\n0 1" + " " * 12 + "\n",
    "vtk_nan_point.vtk": H + "DATASET POLYDATA\nPOINTS 2 float\n0 0 0\n1 nan 0\n",
    "vtk_nan_values.vtk": H + TET + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n"
    "POINT_DATA 4\nSCALARS t float\nLOOKUP_TABLE default\n0 1 inf 3\n",
    "vtk_zero_dims.vtk": H + "DATASET STRUCTURED_POINTS\nDIMENSIONS 0 2 2\n",
    "vtk_negative_dims.vtk": H + "DATASET STRUCTURED_POINTS\nDIMENSIONS 4 -2 2\n",
    "vtk_negative_count.vtk": H + "DATASET POLYDATA\nPOINTS -5 float\n",
    "vtk_index_out_of_range.vtk": H + TET + "CELLS 1 5\n4 0 1 2 99\nCELL_TYPES 1\n10\n",
    "vtk_negative_index.vtk": H + TET + "CELLS 1 5\n4 0 1 -2 3\nCELL_TYPES 1\n10\n",
    "vtk_cell_overrun.vtk": H + TET + "CELLS 2 6\n4 0 1 2 3\n4\nCELL_TYPES 2\n10\n10\n",
    "vtk_cell_types_mismatch.vtk": H + TET + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 2\n10\n10\n",
    "vtk_wrong_node_count.vtk": H + TET + "CELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n10\n",
    "vtk_offsets_decreasing.vtk": H + TET + "CELLS 3 4\nOFFSETS vtktypeint64\n0 4 2\n"
    "CONNECTIVITY vtktypeint64\n0 1 2 3\nCELL_TYPES 2\n10\n10\n",
    "vtk_point_data_count.vtk": H + TET + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n"
    "POINT_DATA 5\nSCALARS t float\nLOOKUP_TABLE default\n0 1 2 3 4\n",
    "vtk_missing_lookup_table.vtk": H + TET + "POINT_DATA 4\nSCALARS t float\n0 1 2 3\n",
    "ply_missing_magic.ply": "plx\nformat ascii 1.0\nend_header\n",
    "ply_wrong_endianness.ply": "ply\nformat binary_middle_endian 1.0\nelement vertex 1\n"
    "property float x\nproperty float y\nproperty float z\nend_header\n" + "\0" * 12,
    "ply_missing_end_header.ply": "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n",
    "ply_unknown_property_type.ply": "ply\nformat ascii 1.0\nelement vertex 1\n"
    "property float128 x\nend_header\n0\n",
    "ply_index_out_of_range.ply": "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
    "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
    "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
}

with open("ply_count_too_large.ply", "wb") as f:
    f.write(b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\n"
            b"property float y\nproperty float z\nend_header\n" + b"\0" * 24)
with open("ply_truncated_faces.ply", "wb") as f:
    f.write(b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
            b"property float y\nproperty float z\nelement face 2\n"
            b"property list uchar int vertex_indices\nend_header\n")
    f.write(struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0))
    f.write(struct.pack("<B3i", 3, 0, 1, 2) + struct.pack("<B", 3) + struct.pack("<i", 0))
with open("vtk_count_too_large.vtk", "wb") as f:
    f.write((HB + "DATASET POLYDATA\nPOINTS 100000000 float\n").encode() + b"\0" * 100)
with open("vtk_truncated_binary.vtk", "wb") as f:
    f.write((HB + "DATASET STRUCTURED_POINTS\nDIMENSIONS 4 4 4\nPOINT_DATA 64\n"
             "SCALARS s float\nLOOKUP_TABLE default\n").encode() + struct.pack(">60f", *range(60)))
with open("stl_count_too_large.stl", "wb") as f:
    f.write(b"binary" + b" " * 74 + struct.pack("<I", 1000) + b"\0" * 50)

files["stl_ascii_non_numeric.stl"] = ("solid s\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n"
                                      "   vertex 1 O 0\n")
files["stl_ascii_truncated.stl"] = "solid s\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n"
files["obj_index_out_of_range.obj"] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 -4\n"
files["obj_unknown_statement.obj"] = "v 0 0 0\nvertex 1 0 0\n"
files["obj_non_numeric.obj"] = "v 0 0 0\nv 1 zero 0\n"
files["nrrd_bad_endian.nrrd"] = ("NRRD0004\ntype: short\ndimension: 3\nsizes: 1 1 1\nendian: middle\n"
                                 "encoding: raw\n\nab")
files["nrrd_negative_size.nrrd"] = ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 -1 2\n"
                                    "encoding: raw\n\nabcd")
files["nrrd_missing_field.nrrd"] = "NRRD0004\ntype: uchar\nsizes: 2 1 1\nencoding: raw\n\nab"
files["nrrd_count_too_large.nrrd"] = ("NRRD0004\ntype: float\ndimension: 3\nsizes: 1000 1000 1000\n"
                                      "endian: little\nencoding: raw\n\n" + "\0" * 64)
with open("nrrd_truncated_gzip.nrrd", "wb") as f:
    z = gzip.compress(bytes(range(256)) * 16)
    f.write(b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16 16 16\nencoding: gzip\n\n" + z[: len(z) // 2])
with open("nrrd_corrupt_gzip.nrrd", "wb") as f:
    f.write(b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16 16 16\nencoding: gzip\n\n"
            b"\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03" + b"\xff" * 40)

for name, text in files.items():
    with open(name, "wb") as f:
        f.write(text.encode("latin-1"))

# VTK XML (.vti .vtu .vtp)
def vti(data_array, extra_root="", appended=b"", whole="0 1 0 0 0 0"):
    head = ('<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian"'
            + extra_root + '>\n <ImageData WholeExtent="' + whole + '">\n  <Piece>\n   <PointData>\n'
            + data_array + '\n   </PointData>\n  </Piece>\n </ImageData>\n')
    tail = (b' <AppendedData encoding="raw">\n  _' + appended + b'\n </AppendedData>\n') if appended else b""
    return head.encode() + tail + b"</VTKFile>\n"

def vtu(points, conn, offsets, types, n_points=4, n_cells=1):
    return ('<VTKFile type="UnstructuredGrid" byte_order="LittleEndian">\n<UnstructuredGrid>\n'
            '<Piece NumberOfPoints="%d" NumberOfCells="%d">\n<Points>\n'
            '<DataArray type="Float32" NumberOfComponents="3" format="ascii">%s</DataArray>\n</Points>\n'
            '<Cells>\n<DataArray type="Int32" Name="connectivity" format="ascii">%s</DataArray>\n'
            '<DataArray type="Int32" Name="offsets" format="ascii">%s</DataArray>\n'
            '<DataArray type="UInt8" Name="types" format="ascii">%s</DataArray>\n</Cells>\n'
            '</Piece>\n</UnstructuredGrid>\n</VTKFile>\n' % (n_points, n_cells, points, conn, offsets, types)).encode()

F32 = '<DataArray type="Float32" Name="s" format="%s"%s>%s</DataArray>'
TET_POINTS = "0 0 0 1 0 0 0 1 0 0 0 1"
import base64
import zlib
xml_files = {
    "vtkxml_not_xml.vti": b'<VTKFile type="ImageData">\n<ImageData>\n</VTKFile>\n',
    "vtkxml_bad_byte_order.vti": vti(F32 % ("ascii", "", "1 2"), ' byte_order="MiddleEndian"').replace(
        b'byte_order="LittleEndian"', b"", 1),
    "vtkxml_bad_header_type.vti": vti(F32 % ("ascii", "", "1 2"), ' header_type="UInt16"'),
    "vtkxml_unknown_type.vti": vti('<DataArray type="Float128" Name="s" format="ascii">1 2</DataArray>'),
    "vtkxml_bad_base64.vti": vti(F32 % ("binary", "", "CAAAAA*AgD8AAABA")),
    "vtkxml_header_mismatch.vti": vti(F32 % ("binary", "", base64.b64encode(struct.pack("<I2f", 12, 1, 2)).decode())),
    "vtkxml_offset_beyond.vti": vti(F32 % ("appended", ' offset="1000"', ""), appended=struct.pack("<I2f", 8, 1, 2)),
    "vtkxml_truncated_appended.vti": vti(F32 % ("appended", ' offset="0"', ""), whole="0 99 0 0 0 0",
                                         appended=struct.pack("<I10f", 400, *range(10))),
    "vtkxml_zlib_too_many_blocks.vti": vti(F32 % ("appended", ' offset="0"', ""),
                                           ' compressor="vtkZLibDataCompressor"',
                                           appended=struct.pack("<4I", 1000000000, 8, 8, 10) + b"\0" * 16),
    "vtkxml_corrupt_zlib.vti": vti(F32 % ("appended", ' offset="0"', ""), ' compressor="vtkZLibDataCompressor"',
                                   appended=struct.pack("<4I", 1, 8, 8, 10) + b"\x78\x9c" + b"\xff" * 8),
    "vtkxml_count_too_large.vtu": vtu("0 0 0", "0 1 2 3", "4", "10", n_points=1000000000),
    "vtkxml_index_out_of_range.vtu": vtu(TET_POINTS, "0 1 2 99", "4", "10"),
    "vtkxml_offsets_decreasing.vtu": vtu(TET_POINTS, "0 1 2 3", "4 2", "10 10", n_cells=2),
    "vtkxml_nan_point.vtu": vtu("0 0 0 1 nan 0 0 1 0 0 0 1", "0 1 2 3", "4", "10"),
    "vtkxml_missing_points.vtp": b'<VTKFile type="PolyData"><PolyData><Piece NumberOfPoints="1">'
                                 b'</Piece></PolyData></VTKFile>',
}
for name, data in xml_files.items():
    with open(name, "wb") as f:
        f.write(data)

# AVS Field (.fld), native form
FLD = "# AVS field file\nndim=3\ndim1=%s\ndim2=2\ndim3=2\nnspace=3\nveclen=1\ndata=%s\nfield=uniform\n"
fld_files = {
    "avs_fld_count_too_large.fld": (FLD % ("250000000", "float")).encode() + b"\f\f" + b"\0" * 64,
    "avs_fld_unknown_data.fld": (FLD % ("2", "quaternion")).encode() + b"\f\f",
    "avs_fld_one_form_feed.fld": (FLD % ("2", "float")).encode() + b"\fX" + b"\0" * 56,
    "avs_fld_bad_dim.fld": (FLD % ("-4", "float")).encode() + b"\f\f",
    "avs_fld_truncated_coords.fld": (FLD % ("2", "byte")).encode() + b"\f\f" + b"\1" * 8 + b"\0" * 12,
}
for name, data in fld_files.items():
    with open(name, "wb") as f:
        f.write(data)

# KVSML
KV = ('<?xml version="1.0"?>\n<KVSML>\n<Object type="%s">\n%s\n</Object>\n</KVSML>\n')
SV = '<StructuredVolumeObject resolution="%s" grid_type="uniform">\n<Node><Value veclen="1"><DataArray type="%s">%s</DataArray></Value></Node>\n</StructuredVolumeObject>'
kvsml_files = {
    "kvsml_bad_resolution.kvsml": KV % ("StructuredVolumeObject", SV % ("2 0 2", "float", "1 2")),
    "kvsml_unknown_type.kvsml": KV % ("StructuredVolumeObject", SV % ("2 1 1", "quad", "1 2")),
    "kvsml_count_too_large.kvsml": KV % ("StructuredVolumeObject", SV % ("1000 1000 1000", "float", "1 2")),
    "kvsml_unknown_object.kvsml": KV % ("TableObject", ""),
    "kvsml_polygon_bad_index.kvsml": KV % ("PolygonObject",
        '<PolygonObject>\n<Vertex nvertices="3"><Coord><DataArray>0 0 0 1 0 0 0 1 0</DataArray></Coord></Vertex>\n'
        '<Polygon npolygons="1"><Connection><DataArray>0 1 3</DataArray></Connection></Polygon>\n</PolygonObject>'),
    "kvsml_line_missing_line.kvsml": KV % ("LineObject",
        '<LineObject line_type="polyline">\n<Vertex nvertices="2"><Coord><DataArray>0 0 0 1 0 0</DataArray></Coord></Vertex>\n</LineObject>'),
    "kvsml_point_bad_colour.kvsml": KV % ("PointObject",
        '<PointObject>\n<Vertex nvertices="1"><Coord><DataArray>0 0 0</DataArray></Coord>\n'
        '<Color><DataArray>0 256 0</DataArray></Color></Vertex>\n</PointObject>'),
    "kvsml_prism_truncated.kvsml": KV % ("UnstructuredVolumeObject",
        '<UnstructuredVolumeObject cell_type="prism">\n<Node nnodes="6"><Coord><DataArray>0 0 1 1 0 1 0 1 1 0 0 0 1 0 0 0 1 0</DataArray></Coord></Node>\n'
        '<Cell ncells="1"><Connection><DataArray>0 1 2 3 4</DataArray></Connection></Cell>\n</UnstructuredVolumeObject>'),
}
for name, text in kvsml_files.items():
    with open(name, "w") as f:
        f.write(text)
