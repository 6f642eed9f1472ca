"""The joint bar of a railfe run in ParaView, as a screenshot (issue 16).

Opens the run's frames at the joint bar's von Mises peak (`MISES:max(JOINTBAR)` in
summary.json): `<job>_peaks.pvd` at the peak's time, the frame railfe wrote at that very
history sample; with `frames` as third argument, or without peak frames, `<job>.pvd` at
its frame nearest the peak (the last frame without a peak). Warps by `U` at true scale
(the wheel travels, the track deflects), thresholds the joint bar by its cell array `PART`
(the id `JOINTBAR` has in the .pvd's comment) and colours it by `MISES`. With the beams'
solids (`railfe run --beam-profiles`: `<job>_profiles.pvd`, `<job>_peaks_profiles.pvd`)
the bar, the rails and the sleepers are drawn as their sections; without them, as lines
at their axes. The wheel's rim and the ballast are drawn for context.

    xvfb-run -a pvpython validation/paraview/joint_bar.py out/jointed_rail_2d joint_bar.png [frames]

(ParaView 5.11, Debian's `paraview` and `python3-paraview`; `xvfb-run` from `xvfb`.)
"""

import json
import os
import re
import sys
import xml.etree.ElementTree as ET

from paraview.simple import (
    ColorBy,
    GetActiveViewOrCreate,
    GetScalarBar,
    GetAnimationScene,
    GetColorTransferFunction,
    PVDReader,
    Render,
    SaveScreenshot,
    Show,
    Text,
    Threshold,
    WarpByVector,
)


def main_pvd(out_dir):
    """The run's own collection: `<job>.pvd` (not its _envelope, _profiles, ... ones)."""
    suffixes = ("_envelope.pvd", "_profiles.pvd", "_peaks.pvd", "_modes.pvd")
    names = [n for n in os.listdir(out_dir) if n.endswith(".pvd") and not n.endswith(suffixes)]
    if len(names) != 1:
        sys.exit(f"expected one <job>.pvd in {out_dir}, found {names}")
    return os.path.join(out_dir, names[0])


def part_ids(pvd):
    """{part name: id} from the .pvd's comment `cell array PART: 0 = RAILS, 1 = ...`."""
    text = open(pvd).read()
    m = re.search(r"cell array PART: (.*?) -->", text)
    if not m:
        sys.exit(f"{pvd} names no parts (a run of railfe before issue 16?)")
    return {name: int(i) for i, name in re.findall(r"(\d+) = ([^,]+)", m.group(1))}


def frame_times(pvd):
    return sorted(float(d.get("timestep")) for d in ET.parse(pvd).getroot().iter("DataSet"))


def peak_time(out_dir, column):
    """The time of `column`'s maximum in summary.json, or None."""
    try:
        summary = json.load(open(os.path.join(out_dir, "summary.json")))
    except OSError:
        return None
    for c in summary.get("history", []):
        if c.get("name") == column and c.get("time_of_max") is not None:
            return c["time_of_max"]
    return None


