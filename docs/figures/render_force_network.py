"""Render a gmdem result's bond force network with ParaView, offscreen (docs/figures/force-network.png).

    xvfb-run -a pvbatch docs/figures/render_force_network.py RESULT.xdmf OUT.png [SNAPSHOT_INDEX]

`make figures` runs it on the paper's 1-layer Type IV (schemas/examples/paper-tensile-1layer.json, whose
snapshot is at 6 % D6693 strain, as the paper's Fig. 8). The intact bonds are drawn as lines coloured by
bond_normal_force_N (tension positive), seen from above; broken bonds are left out. Debian's ParaView renders
through X, hence xvfb-run where there is no display; pvbatch alone reads data without one.
"""

import sys

from paraview import simple

xdmf, png = sys.argv[1], sys.argv[2]
index = int(sys.argv[3]) if len(sys.argv) > 3 else 0

reader = simple.Xdmf3ReaderT(FileName=[xdmf])
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues) or [0.0]
time = times[min(index, len(times) - 1)]

# Only the bonds grid has cell data bond_broken: the threshold keeps its intact bonds and drops the particles.
bonds = simple.Threshold(Input=reader, Scalars=["CELLS", "bond_broken"])
bonds.LowerThreshold, bonds.UpperThreshold = 0, 0
bonds.UpdatePipeline(time)
low, high = bonds.CellData["bond_normal_force_N"].GetRange()
span = max(abs(low), abs(high)) or 1.0

view = simple.CreateView("RenderView")
view.ViewSize = [1800, 560]
view.ViewTime = time
view.OrientationAxesVisibility = 0
view.Background = [1, 1, 1]
if hasattr(view, "UseColorPaletteForBackground"):
    view.UseColorPaletteForBackground = 0

shown = simple.Show(bonds, view)
shown.Representation = "Surface"
shown.LineWidth = 1.2
simple.ColorBy(shown, ("CELLS", "bond_normal_force_N"))
lut = simple.GetColorTransferFunction("bond_normal_force_N")
lut.ApplyPreset("Cool to Warm", True)
lut.RescaleTransferFunction(-span, span)
bar = simple.GetScalarBar(lut, view)
bar.Title = "bond normal force (N) (tension > 0)"
bar.ComponentTitle = ""
bar.TitleColor = bar.LabelColor = [0, 0, 0]
bar.Orientation = "Horizontal"
bar.WindowLocation = "Lower Center"
bar.ScalarBarLength = 0.4
shown.SetScalarBarVisibility(view, True)

# Seen from above (+z), the specimen filling the width, room below it for the colour bar (after a first
# render, which would reset the camera).
simple.Render(view)
x0, x1, y0, y1, _, _ = bonds.GetDataInformation().GetBounds()
cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
aspect = view.ViewSize[0] / view.ViewSize[1]
below = 0.3  # of the half height, for the colour bar
scale = max(0.5 * (x1 - x0) / aspect * 1.04, 0.5 * (y1 - y0) * 1.04 / (1 - below))
view.CameraParallelProjection = 1
view.CameraFocalPoint = [cx, cy - below * scale, 0]
view.CameraPosition = [cx, cy - below * scale, 1]
view.CameraViewUp = [0, 1, 0]
view.CameraParallelScale = scale
simple.Render(view)
simple.SaveScreenshot(png, view, ImageResolution=view.ViewSize)
print(f"{png}: t = {time:.6g} s of {times}, bond normal force {low:.4g} .. {high:.4g} N")
