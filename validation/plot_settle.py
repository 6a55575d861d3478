#!/usr/bin/env python3
"""Plots u(t) and gap(t) of `lbmix settle --json` results against ten Cate et al. (2002).

Usage: /usr/bin/python3 validation/plot_settle.py OUT.png settle_E1.json [settle_E2.json ...]
Experimental references: the Table 2 maximum velocity of each case (dashed line) and the digitised
points of validation/reference/ten_cate_2002_points.csv (E1 and E3; no E2/E4 points are available).
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
D = 0.015  # sphere diameter [m]


def read_csv(name):
    with open(os.path.join(HERE, "reference", name)) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def interp(xs, ys, x):
    """Linear interpolation in a sorted series (clamped at the ends)."""
    if x <= xs[0]:
        return ys[0]
    for k in range(1, len(xs)):
        if xs[k] >= x:
            w = (x - xs[k - 1]) / (xs[k] - xs[k - 1])
            return ys[k - 1] + w * (ys[k] - ys[k - 1])
    return ys[-1]


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    points = read_csv("ten_cate_2002_points.csv")
    cases = {r["case"]: r for r in read_csv("ten_cate_2002_cases.csv")}
    fig, (ax_u, ax_g) = plt.subplots(1, 2, figsize=(11, 4.2))
    colours = {"E1": "C0", "E2": "C1", "E3": "C2", "E4": "C3"}
    for path in argv[2:]:
        with open(path) as f:
            r = json.load(f)
        c = r["case"]
        col = colours.get(c, "k")
        label = f"{c} sim, d = {r['diameter_cells']:.0f} cells (u_max err {100 * r['u_max_rel_error']:.1f} %)"
        ax_u.plot(r["t_s"], r["u_m_s"], color=col, label=label)
        ax_g.plot(r["t_s"], [g / D for g in r["gap_m"]], color=col, label=f"{c} sim")
        ax_u.axhline(float(cases[c]["u_max_m_s"]), color=col, ls="--", lw=0.8)
        exp = [p for p in points if p["case"] == c]
        tu = [(float(p["t_s"]), float(p["u_m_s"])) for p in exp if p["u_m_s"]]
        tg = [(float(p["t_s"]), float(p["gap_over_d"])) for p in exp if p["gap_over_d"]]
        if tu:
            ax_u.plot(*zip(*tu), "o", color=col, mfc="none", label=f"{c} experiment (digitised)")
            # Deviation of the simulated u at the digitised times (linear interpolation).
            for t, u_exp in tu:
                u_sim = interp(r["t_s"], r["u_m_s"], t)
                print(f"{c} t = {t:5.2f} s  u_exp = {u_exp:.4f}  u_sim = {u_sim:.4f}  "
                      f"deviation {100 * (u_sim / u_exp - 1):+6.1f} %")
        if tg:
            ax_g.plot(*zip(*tg), "o", color=col, mfc="none", label=f"{c} experiment (digitised)")
    ax_u.set_xlabel("t [s]")
    ax_u.set_ylabel("settling velocity u [m/s]")
    ax_u.set_title("u(t); dashed: ten Cate Table 2 u_max")
    ax_g.set_xlabel("t [s]")
    ax_g.set_ylabel("gap / d")
    ax_g.set_yscale("log")
    ax_g.set_ylim(1e-3, 10)
    ax_g.set_title("gap between sphere and floor")
    ax_u.legend(fontsize=7)
    ax_g.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(argv[1], dpi=120)
    print("wrote", argv[1])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
