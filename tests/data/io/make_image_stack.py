# Writes the image-stack test data with VTK's own writers (run: /usr/bin/python3 make_image_stack.py here):
# an 12x10x11 wavelet as 16-bit TIFF slices and 8-bit PNG slices, and the same u16 volume as .vti.
import vtk
src = vtk.vtkRTAnalyticSource(); src.SetWholeExtent(0, 11, 0, 9, 0, 10)
for name, typ, scale, writer, ext in [("stack_u16", vtk.VTK_UNSIGNED_SHORT, 200.0, vtk.vtkTIFFWriter, "tif"),
                                      ("stack_u8", vtk.VTK_UNSIGNED_CHAR, 0.9, vtk.vtkPNGWriter, "png")]:
    c = vtk.vtkImageShiftScale(); c.SetInputConnection(src.GetOutputPort()); c.SetShift(20.0)
    c.SetScale(scale); c.SetOutputScalarType(typ); c.ClampOverflowOn(); c.Update()
    for k in range(11):  # one file per slice (vtkTIFFWriter would write one multi-page file)
        v = vtk.vtkExtractVOI(); v.SetInputData(c.GetOutput()); v.SetVOI(0, 11, 0, 9, k, k); v.Update()
        w = writer(); w.SetInputData(v.GetOutput()); w.SetFileName("%s/slice_%d.%s" % (name, k, ext)); w.Write()
    x = vtk.vtkXMLImageDataWriter(); x.SetInputData(c.GetOutput()); x.SetFileName(name + ".vti")
    x.SetDataModeToAscii(); x.Write()
