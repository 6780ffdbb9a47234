"""Draw a run's c = 0.5 interface with ParaView (run with pvpython, not the venv).

    pvpython scripts/paraview_isosurface.py RUN_DIR [--time T_PLUS] [--out FILE.png]

Reads ``RUN_DIR/figures/colour_grid.xdmf`` (written by ``python -m parsph
post``), takes the snapshot nearest T_PLUS (default: the last), contours the
colour at 0.5 (a surface in 3D, a line in 2D), prints its area (3D) or length
(2D) and the number of points, and saves a ParaView state that opens the same
pipeline in the GUI (RUN_DIR/figures/paraview_isosurface.pvsm: File > Load
State). With a display (DISPLAY set) it also saves a picture (default
RUN_DIR/figures/paraview_isosurface.png); Debian's ParaView renders only on a
display.
"""
import argparse
import os

from paraview.simple import (
    Contour,
    GetActiveViewOrCreate,
    IntegrateVariables,
    ResetCamera,
    SaveScreenshot,
    SaveState,
    Show,
    Xdmf3ReaderS,
    servermanager,
)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run_dir")
    ap.add_argument("--time", type=float, default=None, help="t+ of the snapshot (nearest)")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    path = os.path.join(args.run_dir, "figures", "colour_grid.xdmf")
    reader = Xdmf3ReaderS(FileName=[path])
    reader.UpdatePipelineInformation()
    tv = reader.TimestepValues
    times = list(tv) if hasattr(tv, "__len__") else [tv]
    t = times[-1] if args.time is None else min(times, key=lambda x: abs(x - args.time))
    contour = Contour(Input=reader, ContourBy=["POINTS", "colour"], Isosurfaces=[0.5])
    contour.UpdatePipeline(t)
    integral = IntegrateVariables(Input=contour)
    integral.UpdatePipeline(t)
    data = servermanager.Fetch(integral)
    cells = data.GetCellData()
    size = cells.GetArray("Area") or cells.GetArray("Length")
    surface = servermanager.Fetch(contour)
    print(f"t+ {t:.4g}: contour c = 0.5 with {surface.GetNumberOfPoints()} points, "
          f"{size.GetName().lower()} {size.GetValue(0):.6g}")
    state = os.path.join(args.run_dir, "figures", "paraview_isosurface.pvsm")
    SaveState(state)
    print(f"ParaView state: {state}")
    if not os.environ.get("DISPLAY"):
        print("no DISPLAY: no picture (open the state in the ParaView GUI)")
        return
    view = GetActiveViewOrCreate("RenderView")
    view.ViewTime = t
    Show(contour, view)
    ResetCamera(view)
    out = args.out or os.path.join(args.run_dir, "figures", "paraview_isosurface.png")
    SaveScreenshot(out, view, ImageResolution=[800, 600])
    print(f"picture: {out}")


if __name__ == "__main__":
    main()
