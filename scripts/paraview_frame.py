"""pvbatch scripts/paraview_frame.py RUN_DIR OUT.png: the last frame of `couette run --vtk`
as ParaView draws it: grains as flat discs of their radius coloured by |v|, contacts as lines
coloured by the normal force fn (the force chains).

Debian's paraview renders through X (its build has no EGL or OSMesa offscreen path, so
--force-offscreen-rendering still needs a display): run it under a virtual one,

    xvfb-run -a -s "-screen 0 2000x2000x24" pvbatch --force-offscreen-rendering \\
        scripts/paraview_frame.py RUN_DIR OUT.png

(`apt-get install paraview xvfb`; Debian ships pvbatch, not pvpython: the scripting interface
is the same)."""
import glob
import os
import sys

from paraview.simple import *  # noqa: F401,F403 (ParaView's scripting interface)

run, png = sys.argv[1], sys.argv[2]
frames = sorted(glob.glob(os.path.join(run, "vtk", "grains_*.vtp")))
if not frames:
    sys.exit(f"{run}: no vtk/grains_*.vtp (write them with couette run --vtk EVERY)")
grains_file = frames[-1]
contacts_file = grains_file.replace("grains_", "contacts_")
size = [1400, 1400]
view = CreateView("RenderView")
view.ViewSize = size
view.OrientationAxesVisibility = 0
view.Background = [1, 1, 1]
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass


def reversed_preset(lut, preset):
    """The preset with its colours the other way round (this ParaView's "Blues" and "Reds" run
    from dark to light; here light means little)."""
    lut.ApplyPreset(preset, True)
    p = list(lut.RGBPoints)
    pts = [p[k : k + 4] for k in range(0, len(p), 4)]
    lo, hi = pts[0][0], pts[-1][0]
    lut.RGBPoints = [v for x, r, g, b in reversed(pts) for v in (lo + hi - x, r, g, b)]


def show_scalar_bar(display, lut, title, position):
    """The colour bar of `lut` for `display`, black on white, its lower left corner at
    `position` (fractions of the view)."""
    display.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.Title = title
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    bar.WindowLocation = "Any Location"
    bar.Position = position


grains = XMLPolyDataReader(FileName=[grains_file])
# A sphere of radius 0.5 scaled by 2 r, seen along z and lit flat: each grain's disc (the 2D
# circle glyph of this ParaView has 8 sides only).
disks = Glyph(Input=grains, GlyphType="Sphere")
disks.GlyphType.ThetaResolution = 32
disks.GlyphType.PhiResolution = 16
disks.ScaleArray = ["POINTS", "radius"]
disks.ScaleFactor = 2.0
disks.OrientationArray = ["POINTS", "No orientation array"]
disks.GlyphMode = "All Points"
d = Show(disks, view)
d.Ambient, d.Diffuse = 1.0, 0.0
ColorBy(d, ("POINTS", "velocity", "Magnitude"))
vlut = GetColorTransferFunction("velocity")
reversed_preset(vlut, "Blues")  # light where still, dark in the shear band
show_scalar_bar(d, vlut, "|v|", [0.89, 0.55])

# Contacts in front of the discs (above the spheres along z), coloured by fn from pale (weak)
# to dark red (three times the mean and above): the force chains.
contacts = XMLPolyDataReader(FileName=[contacts_file])
lifted = Transform(Input=contacts)
lifted.Transform.Translate = [0, 0, 2]
c = Show(lifted, view)
ColorBy(c, ("CELLS", "fn"))
fn = servermanager.Fetch(contacts).GetCellData().GetArray("fn")
mean_fn = sum(fn.GetValue(k) for k in range(fn.GetNumberOfTuples())) / max(1, fn.GetNumberOfTuples())
flut = GetColorTransferFunction("fn")
reversed_preset(flut, "Reds")
flut.RescaleTransferFunction(0.0, 3 * mean_fn)
c.LineWidth = 3.0
show_scalar_bar(c, flut, "fn", [0.89, 0.1])

view.CameraPosition = [0, 0, 100]
view.CameraFocalPoint = [0, 0, 0]
view.CameraViewUp = [0, 1, 0]
view.CameraParallelProjection = 1
view.ResetCamera()
Render(view)
SaveScreenshot(png, view)  # (an ImageResolution makes this build reopen the display, and fail)
print("wrote", png)
