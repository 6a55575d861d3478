#!/usr/bin/env python3
"""Writes an `lbmix run` case for the near-contact force measurements (validation/near_contact).

Two geometries, both quasi-steady creeping approaches of DRIVEN spheres (prescribed velocity, so
the resolved IB force does not depend on the lubrication model; the lubrication force is recorded
beside it):
  wall: one sphere moving at U along -z towards the floor (z walls, x and y periodic);
  pair: two equal spheres moving at +-U along z towards each other (fully periodic box).
Usage: make_case.py GEOMETRY A NU U_OR_RE OUT.toml [--box LX LZ] [--input-radius AG]
  [--start-gap G] [--end-gap G] [--lubrication MODEL] [--every N]
A: hydrodynamic radius [dx]; NU: lattice viscosity; U_OR_RE: 're=0.2' gives U = Re nu/(2A),
otherwise the speed U itself [dx/dt]. Gaps in units of A (surface to wall, or surface to surface).
The input radius a_g defaults to the calibrated values in CALIBRATED (lbmix calibrate --no-check).
"""
import argparse
import math

# a_g for hydrodynamic radius A at lattice viscosity nu, from `lbmix calibrate --radius A --nu NU
# --no-check` (Sangani-Acrivos drag in a periodic box 4A; see README of this folder).
CALIBRATED = {
    (6, "0.166667"): 5.6693891674163401,
    (8, "0.166667"): 7.6884029821248108,
    (6, "0.003"): 5.549,
    (8, "0.003"): 7.5774,
    (6, "0.0333333"): 5.5782202361132338,  # tau = 0.6
    (6, "0.0166667"): 5.565732340701377,  # tau = 0.55
    (4, "0.166667"): 3.6409130110586241,
}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("geometry", choices=["wall", "pair"])
    p.add_argument("a", type=float)
    p.add_argument("nu", help="lattice viscosity, or tau=T")
    p.add_argument("speed")
    p.add_argument("out")
    p.add_argument("--box", nargs=2, type=int, metavar=("LX", "LZ"))
    p.add_argument("--input-radius", type=float)
    p.add_argument("--start-gap", type=float, default=3.2)
    p.add_argument("--end-gap", type=float, default=0.03)
    p.add_argument("--lubrication", default=None)
    p.add_argument("--every", type=int, default=0)
    p.add_argument("--set", action="append", default=[], help="extra 'section.key = value' lines")
    o = p.parse_args()
    a = o.a
    o.nu = (float(o.nu[4:]) - 0.5) / 3 if o.nu.startswith("tau=") else float(o.nu)
    U = float(o.speed[3:]) * o.nu / (2 * a) if o.speed.startswith("re=") else float(o.speed)
    ag = o.input_radius or CALIBRATED.get((int(a), f"{o.nu:.6g}"))
    if ag is None:
        raise SystemExit(f"no calibrated input radius for a = {a}, nu = {o.nu}; pass --input-radius")
    tau = 3 * o.nu + 0.5
    travel = (o.start_gap - o.end_gap) * a
    if o.geometry == "wall":
        lx, lz = o.box or (int(round(10 * a)), int(round(16 * a)))
        steps = int(travel / U)
        z0 = -0.5 + a + o.start_gap * a
        spheres = [((lx - 1) / 2, (lx - 1) / 2, z0, -U)]
        faces = 'z_minus = "wall"\nz_plus = "wall"\n'
    else:
        lx, lz = o.box or (int(round(10 * a)), int(round(32 * a)))
        steps = int(travel / (2 * U))
        zc = (lz - 1) / 2
        h = a + 0.5 * o.start_gap * a
        spheres = [((lx - 1) / 2, (lx - 1) / 2, zc - h, U), ((lx - 1) / 2, (lx - 1) / 2, zc + h, -U)]
        faces = ""
    every = o.every or max(1, steps // 400)
    re = 2 * a * U / o.nu
    lines = [
        f"# near-contact measurement: {o.geometry}, a = {a}, a_g = {ag:.6f}, nu = {o.nu:.6g} (tau = {tau:.6f}),",
        f"# U = {U:.6g} (Re = 2aU/nu = {re:.3g}), gap {o.start_gap}a -> {o.end_gap}a, box {lx} x {lx} x {lz}.",
        "# Written by validation/near_contact/make_case.py.",
        "[domain]",
        f"size = [{lx}, {lx}, {lz}]",
        "[boundaries]",
        faces.rstrip("\n") if faces else "# fully periodic",
        "[fluid]",
        f"tau = {tau:.12g}",
        "[particles]",
    ]
    if o.lubrication:
        lines.append(f'lubrication_model = "{o.lubrication}"')
    extra = {}
    for s in o.set:
        k, v = s.split("=", 1)
        extra.setdefault(k.strip().split(".")[0], []).append((k.strip().split(".", 1)[1], v.strip()))
    for k, v in extra.pop("particles", []):
        lines.append(f"{k} = {v}")
    for sec, kv in extra.items():
        lines.append(f"[{sec}]")
        lines += [f"{k} = {v}" for k, v in kv]
    for x, y, z, uz in spheres:
        lines += [
            "[[spheres]]",
            f"position = [{x}, {y}, {z:.10g}]",
            f"radius = {a}",
            f"input_radius = {ag:.10g}",
            'motion = "driven"',
            f"velocity = [0.0, 0.0, {uz:.10g}]",
        ]
    lines += [
        "[run]",
        f"steps = {steps}",
        f"output_interval = {every}",
        "slice_interval = 0",
        "progress_interval_s = 60.0",
    ]
    with open(o.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"{o.out}: {lx}x{lx}x{lz} = {lx*lx*lz} cells, {steps} steps, U = {U:.4g}, Re = {re:.3g}")


if __name__ == "__main__":
    main()
