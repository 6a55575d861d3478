# Opens an `lbmix run` output as a ParaView user does (File > Open: paraview.simple.OpenDataFile,
# the default reader for .xdmf) and checks what the README's output section promises:
#   - slice_<axis>.xdmf and fluid.xdmf: the fluid velocity is one 3-component array on every cell,
#     at every output time, with the times in steps; the slice equals the 3-D field on its plane
#     (so the [z][y][x] order of both is read right);
#   - spheres.xdmf: the spheres as points with radius, id, type and motion, at the right positions
#     and times;
#   - Glyph (Sphere, scale array radius, scale factor 2, all points) draws every sphere at its true
#     radius (checked on the glyphs' bounds);
# and renders slice + spheres at two times into PNGs.
#
# Run with: xvfb-run -a -s "-screen 0 1280x1024x24" pvbatch check_paraview.py OUTDIR PNGDIR
# The expected values are those of validation/paraview/tiny_case.toml.
import math
import os
import sys

from paraview import servermanager
from paraview import simple as pv

EXPECT = {
    "spheres_times": [0, 10, 20, 30, 40],
    "slice_times": [0, 20, 40],
    "fluid_times": [0, 20, 40],
    "size": (24, 16, 20),  # nodes along x, y, z
    "slice_y": 8,
    # id -> (initial position, radius, type, motion code)
    "spheres": {
        0: ((6.0, 8.0, 10.0), 3.0, 1, 0),
        1: ((16.0, 8.0, 6.0), 2.0, 2, 1),
        2: ((16.0, 8.0, 14.0), 2.5, 3, 2),
    },
}

failures = []


def check(cond, what):
    print(("ok    " if cond else "FAIL  ") + what)
    if not cond:
        failures.append(what)


def leaves(obj):
    """The datasets of a (possibly composite) data object."""
    if obj is None:
        return []
    if obj.IsA("vtkCompositeDataSet"):
        out = []
        it = obj.NewIterator()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            out.append(it.GetCurrentDataObject())
            it.GoToNextItem()
        return out
    return [obj]


def fetch(reader, t):
    """The reader's one dataset at time t, deep-copied (in a builtin session Fetch may share the
    reader's buffers, which its next update reuses)."""
    reader.UpdatePipeline(t)
    data = leaves(servermanager.Fetch(reader))
    check(len(data) == 1, f"{reader_name(reader)} at t = {t}: one dataset (got {len(data)})")
    copy = data[0].NewInstance()
    copy.DeepCopy(data[0])
    return copy


def reader_name(reader):
    return reader.GetXMLName()


def open_collection(outdir, name, expected_times):
    path = os.path.join(outdir, name + ".xdmf")
    check(os.path.isfile(path), f"{name}.xdmf exists")
    reader = pv.OpenDataFile(path)
    check(reader is not None, f"{name}.xdmf opens with the default reader")
    if reader is None:
        return None
    reader.UpdatePipelineInformation()
    times = [float(t) for t in reader.TimestepValues]
    print(f"      {name}.xdmf: reader {reader_name(reader)}, times {times}")
    check(times == [float(t) for t in expected_times], f"{name}.xdmf times {times} == {expected_times}")
    return reader


def velocity_array(ds, where):
    arr = ds.GetCellData().GetArray("velocity")
    check(arr is not None, f"{where}: cell array 'velocity' present")
    if arr is None:
        return None
    check(arr.GetNumberOfComponents() == 3,
          f"{where}: velocity has 3 components (got {arr.GetNumberOfComponents()})")
    check(arr.GetNumberOfTuples() == ds.GetNumberOfCells(),
          f"{where}: velocity on every cell ({arr.GetNumberOfTuples()} of {ds.GetNumberOfCells()})")
    return arr


