#!/usr/bin/env python3
"""Force against gap of driven spheres approaching a wall or each other (lbmix run output), against
the exact creeping-flow solutions, before and after a near-contact correction.

Usage:
  approach.py RUN [RUN ...] [--box-correction SMALL BIG] [--k K] [--csv FILE] [--json FILE] [--label TEXT]
  approach.py --extract RUN_DIR DATA.csv     (the force-gap series of a run, as a small CSV)
RUN: an lbmix run output folder, or a CSV written by --extract (data/ holds those of the README).

A run with one sphere is a wall approach (floor z = -1/2), with two an equal pair approaching along z
(make_case.py writes both). lambda = F/(6 pi mu a U) with U the speed of each sphere, a its
hydrodynamic radius (from the run), mu = nu (rho_f = 1, nu from the run's tau); exact: Brenner's
rigid-plane series (wall) or free-surface series at h = a + s/2 (pair), see
validation/reference/near_contact_resistance.py.
Columns, at the target gaps s/a = 2 ... 0.03:
  resolved   the IB force alone (what the grid gives: "before", no lubrication)
  recorded   the IB force plus the lubrication force the run recorded (its configured model)
  paper      the IB force plus Eq. 4 (s0 = 0.2 a, s1 = 2e-4 a), computed here
  exact      the IB force plus the exact-solution correction, computed here: resolved +
             6 pi mu a* [lambda(s) - lambda(sqrt(max(s - eps, 0)^2 + delta^2))] with the constants
             of particles/near_contact.hpp (DEFAULT below).
Averaging: the IB force of a sphere moving across the grid oscillates by ~1 % with the period of one
lattice spacing of travel; each value is the mean over +-1/2 spacing of travel where the gap exceeds
2 spacings, and over +-s/4 below (the force changes too fast there for a longer window).
Box correction (--box-correction SMALL BIG): subtract the confinement of a finite box measured at
tau = 1 in the same geometry scaled with a: Delta(s/a) = lambda_SMALL - lambda_BIG (resolved parts).
"""
import argparse
import json
import math
import os
import re
import sys

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "reference"))
from near_contact_resistance import brenner_free_surface, brenner_wall  # noqa: E402

GAPS = [2.0, 1.5, 1.0, 0.75, 0.5, 0.4, 0.3, 0.2, 0.15, 0.1, 0.075, 0.05]


def exact_lambda(geometry, s_over_a):
    if geometry == "wall":
        return brenner_wall(1.0 + s_over_a)[0]
    return brenner_free_surface(1.0 + 0.5 * s_over_a)[0]


_TABLES = {}


def squeeze(geometry, s, a):
    """lambda of the squeeze mode at absolute gap s (equal spheres: the free-surface series), from a
    table of the smooth remainder lambda - 1/x in x = ln(s/a*) (cubic accuracy ~1e-7, for the fits)."""
    if geometry not in _TABLES:
        xs = np.linspace(math.log(1e-5), math.log(20.0), 3001)
        astar = 1.0 if geometry == "wall" else 0.5
        f = [exact_lambda(geometry, math.exp(x) * astar) - 1.0 / math.exp(x) for x in xs]
        _TABLES[geometry] = (xs, np.array(f), astar)
    xs, f, astar = _TABLES[geometry]
    xi = max(s / a / astar, 1e-5)
    return float(np.interp(math.log(xi), xs, f)) + 1.0 / xi


def load(path):
    if path.endswith(".csv"):
        return load_csv(path)
    run_dir = path
    with h5py.File(os.path.join(run_dir, "run.h5"), "r") as f:
        config = f.attrs["config"]
        config = config.decode() if isinstance(config, bytes) else str(config)
        names = sorted(k for k in f["/series"].keys() if k.startswith("sphere_"))
        series = [f[f"/series/{k}"][...] for k in names]
        cols = f[f"/series/{names[0]}"].attrs["columns"]
        cols = (cols.decode() if isinstance(cols, bytes) else str(cols)).split(",")
        first = sorted(f["/spheres"].keys(), key=int)[0]
        radius = float(f[f"/spheres/{first}/radius"][0])
    tau = float(re.search(r"^tau\s*=\s*([0-9.eE+-]+)", config, re.M).group(1))
    size = re.search(r"^size\s*=\s*\[([^]]*)\]", config, re.M).group(1)
    c = {k: i for i, k in enumerate(cols)}
    nu = (tau - 0.5) / 3.0
    s0 = series[0]
    if len(series) == 1:
        geometry = "wall"
        gap = s0[:, c["z"]] - radius + 0.5
        U = abs(s0[1, c["uz"]])
        f_ib = s0[:, c["fz"]]
        f_lub = s0[:, c["flz"]]
    else:
        geometry = "pair"
        s1 = series[1]
        gap = s1[:, c["z"]] - s0[:, c["z"]] - 2 * radius
        U = abs(s0[1, c["uz"]])
        # The lower sphere moves up (+z) and is pushed down; average the two (equal by symmetry).
        f_ib = 0.5 * (s1[:, c["fz"]] - s0[:, c["fz"]])
        f_lub = 0.5 * (s1[:, c["flz"]] - s0[:, c["flz"]])
    norm = 6 * math.pi * nu * radius * U
    ok = s0[:, c["step"]] > 0
    return {
        "geometry": geometry,
        "a": radius,
        "nu": nu,
        "tau": tau,
        "U": U,
        "Re": 2 * radius * U / nu,
        "box": "x".join(x.strip().split(".")[0] for x in size.split(",")),
        "step": s0[ok, c["step"]],
        "gap": gap[ok],
        "resolved": f_ib[ok] / norm,
        "recorded": (f_ib[ok] + f_lub[ok]) / norm,
    }


