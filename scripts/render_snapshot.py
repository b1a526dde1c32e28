"""Renders one snapshot of a run record to a PNG, headless, with ParaView.

    pvbatch scripts/render_snapshot.py RUN.xdmf OUT.png [--snapshot N] [--colour speed|body]

RUN.xdmf is written by dem::io::write_xdmf beside the RunRecord's HDF5 file. Each sphere is a
point; a Glyph filter draws it as a sphere of its own radius, coloured by speed (default) or by
body. --snapshot counts from 0; the default, -1, is the last snapshot.

Debian's ParaView (apt-get install paraview python3-paraview) renders through X only: without a
display, run it as `xvfb-run -a pvbatch ...` (package xvfb).
"""
import argparse
import sys

from paraview.simple import (  # ParaView's own Python package, on pvbatch's path
    ColorBy,
    GetActiveViewOrCreate,
    GetColorTransferFunction,
    Glyph,
    Render,
    ResetCamera,
    SaveScreenshot,
    Show,
    XDMFReader,
)


def main(argv):
    parser = argparse.ArgumentParser(description="Render a run record snapshot to a PNG.")
    parser.add_argument("xdmf")
    parser.add_argument("png")
    parser.add_argument("--snapshot", type=int, default=-1)
    parser.add_argument("--colour", choices=["speed", "body"], default="speed")
    parser.add_argument("--size", type=int, default=1000, help="image width and height in pixels")
    args = parser.parse_args(argv)

    # The XDMF (2) reader makes a vertex cell per point; the Xdmf3 readers would give bare points.
    reader = XDMFReader(FileNames=[args.xdmf])
    reader.PointArrayStatus = ["radius", "speed", "body"]
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    time = times[args.snapshot]

    glyph = Glyph(Input=reader, GlyphType="Sphere")
    glyph.ScaleArray = ["POINTS", "radius"]
    glyph.ScaleFactor = 2.0  # the sphere source has unit diameter: 2 r
    glyph.GlyphMode = "All Points"  # every sphere, not a sample of them
    glyph.GlyphType.ThetaResolution = 16
    glyph.GlyphType.PhiResolution = 16

    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [args.size, args.size]
    view.ViewTime = time
    view.OrientationAxesVisibility = 0
    display = Show(glyph, view)
    ColorBy(display, ("POINTS", args.colour))
    display.RescaleTransferFunctionToDataRange(True, False)
    display.SetScalarBarVisibility(view, True)
    GetColorTransferFunction(args.colour).ApplyPreset("Viridis (matplotlib)", True)

    # Looking slightly down at the bed, z up (the kernel's gravity points along -z).
    view.CameraPosition = [0.1, -0.12, 0.08]
    view.CameraFocalPoint = [0, 0, 0.01]
    view.CameraViewUp = [0, 0, 1]
    ResetCamera(view)
    Render(view)
    SaveScreenshot(args.png, view, ImageResolution=[args.size, args.size])
    print(f"{args.png}: snapshot {args.snapshot % len(times)} of {len(times)} (t = {time:g} s), "
          f"coloured by {args.colour}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
