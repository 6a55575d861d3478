#!/usr/bin/env python3
"""Draws the IB markers of the tank's pitched-blade turbine from the top and from the side.

Usage: plot_impeller.py MARKERS.csv [--out PREFIX] [--spacing S]
MARKERS.csv is the output of impeller_markers (columns x, y, z, area, part, surface; body frame,
lattice spacings, +z up, origin at the impeller centre). Writes PREFIX_top.png and PREFIX_side.png
(PREFIX defaults to the CSV path without .csv).

Colours: blade pressure faces (the faces that advance into the fluid; for a down-pumping impeller
they face forward and down) red, suction faces blue, blade edges and tips black, hub grey, shaft
green. Markers are drawn far to near, so that nearer surfaces hide farther ones.
Top view: seen from +z, x to the right, y up (the shaft, seen end-on, is the green circle); the arrow is the sense of rotation, Omega = -Omega e_z, clockwise seen from the top (Derksen
2012, Fig. 1). Side view: seen from -y (looking along +y), x to the right, z up; the blades on the
y axis are seen end-on and show the 45 degree pitch, the nearer one (at -y) moves towards -x.
Needs numpy and matplotlib (Debian: /usr/bin/python3 with python3-numpy, python3-matplotlib).
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import FancyArrowPatch  # noqa: E402

COLOURS = {
    "blade_pressure_face": "tab:red",
    "blade_suction_face": "tab:blue",
    "blade_leading_edge": "black",
    "blade_trailing_edge": "black",
    "blade_tip": "black",
    "hub_side": "0.55",
    "hub_bottom": "0.75",
    "hub_top": "0.35",
    "shaft_side": "tab:green",
}
LEGEND = [("blade pressure face", "tab:red"), ("blade suction face", "tab:blue"),
          ("blade edges and tips", "black"), ("hub side", "0.55"), ("hub top", "0.35"),
          ("hub bottom", "0.75"), ("shaft side", "tab:green")]
DPI = 130


def draw(ax, a, b, depth, surface, spacing):
    """Markers at (a, b), drawn in order of decreasing depth (far first), dots about 1.3 marker
    spacings wide on screen so that a surface reads as filled and hides what lies behind it."""
    order = np.argsort(-depth, kind="stable")
    px_per_unit = abs(ax.transData.transform((1.0, 0.0))[0] - ax.transData.transform((0.0, 0.0))[0])
    diameter_pt = max(0.3, 1.3 * spacing * px_per_unit * 72.0 / DPI)
    ax.scatter(a[order], b[order], s=diameter_pt ** 2, c=[COLOURS[s] for s in surface[order]], lw=0,
               rasterized=True)
    for label, c in LEGEND:
        ax.scatter([], [], s=25, c=c, label=label)


def arrow(ax, start, end, **kw):
    ax.add_patch(FancyArrowPatch(posA=start, posB=end, arrowstyle="-|>", mutation_scale=22, lw=2, color="k", **kw))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv")
    p.add_argument("--out", help="output prefix (default: the CSV path without .csv)")
    p.add_argument("--spacing", type=float, default=0.7, help="marker spacing, for the dot size")
    args = p.parse_args()
    d = np.genfromtxt(args.csv, delimiter=",", names=True, dtype=None, encoding=None)
    prefix = args.out or os.path.splitext(args.csv)[0]
    x, y, z, surface = d["x"], d["y"], d["z"], d["surface"]
    R = np.max(np.hypot(x, y)[surface != "shaft_side"])
    hub = surface == "hub_side"
    hub_r = np.max(np.hypot(x[hub], y[hub]))
    hub_top = z[surface == "hub_top"].max()

    # Top view (seen from +z: the highest markers are nearest).
    fig, ax = plt.subplots(figsize=(7, 7))
    ax.set_aspect("equal")
    ax.set_xlim(-1.3 * R, 1.3 * R)
    ax.set_ylim(-1.3 * R, 1.3 * R)
    draw(ax, x, y, -z, surface, args.spacing)
    arrow(ax, (-0.35 * R, 1.15 * R), (1.15 * R, -0.35 * R), connectionstyle="arc3,rad=-0.45")
    ax.text(0.62 * R, 0.95 * R, "rotation\n" + r"$\Omega = -\Omega\,\mathbf{e}_z$" + "\n(clockwise)", ha="left")
    ax.set_xlabel("x [lattice spacings]")
    ax.set_ylabel("y [lattice spacings]")
    ax.set_title(f"impeller markers seen from the top ({len(d)} markers)")
    ax.legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    fig.savefig(prefix + "_top.png", dpi=DPI)
    plt.close(fig)

    # Side view (seen from -y: the markers with the smallest y are nearest).
    zmax = z.max()
    zmin = z.min()
    fig, ax = plt.subplots(figsize=(6.5, 8))
    ax.set_aspect("equal")
    ax.set_xlim(-1.25 * R, 1.25 * R)
    ax.set_ylim(zmin - 0.55 * R, zmax + 0.1 * R)
    draw(ax, x, z, y, surface, args.spacing)
    # The blade at -y (nearest the viewer) moves towards -x: Omega x r = (y, -x, 0) with y < 0.
    bh = z[surface == "blade_leading_edge"].max()
    arrow(ax, (1.05 * R, bh + 0.6 * hub_r), (0.45 * R, bh + 0.6 * hub_r))
    ax.text(0.75 * R, bh + 0.85 * hub_r, "the blade at -y moves\nthis way: leading edge\nup, red face forward\nand down",
            ha="center", va="bottom", fontsize=8)
    arrow(ax, (0.55 * R, zmin - 0.08 * R), (0.55 * R, zmin - 0.45 * R))
    arrow(ax, (-0.55 * R, zmin - 0.08 * R), (-0.55 * R, zmin - 0.45 * R))
    ax.text(0.0, zmin - 0.3 * R, "pumped\ndownward", ha="center", va="center", fontsize=9)
    ax.axhline(zmax, color="k", lw=0.8)
    ax.text(1.2 * R, zmax, "lid (shaft top)", ha="right", va="bottom", fontsize=8)
    ax.set_xlabel("x [lattice spacings]")
    ax.set_ylabel("z [lattice spacings] (0: impeller centre)")
    ax.set_title(f"impeller markers seen from the side (from -y); hub top at z = {hub_top:.3g}")
    ax.legend(loc="center left", fontsize=7)
    fig.tight_layout()
    fig.savefig(prefix + "_side.png", dpi=DPI)
    plt.close(fig)
    print("wrote", prefix + "_top.png", prefix + "_side.png")


if __name__ == "__main__":
    main()