def main():
    outdir, pngdir = sys.argv[1], sys.argv[2]
    os.makedirs(pngdir, exist_ok=True)
    nx, ny, nz = EXPECT["size"]
    jy = EXPECT["slice_y"]

    # --- 3-D fields -----------------------------------------------------------------------------
    fluid = open_collection(outdir, "fluid", EXPECT["fluid_times"])
    field_at = {}
    for t in EXPECT["fluid_times"]:
        ds = fetch(fluid, t)
        check(ds.GetNumberOfCells() == nx * ny * nz,
              f"fluid at t = {t}: {nx}x{ny}x{nz} cells (got {ds.GetNumberOfCells()})")
        b = ds.GetBounds()
        check(all(abs(a - e) < 1e-9 for a, e in zip(b, (-0.5, nx - 0.5, -0.5, ny - 0.5, -0.5, nz - 0.5))),
              f"fluid at t = {t}: bounds {b} are the walls' planes -1/2 .. n - 1/2")
        v = velocity_array(ds, f"fluid at t = {t}")
        check(ds.GetCellData().GetArray("density") is not None, f"fluid at t = {t}: density present")
        if v is not None:
            field_at[t] = (ds, v)
    # At rest at t = 0; driven in +x by the body force later (mean u_x > 0, larger than |u_z|).
    if 0 in field_at:
        _, v = field_at[0]
        check(max(abs(x) for c in range(3) for x in v.GetRange(c)) < 1e-12, "fluid at t = 0: at rest")
    last = EXPECT["fluid_times"][-1]
    if last in field_at:
        _, v = field_at[last]
        n = v.GetNumberOfTuples()
        mean_ux = sum(v.GetComponent(i, 0) for i in range(n)) / n
        mean_abs_uz = sum(abs(v.GetComponent(i, 2)) for i in range(n)) / n
        check(mean_ux > 0 and mean_ux > mean_abs_uz,
              f"fluid at t = {last}: flow along +x (mean u_x {mean_ux:.3g} > mean |u_z| {mean_abs_uz:.3g})")

    # --- the slice ------------------------------------------------------------------------------
    sl = open_collection(outdir, "slice_y", EXPECT["slice_times"])
    for t in EXPECT["slice_times"]:
        ds = fetch(sl, t)
        check(ds.GetNumberOfCells() == nx * nz,
              f"slice_y at t = {t}: {nx}x{nz} cells (got {ds.GetNumberOfCells()})")
        b = ds.GetBounds()
        check(abs(b[2] - (jy - 0.5)) < 1e-9 and abs(b[3] - (jy + 0.5)) < 1e-9,
              f"slice_y at t = {t}: the cell layer around y = {jy} (bounds {b[2]} .. {b[3]})")
        v = velocity_array(ds, f"slice_y at t = {t}")
        if v is None or t not in field_at:
            continue
        fds, fv = field_at[t]
        worst = 0.0
        for k in range(nz):
            for i in range(nx):
                cs = ds.ComputeCellId([i, 0, k])
                cf = fds.ComputeCellId([i, jy, k])
                for c in range(3):
                    worst = max(worst, abs(v.GetComponent(cs, c) - fv.GetComponent(cf, c)))
        check(worst == 0.0, f"slice_y at t = {t} equals the 3-D field on y = {jy} (max difference {worst})")

    # --- spheres --------------------------------------------------------------------------------
    sp = open_collection(outdir, "spheres", EXPECT["spheres_times"])
    for t in EXPECT["spheres_times"]:
        ds = fetch(sp, t)
        n = len(EXPECT["spheres"])
        check(ds.GetNumberOfPoints() == n, f"spheres at t = {t}: {n} points (got {ds.GetNumberOfPoints()})")
        pd = ds.GetPointData()
        arrays = {name: pd.GetArray(name) for name in ("radius", "id", "type", "motion", "velocity",
                                                       "angular_velocity", "ib_force", "ib_torque",
                                                       "lubrication_force")}
        for name, arr in arrays.items():
            check(arr is not None, f"spheres at t = {t}: point array '{name}'")
        if any(a is None for a in arrays.values()):
            continue
        for name in ("velocity", "angular_velocity", "ib_force", "ib_torque", "lubrication_force"):
            check(arrays[name].GetNumberOfComponents() == 3, f"spheres at t = {t}: '{name}' has 3 components")
        for p in range(ds.GetNumberOfPoints()):
            sid = int(arrays["id"].GetTuple1(p))
            pos0, radius, typ, motion = EXPECT["spheres"][sid]
            check(arrays["radius"].GetTuple1(p) == radius and int(arrays["type"].GetTuple1(p)) == typ and
                  int(arrays["motion"].GetTuple1(p)) == motion,
                  f"spheres at t = {t}: id {sid} radius {arrays['radius'].GetTuple1(p)} type "
                  f"{int(arrays['type'].GetTuple1(p))} motion {int(arrays['motion'].GetTuple1(p))}")
            x = ds.GetPoint(p)
            if t == 0:
                check(all(abs(a - b) < 1e-12 for a, b in zip(x, pos0)), f"spheres at t = 0: id {sid} at {x}")
            if motion == 2:  # driven at (0.01, 0, 0)
                want = (pos0[0] + 0.01 * t, pos0[1], pos0[2])
                check(all(abs(a - b) < 1e-9 for a, b in zip(x, want)),
                      f"spheres at t = {t}: the driven sphere at {x}, prescribed {want}")

    # --- the other XDMF reader File > Open offers ("XDMF Reader", Xdmf2) loads the same ---------
    for name, times, array in (("spheres", EXPECT["spheres_times"], "velocity"),
                               ("slice_y", EXPECT["slice_times"], "velocity"),
                               ("fluid", EXPECT["fluid_times"], "velocity")):
        r = pv.XDMFReader(FileNames=[os.path.join(outdir, name + ".xdmf")])
        r.UpdatePipelineInformation()
        got = [float(t) for t in r.TimestepValues]
        check(got == [float(t) for t in times], f"{name}.xdmf with XDMFReader: times {got}")
        ds = fetch(r, times[-1])
        a = ds.GetPointData().GetArray(array) or ds.GetCellData().GetArray(array)
        check(a is not None and a.GetNumberOfComponents() == 3,
              f"{name}.xdmf with XDMFReader: '{array}' has 3 components")
        pv.Delete(r)

    # --- Glyphs at true radius ------------------------------------------------------------------
    glyph = pv.Glyph(Input=sp, GlyphType="Sphere")
    glyph.ScaleArray = ["POINTS", "radius"]
    glyph.ScaleFactor = 2.0  # the Sphere glyph has radius 0.5: scale = diameter
    glyph.OrientationArray = ["POINTS", "No orientation array"]
    glyph.GlyphMode = "All Points"
    glyph.GlyphType.ThetaResolution = 32
    glyph.GlyphType.PhiResolution = 32
    glyph.UpdatePipeline(0.0)
    gds = leaves(servermanager.Fetch(glyph))[0]
    b = gds.GetBounds()
    spheres = EXPECT["spheres"].values()
    want = (min(p[0] - r for p, r, _, _ in spheres), max(p[0] + r for p, r, _, _ in spheres),
            min(p[1] - r for p, r, _, _ in spheres), max(p[1] + r for p, r, _, _ in spheres),
            min(p[2] - r for p, r, _, _ in spheres), max(p[2] + r for p, r, _, _ in spheres))
    check(all(abs(a - e) < 0.01 for a, e in zip(b, want)),
          f"Glyph (Sphere, radius x 2, all points) bounds at t = 0 {tuple(round(x, 3) for x in b)} "
          f"== true spheres' {want}")

    # --- render slice + spheres at two times -----------------------------------------------------
    view = pv.CreateView("RenderView")
    view.ViewSize = [1000, 800]
    view.OrientationAxesVisibility = 1
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    sd = pv.Show(sl, view)
    sd.SetRepresentationType("Surface")
    pv.ColorBy(sd, ("CELLS", "velocity", "Magnitude"))
    lut = pv.GetColorTransferFunction("velocity")
    sd.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "velocity magnitude [dx/dt]"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    label = pv.Text()
    ld = pv.Show(label, view)
    ld.Color = [0, 0, 0]
    ld.WindowLocation = "Upper Center"
    gd = pv.Show(glyph, view)
    gd.ColorArrayName = ["POINTS", ""]
    gd.DiffuseColor = [0.85, 0.85, 0.85]
    gd.AmbientColor = [0.85, 0.85, 0.85]
    outline = pv.Outline(Input=fluid)
    od = pv.Show(outline, view)
    od.ColorArrayName = ["POINTS", ""]
    od.DiffuseColor = [0, 0, 0]
    od.AmbientColor = [0, 0, 0]
    view.CameraPosition = [nx / 2, -60.0, nz / 2]
    view.CameraFocalPoint = [nx / 2, ny / 2, nz / 2]
    view.CameraViewUp = [0, 0, 1]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = 13
    for t in (EXPECT["slice_times"][1], EXPECT["slice_times"][-1]):
        view.ViewTime = t
        label.Text = (f"slice_y.xdmf (Surface, velocity magnitude) + spheres.xdmf (Glyph Sphere, radius x 2), "
                      f"step {t:g}")
        sl.UpdatePipeline(t)
        lut.RescaleTransferFunction(*sl.CellData["velocity"].GetRange(-1))
        png = os.path.join(pngdir, f"slice_spheres_t{t}.png")
        pv.SaveScreenshot(png, view, ImageResolution=[1000, 800])
        check(os.path.isfile(png) and os.path.getsize(png) > 10000, f"rendered {png}")

    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
    print("all ParaView checks passed")


main()
