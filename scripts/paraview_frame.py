"""pvpython scripts/paraview_frame.py RUN_DIR OUT.png: the last frame of `couette run --vtk`
as ParaView draws it (grains as disks of their radius coloured by |v|, contacts as lines
coloured by fn). Debian's paraview renders through X: run it under xvfb-run."""
import glob
import os
import sys

from paraview.simple import *  # noqa: F401,F403 (ParaView's scripting interface)

run, png = sys.argv[1], sys.argv[2]
grains_file = sorted(glob.glob(os.path.join(run, "vtk", "grains_*.vtp")))[-1]
contacts_file = grains_file.replace("grains_", "contacts_")
view = CreateView("RenderView")
view.ViewSize = [1200, 1200]
view.OrientationAxesVisibility = 0
view.Background = [1, 1, 1]
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass

grains = XMLPolyDataReader(FileName=[grains_file])
disks = Glyph(Input=grains, GlyphType="Sphere")
disks.ScaleArray = ["POINTS", "radius"]
disks.ScaleFactor = 2.0  # the sphere source has radius 0.5
disks.GlyphMode = "All Points"
disks.GlyphType.ThetaResolution = 24
d = Show(disks, view)
ColorBy(d, ("POINTS", "velocity", "Magnitude"))
lut = GetColorTransferFunction("velocity")
lut.ApplyPreset("Viridis (matplotlib)", True)
d.SetScalarBarVisibility(view, True)

contacts = XMLPolyDataReader(FileName=[contacts_file])
c = Show(contacts, view)
ColorBy(c, ("CELLS", "fn"))
GetColorTransferFunction("fn").ApplyPreset("Reds", True)
c.LineWidth = 1.5

view.CameraPosition = [0, 0, 100]
view.CameraFocalPoint = [0, 0, 0]
view.CameraViewUp = [0, 1, 0]
view.ResetCamera()
Render(view)
SaveScreenshot(png, view, ImageResolution=[1200, 1200])
print("wrote", png)