def part(source, part_id):
    """The cells of one part (PART between its id and itself)."""
    t = Threshold(Input=source)
    t.Scalars = ["CELLS", "PART"]
    t.LowerThreshold = part_id
    t.UpperThreshold = part_id
    return t


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else "out/jointed_rail_2d"
    png = sys.argv[2] if len(sys.argv) > 2 else "joint_bar.png"
    use_frames = len(sys.argv) > 3 and sys.argv[3] == "frames"
    pvd = main_pvd(out_dir)
    ids = part_ids(pvd)
    if "JOINTBAR" not in ids:
        sys.exit(f"no part JOINTBAR in {pvd}: {sorted(ids)}")
    peak = peak_time(out_dir, "MISES:max(JOINTBAR)")
    peaks_pvd = pvd[: -len(".pvd")] + "_peaks.pvd"
    if peak is not None and os.path.exists(peaks_pvd) and not use_frames:
        # Any peak frame at this time is the state of that history sample.
        pvd, time, which = peaks_pvd, peak, "the peak frame"
    else:
        times = frame_times(pvd)
        time = min(times, key=lambda t: abs(t - peak)) if peak is not None else times[-1]
        which = "the field frame nearest the peak" if peak is not None else "the last frame"

    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [1400, 700]
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.OrientationAxesVisibility = 1
    frames = WarpByVector(Input=PVDReader(FileName=pvd))
    frames.Vectors = ["POINTS", "U"]
    profiles_pvd = pvd[: -len(".pvd")] + "_profiles.pvd"
    profiles = None
    if os.path.exists(profiles_pvd):
        profiles = WarpByVector(Input=PVDReader(FileName=profiles_pvd))
        profiles.Vectors = ["POINTS", "U"]
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = time

    grey = [0.55, 0.55, 0.6]
    for name, colour, opacity in [("BALLAST", [0.8, 0.72, 0.55], 1.0)]:
        if name in ids:
            d = Show(part(frames, ids[name]), view)
            d.DiffuseColor = colour
            d.AmbientColor = colour
            d.Opacity = opacity
    for name in [n for n in ids if n.startswith("RIM-")]:
        d = Show(part(frames, ids[name]), view)
        d.DiffuseColor = [0.1, 0.1, 0.1]
        d.AmbientColor = [0.1, 0.1, 0.1]
        d.LineWidth = 3.0
    drawn = profiles if profiles is not None else frames
    for name in ["RAILS", "SLEEPERS"]:
        if name in ids:
            d = Show(part(drawn, ids[name]), view)
            d.DiffuseColor = grey
            d.AmbientColor = grey
            d.Opacity = 0.35 if name == "RAILS" else 1.0
            d.LineWidth = 2.0
    bar = part(drawn, ids["JOINTBAR"])
    d = Show(bar, view)
    ColorBy(d, ("CELLS", "MISES"))
    d.RescaleTransferFunctionToDataRange(True, False)
    d.SetScalarBarVisibility(view, True)
    d.LineWidth = 6.0
    lut = GetColorTransferFunction("MISES")
    lut.ApplyPreset("Jet", True)
    scalar_bar = GetScalarBar(lut, view)
    scalar_bar.Title = "MISES (Pa)"
    scalar_bar.ComponentTitle = ""
    scalar_bar.TitleColor = [0.0, 0.0, 0.0]
    scalar_bar.LabelColor = [0.0, 0.0, 0.0]
    scalar_bar.WindowLocation = "Upper Right Corner"

    what = "section solids (--beam-profiles)" if profiles is not None else "beam axes"
    label = Text(
        Text=f"joint bar (PART {ids['JOINTBAR']} = JOINTBAR): von Mises at t = {time:.6f} s, {which}"
        + (f" (MISES:max(JOINTBAR) peaks at {peak:.6f} s)" if peak is not None else "")
        + f"\n{what}, deformation at true scale"
    )
    t = Show(label, view)
    t.FontSize = 14
    t.Color = [0.0, 0.0, 0.0]
    t.WindowLocation = "Upper Left Corner"

    # Look at the joint from the front, a little above and to the side: the sleepers
    # (their length out of the plane) stay below the rail, the wheel above it.
    Render(view)
    (x0, x1, y0, y1, z0, z1) = bar.GetDataInformation().GetBounds()
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    span = max(x1 - x0, 0.5)
    view.CameraFocalPoint = [cx, cy + 0.15 * span, 0.0]
    view.CameraPosition = [cx + 0.8 * span, cy + 1.2 * span, 5.0 * span]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelProjection = 0
    Render(view)
    SaveScreenshot(png, view, ImageResolution=[1400, 700])
    print(f"wrote {png}: {pvd} at t = {time} s ({which}), joint bar PART {ids['JOINTBAR']}, {what}")


main()
