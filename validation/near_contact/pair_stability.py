#!/usr/bin/env python3
"""Figures of a two-sphere near-contact run (lbmix run output) for the pair-stability checks.

Usage: pair_stability.py RUN_DIR [--json FILE]
Reads the series of the two spheres (/series/sphere_<id>, ids 0 and 1) of RUN_DIR/run.h5 (the radii from the spheres
snapshot) and prints/writes, with n the unit vector from sphere 0 to sphere 1, w = n.(u1 - u0) the
relative normal velocity (< 0 approaching) and s the surface gap:
  approach_speed            max(-w) over the run
  max_separating_speed      max(w) over the run (0 if they never separate)
  separating_over_approach  their ratio (the issue's bound: <= 0.2)
  min_gap_over_a, final_gap_over_a   gaps over the smaller radius
  final_speed_over_approach |w| at the end over the approach speed
  reversals                 sign changes of w while s < 0.1 a (the explicit instability flips it every step)
"""
import argparse
import json
import os

import h5py
import numpy as np


def figures(run_dir):
    with h5py.File(os.path.join(run_dir, "run.h5"), "r") as f:
        # the series are named by the spheres' ids (sphere_<id>, zero-padded; the width is the writer's)
        names = sorted(k for k in f["/series"].keys() if k.startswith("sphere_"))
        cols = f[f"/series/{names[0]}"].attrs["columns"]
        cols = (cols.decode() if isinstance(cols, bytes) else str(cols)).split(",")
        c = {k: i for i, k in enumerate(cols)}
        s0, s1 = f[f"/series/{names[0]}"][...], f[f"/series/{names[1]}"][...]
        first = sorted(f["/spheres"].keys(), key=int)[0]
        radius = f[f"/spheres/{first}/radius"][...]
    x0, x1 = s0[:, [c["x"], c["y"], c["z"]]], s1[:, [c["x"], c["y"], c["z"]]]
    u0, u1 = s0[:, [c["ux"], c["uy"], c["uz"]]], s1[:, [c["ux"], c["uy"], c["uz"]]]
    r = x1 - x0
    d = np.linalg.norm(r, axis=1)
    n = r / d[:, None]
    w = np.einsum("ij,ij->i", n, u1 - u0)
    a = float(min(radius[0], radius[1]))
    gap = d - float(radius[0] + radius[1])
    approach = float(max(-w.min(), 0.0))
    separating = float(max(w.max(), 0.0))
    near = gap < 0.1 * a
    wn = w[near]
    reversals = int(np.sum(np.sign(wn[1:]) * np.sign(wn[:-1]) < 0)) if wn.size > 1 else 0
    return {
        "approach_speed": approach,
        "max_separating_speed": separating,
        "separating_over_approach": separating / approach if approach > 0 else 0.0,
        "min_gap_over_a": float(gap.min() / a),
        "final_gap_over_a": float(gap[-1] / a),
        "final_speed_over_approach": float(abs(w[-1]) / approach) if approach > 0 else 0.0,
        "reversals": reversals,
        "steps": int(s0[-1, c["step"]]),
    }


def main():
    p = argparse.ArgumentParser()
    p.add_argument("run_dir")
    p.add_argument("--json")
    o = p.parse_args()
    fig = figures(o.run_dir)
    for k, v in fig.items():
        print(f"{k:28s} {v:.6g}")
    if o.json:
        with open(o.json, "w") as f:
            json.dump(fig, f, indent=1)


if __name__ == "__main__":
    main()
