#!/usr/bin/env python3
"""Force against gap of driven spheres approaching a wall or each other (lbmix run output), against
the exact creeping-flow solutions, before and after a near-contact correction.

Usage:
  approach.py RUN_DIR [RUN_DIR ...] [--box-correction SMALL_RUN BIG_RUN] [--delta D] [--csv FILE]
              [--json FILE] [--label TEXT]

A run with one sphere is a wall approach (floor z = -1/2), with two an equal pair approaching along z
(make_case.py writes both). lambda = F/(6 pi mu a U) with U the speed of each sphere, a its
hydrodynamic radius (from the run), mu = nu (rho_f = 1, nu from the run's tau); exact: Brenner's
rigid-plane series (wall) or free-surface series at h = a + s/2 (pair), see
validation/reference/near_contact_resistance.py.
Columns, at the target gaps s/a = 2 ... 0.03:
  resolved   the IB force alone (what the grid gives: "before", no lubrication)
  recorded   the IB force plus the lubrication force the run recorded (its configured model)
  paper      the IB force plus Eq. 4 (s0 = 0.2 a, s1 = 2e-4 a), computed here
  exact      the IB force plus the exact-solution correction with unresolved gap delta, computed here
             (resolved + 6 pi mu a* [lambda(s) - lambda(sqrt(s^2 + delta^2))]).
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


def squeeze(geometry, s, a):
    """lambda of the squeeze mode at absolute gap s (equal spheres: the free-surface series)."""
    return exact_lambda(geometry, s / a)


def load(run_dir):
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
        "gap": gap[ok],
        "resolved": f_ib[ok] / norm,
        "recorded": (f_ib[ok] + f_lub[ok]) / norm,
    }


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


def correction(run, s, model, delta=None):
    """Lubrication force over 6 pi mu a U for the model at gap s (absolute)."""
    a = run["a"]
    astar = a if run["geometry"] == "wall" else 0.5 * a
    w_over_u = 1.0 if run["geometry"] == "wall" else 2.0  # relative normal speed over U
    if model == "paper":
        s0, s1 = 0.2 * a, 2e-4 * a
        if s > s0:
            return 0.0
        return astar * astar * (1 / max(s, s1) - 1 / s0) * w_over_u / a
    st = max(s, 2e-4 * a)
    if s >= 10 * delta:
        return 0.0
    dl = squeeze(run["geometry"], st, a) - squeeze(run["geometry"], math.sqrt(st * st + delta * delta), a)
    # c = 6 pi mu a* dl; F = c w; lambda units: a* dl w/(a U); for both geometries a* w/(a U) = 1.
    return astar * dl * w_over_u / a


def table(run, delta, box=None):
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
                "exact": (res_c + correction(run, s, "exact", delta)) / ex,
            }
        )
    return rows


def main():
    p = argparse.ArgumentParser()
    p.add_argument("runs", nargs="+")
    p.add_argument("--box-correction", nargs=2, metavar=("SMALL", "BIG"))
    p.add_argument("--delta", type=float, default=0.74)
    p.add_argument("--csv")
    p.add_argument("--json")
    p.add_argument("--label", default="")
    o = p.parse_args()
    box = [load(d) for d in o.box_correction] if o.box_correction else None
    out = {}
    for d in o.runs:
        run = load(d)
        rows = table(run, o.delta, box)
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
        flat = {}
        for d, v in out.items():
            for k, x in v["max_dev"].items():
                flat[f"max_dev_{k}"] = max(flat.get(f"max_dev_{k}", 0.0), x)
        with open(o.json, "w") as f:
            json.dump(flat, f, indent=1)


if __name__ == "__main__":
    main()
