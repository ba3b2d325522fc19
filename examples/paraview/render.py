"""Renders a dibble results file in ParaView: particles as spheres scaled by their radius and
coloured by speed, mesh bodies (jaws, cups, tools) coloured by their contact pressure.

    xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" pvbatch examples/paraview/render.py \
        OUT/results.xdmf picture.png [--time T] [--summary]

Without a display pvbatch aborts when it renders: run it under xvfb-run (Debian's xvfb), with
-noreset (without it Xvfb resets when pvbatch's first connection closes, and about every other
run then aborts with "bad X server connection"). With
--summary it also prints what ParaView's XDMF3 reader read, as JSON (the test of issue #20 checks
it against the HDF5 file). Works with Debian 12's ParaView 5.11.
"""
import json
import sys

from paraview.simple import (ColorBy, ExtractBlock, GetActiveViewOrCreate, GetColorTransferFunction, GetScalarBar, Glyph,
                             ResetCamera, SaveScreenshot, Show, Xdmf3ReaderT)


def blocks(reader):
    """The file's top-level grids as ParaView's XDMF3 reader gives them: Block0, Block1, ... in the
    file's order (particles, bonds, mesh_BODY..., broken_bonds; the reader drops the names), each
    with its point and cell counts and array names."""
    from paraview import servermanager as sm
    data = sm.Fetch(reader)
    out = []
    for i in range(data.GetNumberOfBlocks()):
        ds = data.GetBlock(i)
        if ds is None:
            continue
        pd, cd = ds.GetPointData(), ds.GetCellData()
        out.append({
            "selector": "/Root/Block%d" % i,
            "points": ds.GetNumberOfPoints(),
            "cells": ds.GetNumberOfCells(),
            "point_arrays": sorted(pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays())),
            "cell_arrays": sorted(cd.GetArrayName(k) for k in range(cd.GetNumberOfArrays())),
            "bounds": list(ds.GetBounds()) if ds.GetNumberOfPoints() else None,
            "pressure_max": cd.GetArray("pressure").GetRange()[1] if cd.GetArray("pressure") else None,
        })
    return out


def label(bar, title):
    """A scalar bar readable on the white background."""
    bar.Title = title
    bar.ComponentTitle = ""
    bar.TitleColor = [0, 0, 0]
    bar.LabelColor = [0, 0, 0]


def main(argv):
    args = [a for a in argv if not a.startswith("--")]
    if len(args) < 2:
        sys.exit("usage: pvbatch render.py RESULTS.xdmf PICTURE.png [--time T] [--summary]")
    xdmf, png = args[0], args[1]
    at = None
    if "--time" in argv:
        at = float(argv[argv.index("--time") + 1])
        args = [a for a in args if a != argv[argv.index("--time") + 1]]
    reader = Xdmf3ReaderT(FileName=[xdmf])  # the temporal reader keeps each grid a block
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    t = times[-1] if at is None else min(times, key=lambda x: abs(x - at))
    reader.UpdatePipeline(t)
    found = blocks(reader)

    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [1200, 900]
    view.ViewTime = t
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass

    particles_shown = None
    for b in found:
        if "radius" in b["point_arrays"]:  # the particles: spheres of their radius, coloured by speed
            spheres = Glyph(Input=ExtractBlock(Input=reader, Selectors=[b["selector"]]), GlyphType="Sphere")
            spheres.ScaleArray = ["POINTS", "radius"]
            spheres.ScaleFactor = 2.0  # the sphere source has radius 0.5: diameter 2 r
            spheres.GlyphMode = "All Points"
            spheres.GlyphType.ThetaResolution = 12
            spheres.GlyphType.PhiResolution = 12
            shown = particles_shown = Show(spheres, view)
            ColorBy(shown, ("POINTS", "velocity", "Magnitude"))
            shown.RescaleTransferFunctionToDataRange(True, False)
            shown.SetScalarBarVisibility(view, True)
            label(GetScalarBar(GetColorTransferFunction("velocity"), view), "particle speed [m/s]")
            GetColorTransferFunction("velocity").ApplyPreset("Viridis (matplotlib)", True)
        elif "pressure" in b["cell_arrays"]:  # a mesh body: its contact pressure map
            surface = Show(ExtractBlock(Input=reader, Selectors=[b["selector"]]), view)
            ColorBy(surface, ("CELLS", "pressure"))
            surface.RescaleTransferFunctionToDataRange(True, False)
            surface.SetScalarBarVisibility(view, True)
            label(GetScalarBar(GetColorTransferFunction("pressure"), view), "contact pressure [Pa]")
            GetColorTransferFunction("pressure").ApplyPreset("Cool to Warm", True)
    # Soil see-through where a body carries a load under its surface (jaws in the soil).
    if any((b["pressure_max"] or 0) > 0 for b in found) and particles_shown:
        particles_shown.Opacity = 0.35
    # One pressure scale for all bodies (each Show rescales the shared colour map to its own block).
    pmax = max([b["pressure_max"] or 0.0 for b in found] + [0.0])
    if any(b["pressure_max"] is not None for b in found):
        GetColorTransferFunction("pressure").RescaleTransferFunction(0.0, pmax if pmax > 0 else 1.0)
    summary = {"times": times, "time": t, "blocks": found}
    # From the side and above, z up (dibble's gravity is -z).
    view.CameraPosition = [1.0, -1.6, 0.9]
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    # Framed on the soil (with a margin) when there are particles, else on everything.
    soil = [b["bounds"] for b in found if "radius" in b["point_arrays"] and b["bounds"]]
    if soil:
        lo, hi = soil[0][0::2], soil[0][1::2]
        pad = [0.4 * (h - l) + 1e-3 for l, h in zip(lo, hi)]
        view.ResetCamera([lo[0] - pad[0], hi[0] + pad[0], lo[1] - pad[1], hi[1] + pad[1], lo[2] - pad[2], hi[2] + 2 * pad[2]])
    else:
        ResetCamera(view)
    SaveScreenshot(png, view, ImageResolution=[1200, 900])
    if "--summary" in argv:
        print("DIBBLE_SUMMARY " + json.dumps(summary))


if __name__ == "__main__":
    main(sys.argv[1:])
