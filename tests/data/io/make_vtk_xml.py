# Writes the VTK XML test files with VTK's own writers (run: /usr/bin/python3 make_vtk_xml.py here).
import vtk
def w(writer, data, name, mode, compress, header64=False, big=False):
    writer.SetInputData(data); writer.SetFileName(name)
    {'ascii': writer.SetDataModeToAscii, 'binary': writer.SetDataModeToBinary, 'appended': writer.SetDataModeToAppended}[mode]()
    if mode == 'appended': writer.EncodeAppendedDataOff()
    if compress: writer.SetCompressorTypeToZLib(); writer.SetBlockSize(1024)
    else: writer.SetCompressorTypeToNone()
    if header64: writer.SetHeaderTypeToUInt64()
    else: writer.SetHeaderTypeToUInt32()
    if big: writer.SetByteOrderToBigEndian()
    else: writer.SetByteOrderToLittleEndian()
    writer.Write()
src = vtk.vtkRTAnalyticSource(); src.SetWholeExtent(0, 9, 0, 7, 0, 5); src.Update()
img = src.GetOutput(); img.SetSpacing(0.5, 0.25, 1.0); img.SetOrigin(1, 2, 3)
w(vtk.vtkXMLImageDataWriter(), img, 'wavelet_ascii.vti', 'ascii', False)
w(vtk.vtkXMLImageDataWriter(), img, 'wavelet_base64_be.vti', 'binary', False, False, True)
w(vtk.vtkXMLImageDataWriter(), img, 'wavelet_zlib64.vti', 'appended', True, True)
r = vtk.vtkUnstructuredGridReader(); r.SetFileName('hybrid.vtk'); r.Update()
ug = r.GetOutput()
w(vtk.vtkXMLUnstructuredGridWriter(), ug, 'hybrid_appended.vtu', 'appended', False, True)
w(vtk.vtkXMLUnstructuredGridWriter(), ug, 'hybrid_zlib_base64.vtu', 'binary', True, False)
s = vtk.vtkSphereSource(); s.SetThetaResolution(12); s.SetPhiResolution(8); s.Update()
w(vtk.vtkXMLPolyDataWriter(), s.GetOutput(), 'sphere_ascii.vtp', 'ascii', False)
w(vtk.vtkXMLPolyDataWriter(), s.GetOutput(), 'sphere_zlib_be.vtp', 'appended', True, False, True)
print(vtk.vtkVersion.GetVTKVersion())
# RectilinearGrid and StructuredGrid (one piece), and a two-piece UnstructuredGrid.
import math
rg = vtk.vtkRectilinearGrid(); rg.SetDimensions(4, 3, 2)
for setter, vals in ((rg.SetXCoordinates, (0, 1, 3, 6)), (rg.SetYCoordinates, (0, 0.5, 2)), (rg.SetZCoordinates, (-1, 1))):
    a = vtk.vtkDoubleArray()
    for v in vals: a.InsertNextValue(v)
    setter(a)
sc = vtk.vtkFloatArray(); sc.SetName('t')
for i in range(rg.GetNumberOfPoints()): sc.InsertNextValue(0.5 * i)
rg.GetPointData().SetScalars(sc)
w(vtk.vtkXMLRectilinearGridWriter(), rg, 'grid_zlib.vtr', 'appended', True, True)
sg = vtk.vtkStructuredGrid(); sg.SetDimensions(3, 2, 2)
pts = vtk.vtkPoints(); sc2 = vtk.vtkFloatArray(); sc2.SetName('u')
for k in range(2):
    for j in range(2):
        for i in range(3):
            pts.InsertNextPoint(i + 0.25 * j, j + 0.1 * i * i, k); sc2.InsertNextValue(i + 10 * j + 100 * k)
sg.SetPoints(pts); sg.GetPointData().SetScalars(sc2)
w(vtk.vtkXMLStructuredGridWriter(), sg, 'bent_base64.vts', 'binary', False)
# Tetrahedra of a wavelet image, written in two pieces (the image source streams
# its extent, so each piece holds half the cells and the points they use).
ws = vtk.vtkRTAnalyticSource(); ws.SetWholeExtent(0, 3, 0, 2, 0, 2)
tf = vtk.vtkDataSetTriangleFilter(); tf.SetInputConnection(ws.GetOutputPort())
pw = vtk.vtkXMLUnstructuredGridWriter(); pw.SetInputConnection(tf.GetOutputPort())
pw.SetFileName('tets_two_pieces.vtu'); pw.SetNumberOfPieces(2); pw.SetDataModeToAscii(); pw.Write()
ws1 = vtk.vtkRTAnalyticSource(); ws1.SetWholeExtent(0, 3, 0, 2, 0, 2)
tf1 = vtk.vtkDataSetTriangleFilter(); tf1.SetInputConnection(ws1.GetOutputPort()); tf1.Update()
w(vtk.vtkXMLUnstructuredGridWriter(), tf1.GetOutput(), 'tets_one_piece.vtu', 'ascii', False)
