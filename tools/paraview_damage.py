"""ParaView script: a pdimpact run folder's damage as a picture (docs/PARAVIEW.md).

    pvpython tools/paraview_damage.py RUN_DIR [--out damage-3d.png] [--layers 0:1] [--exaggerate 5]
                                              [--view below|above|oblique] [--time T] [--gaussian]
    paraview --script=tools/paraview_damage.py          (in the GUI: set RUN_DIR in PDIMPACT_RUN)

Opens RUN_DIR/run.pvd (a run with --export-every-us) or RUN_DIR/final.vtu, goes to the last frame (or the
one nearest T seconds), shows each node (a vertex cell) as a point — or a Point Gaussian splat of half a
lattice spacing with --gaussian — coloured by `damage` (0–1, inferno, with a colour bar), the displacement
exaggerated K times (`displacement` warp; the files hold the deformed positions, so K = 1 is the plate as
computed and K = 0 the reference lattice), keeps the layers LO..HI only (`layer`, 0 = bottom face), and
saves a PNG. Without a display, run it under `xvfb-run -a pvpython …` or with an offscreen ParaView.
"""

import argparse
import os
import sys

from paraview import simple as pv  # noqa: E402  (only under pvpython / paraview)

SPACING_M = 5e-4  # the presets' lattice spacing a; the Gaussian splat radius is a / 2


def parse(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", nargs="?", default=os.environ.get("PDIMPACT_RUN"))
    ap.add_argument("--out", default=None, help="PNG to write (default RUN_DIR/damage-3d.png)")
    ap.add_argument("--layers", default=None, help="LO:HI, the layers to keep (0 = bottom face)")
    ap.add_argument("--exaggerate", type=float, default=1.0, help="displacement factor K (1 = as computed)")
    ap.add_argument("--view", choices=["below", "above", "oblique"], default="below")
    ap.add_argument("--time", type=float, default=None, help="simulated time in s (default: the last frame)")
    ap.add_argument("--gaussian", action="store_true", help="Point Gaussian splats instead of points")
    ap.add_argument("--size", default="1600x1000", help="image size WxH in pixels")
    # parse_known_args: inside the ParaView window sys.argv may hold the GUI's own options.
    args, _ = ap.parse_known_args(argv)
    if not args.run_dir:
        ap.error("give RUN_DIR (or set PDIMPACT_RUN)")
    return args


def open_run(run_dir):
    """The run's frames (run.pvd) or its final state (final.vtu)."""
    pvd = os.path.join(run_dir, "run.pvd")
    vtu = os.path.join(run_dir, "final.vtu")
    if os.path.exists(pvd):
        return pv.PVDReader(FileName=pvd)
    if os.path.exists(vtu):
        return pv.XMLUnstructuredGridReader(FileName=[vtu])
    sys.exit(f"error: {run_dir} has neither run.pvd nor final.vtu (was it run with --no-vtu?)")


def go_to_time(reader, wanted):
    """Show the last frame, or the one nearest `wanted` seconds; returns the time shown."""
    times = list(getattr(reader, "TimestepValues", None) or [])
    if not times:
        return None
    t = times[-1] if wanted is None else min(times, key=lambda x: abs(x - wanted))
    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = t
    return t


def keep_layers(source, layers):
    """A Threshold on the point array `layer` (every cell is one node, so its one value decides)."""
    lo, hi = (float(x) for x in layers.split(":"))
    th = pv.Threshold(Input=source)
    th.Scalars = ["POINTS", "layer"]
    if hasattr(th, "LowerThreshold"):  # ParaView ≥ 5.10
        th.LowerThreshold, th.UpperThreshold = lo, hi
        th.ThresholdMethod = "Between"
    else:  # older ParaView
        th.ThresholdRange = [lo, hi]
    return th


def main(argv=None):
    args = parse(sys.argv[1:] if argv is None else argv)
    reader = open_run(args.run_dir)
    shown = go_to_time(reader, args.time)
    data = reader
    if args.exaggerate != 1.0:
        data = pv.WarpByVector(Input=data, Vectors=["POINTS", "displacement"])
        data.ScaleFactor = args.exaggerate - 1.0
    if args.layers:
        data = keep_layers(data, args.layers)

    view = pv.GetActiveViewOrCreate("RenderView")
    width, height = (int(x) for x in args.size.split("x"))
    view.ViewSize = [width, height]
    view.Background = [1.0, 1.0, 1.0]
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    view.OrientationAxesVisibility = 1

    display = pv.Show(data, view)
    if args.gaussian:
        display.SetRepresentationType("Point Gaussian")
        display.GaussianRadius = SPACING_M / 2
        display.ShaderPreset = "Sphere"
    else:
        display.SetRepresentationType("Points")
        display.PointSize = 3.0
        display.RenderPointsAsSpheres = 1
    pv.ColorBy(display, ("POINTS", "damage"))
    lut = pv.GetColorTransferFunction("damage")
    lut.ApplyPreset("Inferno (matplotlib)", True)
    lut.RescaleTransferFunction(0.0, 1.0)
    if hasattr(lut, "AutomaticRescaleRangeMode"):
        lut.AutomaticRescaleRangeMode = "Never"
    display.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "damage"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]

    label = os.path.basename(os.path.normpath(args.run_dir))
    if shown is not None:
        label += f"   t = {shown * 1e6:.1f} µs"
    if args.layers:
        label += f"   layers {args.layers}"
    if args.exaggerate != 1.0:
        label += f"   displacement × {args.exaggerate:g}"
    text = pv.Text(Text=label)
    text_display = pv.Show(text, view)
    text_display.Color = [0.0, 0.0, 0.0]
    text_display.FontSize = 14
    text_display.WindowLocation = "Upper Left Corner"

    # z is the plate normal and the ball comes from +z. "below" looks up at the bottom face (where the
    # laminates split along their fibres; x then points left, as a camera under the plate sees it),
    # "above" down at the impacted face, "oblique" from below and in front, at the bulge.
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraPosition, view.CameraViewUp = {
        "below": ([0.0, 0.0, -0.1], [0.0, 1.0, 0.0]),
        "above": ([0.0, 0.0, 0.1], [0.0, 1.0, 0.0]),
        "oblique": ([0.0, -0.08, -0.05], [0.0, 0.0, 1.0]),
    }[args.view]
    view.ResetCamera()
    pv.GetActiveCamera().Dolly(1.5)  # the plate fills the picture, the colour bar beside it
    pv.Render(view)
    out = args.out or os.path.join(args.run_dir, "damage-3d.png")
    pv.SaveScreenshot(out, view, ImageResolution=[width, height])
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