def load_csv(path):
    meta = {}
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("# meta "):
                k, v = line[7:].strip().split("=", 1)
                meta[k] = v
            elif line.startswith("#") or line.startswith("step"):
                continue
            else:
                rows.append([float(x) for x in line.split(",")])
    d = np.array(rows)
    run = {k: (meta[k] if k in ("geometry", "box") else float(meta[k])) for k in meta}
    run.update({"step": d[:, 0], "gap": d[:, 1], "resolved": d[:, 2], "recorded": d[:, 3]})
    return run


def extract(run_dir, out):
    run = load(run_dir)
    with open(out, "w") as f:
        f.write(f"# Force against gap of driven spheres, extracted from {os.path.basename(os.path.normpath(run_dir))}/run.h5\n")
        f.write("# by validation/near_contact/approach.py --extract. lambda = F/(6 pi mu a U); gap_dx the surface gap\n")
        f.write("# (to the floor z = -1/2, or between the spheres); resolved: IB force; recorded: IB + lubrication of\n")
        f.write("# the run's model.\n")
        for k in ("geometry", "a", "tau", "nu", "U", "Re", "box"):
            f.write(f"# meta {k}={run[k]}\n")
        f.write("step,gap_dx,lambda_resolved,lambda_recorded\n")
        for i in range(len(run["gap"])):
            f.write(f"{int(run['step'][i])},{run['gap'][i]:.8g},{run['resolved'][i]:.8g},{run['recorded'][i]:.8g}\n")


def at_gap(run, s_over_a, key):
    a, gap = run["a"], run["gap"]
    s = s_over_a * a
    half = 0.5 if s > 2.0 else 0.25 * s
    m = np.abs(gap - s) <= half
    if m.sum() < 2 or gap.min() > s - 0.5 * half or gap.max() < s + 0.5 * half:
        return float("nan")
    # A straight line through the window, evaluated at s (the mean would be biased where lambda curves).
    p = np.polyfit(gap[m] - s, run[key][m], 1)
    return float(p[1])


# The exact model's constants (particles/near_contact.hpp; fitted by figures.py):
# delta = sqrt(a dx) (d0 + d1 l), eps = sqrt(a dx) (e0 + e1 l), l = sqrt(nu dt)/dx; eps separate for walls
# and pairs.
DEFAULT = {"d0": 0.0374, "d1": 0.690, "ew0": 0.0196, "ew1": 0.0045, "ep0": 0.123, "ep1": -0.257}


def delta_eps(run, p):
    l = math.sqrt(run["nu"])
    delta = max(0.0, p["d0"] + p["d1"] * l) * math.sqrt(run["a"])  # abar = a (equal radii, or a wall)
    # eps scales like delta, with sqrt(abar dx) (the held-out a = 8, nu = 0.003 pair showed it).
    if run["geometry"] == "wall":
        eps = max(0.0, p["ew0"] + p["ew1"] * l) * math.sqrt(run["a"])
    else:
        eps = max(0.0, p["ep0"] + p["ep1"] * l) * math.sqrt(run["a"])
    return delta, eps


def correction(run, s, model, p=None):
    """Lubrication force over 6 pi mu a U for the model at gap s (absolute)."""
    a = run["a"]
    astar = a if run["geometry"] == "wall" else 0.5 * a
    w_over_u = 1.0 if run["geometry"] == "wall" else 2.0  # relative normal speed over U
    if model == "paper":
        s0, s1 = 0.2 * a, 2e-4 * a
        if s > s0:
            return 0.0
        return astar * astar * (1 / max(s, s1) - 1 / s0) * w_over_u / a
    delta, eps = delta_eps(run, p or DEFAULT)
    if s >= 10 * delta + 40 * eps:
        return 0.0
    st = max(s, 2e-4 * a)
    op = max(st - eps, 0.0)
    dl = squeeze(run["geometry"], st, a) - squeeze(run["geometry"], math.sqrt(op * op + delta * delta), a)
    # c = 6 pi mu a* dl; F = c w; lambda units: a* dl w/(a U); for both geometries a* w/(a U) = 1.
    return astar * dl * w_over_u / a


def table(run, p, box=None):
    rows = []
    for g in GAPS:
        s = g * run["a"]
        ex = exact_lambda(run["geometry"], g)
        res = at_gap(run, g, "resolved")
        rec = at_gap(run, g, "recorded")
        d_box = 0.0
        if box is not None:
            small, big = box
            d_box = at_gap(small, g, "resolved") - at_gap(big, g, "resolved")
        res_c = res - d_box
        rows.append(
            {
                "gap_over_a": g,
                "gap_dx": s,
                "lambda_exact": ex,
                "box_correction": d_box,
                "resolved": res_c / ex,
                "recorded": (rec - d_box) / ex,
                "paper": (res_c + correction(run, s, "paper")) / ex,
                "exact": (res_c + correction(run, s, "exact", p)) / ex,
            }
        )
    return rows


def main():
    p = argparse.ArgumentParser()
    p.add_argument("runs", nargs="*")
    p.add_argument("--extract", nargs=2, metavar=("RUN_DIR", "CSV"))
    p.add_argument("--box-correction", nargs=2, metavar=("SMALL", "BIG"))
    p.add_argument("--params", help="exact-model constants d0,d1,ew0,ew1,ep0,ep1 (default: DEFAULT)")
    p.add_argument("--csv")
    p.add_argument("--json")
    p.add_argument("--label", default="")
    o = p.parse_args()
    if o.extract:
        extract(*o.extract)
        return
    box = [load(d) for d in o.box_correction] if o.box_correction else None
    out = {}
    for d in o.runs:
        run = load(d)
        prm = dict(zip(DEFAULT, map(float, o.params.split(",")))) if o.params else DEFAULT
        rows = table(run, prm, box)
        print(f"# {d}: {run['geometry']}, a = {run['a']}, tau = {run['tau']:.6g}, Re = {run['Re']:.3g}"
              + (", box-corrected" if box else ""))
        print(f"{'s/a':>6} {'s/dx':>6} {'exact':>8} {'box':>7} {'resolved':>9} {'recorded':>9} {'paper':>7} {'exact(d)':>8}")
        for r in rows:
            print(f"{r['gap_over_a']:6.3f} {r['gap_dx']:6.3f} {r['lambda_exact']:8.3f} {r['box_correction']:7.4f} "
                  f"{r['resolved']:9.4f} {r['recorded']:9.4f} {r['paper']:7.4f} {r['exact']:8.4f}")
        dev = {k: max(abs(r[k] - 1) for r in rows if not math.isnan(r[k])) for k in ("resolved", "recorded", "paper", "exact")}
        print("max |ratio - 1| over 2a..0.03a: " + ", ".join(f"{k} {v:.4f}" for k, v in dev.items()))
        out[d] = {"run": {k: run[k] for k in ("geometry", "a", "tau", "Re")}, "rows": rows, "max_dev": dev}
        if o.csv:
            new = not os.path.exists(o.csv)
            with open(o.csv, "a") as f:
                if new:
                    f.write("label,geometry,a,tau,Re,gap_over_a,gap_dx,lambda_exact,box_correction,"
                            "ratio_resolved,ratio_recorded,ratio_paper,ratio_exact\n")
                for r in rows:
                    f.write(f"{o.label},{run['geometry']},{run['a']:g},{run['tau']:.6g},{run['Re']:.3g},{r['gap_over_a']:g},"
                            f"{r['gap_dx']:.4g},{r['lambda_exact']:.6g},{r['box_correction']:.5g},{r['resolved']:.5f},"
                            f"{r['recorded']:.5f},{r['paper']:.5f},{r['exact']:.5f}\n")
    if o.json:
        # Worst |ratio - 1| over all runs given: over 2a..0.05a ("_all") and over the near-contact
        # range 0.5a..0.05a ("_near", where the correction acts and a coarse box matters least).
        flat = {}
        for v in out.values():
            for k in ("resolved", "recorded", "paper", "exact"):
                for tag, lim in (("all", 2.0), ("near", 0.5)):
                    vals = [abs(r[k] - 1) for r in v["rows"] if r["gap_over_a"] <= lim and not math.isnan(r[k])]
                    key = f"max_dev_{k}_{tag}"
                    flat[key] = max([flat.get(key, 0.0)] + vals)
        with open(o.json, "w") as f:
            json.dump(flat, f, indent=1)


if __name__ == "__main__":
    main()
