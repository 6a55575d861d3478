#!/usr/bin/env python3
"""Tables, fit and figures of the near-contact measurements (README.md of this folder).

Usage: figures.py [--data DIR] [--out DIR] [--k K]
Reads the force-gap series in DIR (default data/, written by approach.py --extract), builds the
measurement sets (wall and equal pair; a = 6 and 8; tau = 1 and nu = 0.003; a = 6 also at tau = 0.6
and 0.55) with their box corrections (SETS below), fits the constants of the exact model
(approach.DEFAULT: delta = sqrt(a dx)(d0 + d1 l), eps = sqrt(a dx)(e0 + e1 l), l = sqrt(nu dt)/dx) by least squares
of ln(lambda_total/lambda_exact) over every set and every gap s <= a, compares simpler forms, and writes:
  lambda_ratios.csv            lambda/lambda_exact at s/a = 2 ... 0.05 for every set: resolved (before),
                               paper (Eq. 4, s0 = 0.2 a), exact model (the code's constants)
  fit.txt                      the fits
  near_contact_lambda_wall.png, near_contact_lambda_pair.png   lambda against gap, log-log, with the
                               exact curve
  near_contact_ratio.png       lambda/lambda_exact against gap for all sets, before and after
"""
import argparse
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import approach  # noqa: E402

# Each set: the measured series, and the box correction as a signed sum of resolved lambdas of
# tau = 1 runs (geometry scaled with a): Delta = sum sign * lambda_resolved(run), subtracted.
# Big-box references: wall_a6_tau1_B2 (16a x 16a x 24a), pair_a6_tau1_P2 (16a x 16a x 40a periodic).
SETS = [
    ("wall a=6 tau=1", "wall_a6_tau1_B2", []),
    ("wall a=8 tau=1", "wall_a8_tau1_B1", [(+1, "wall_a6_tau1_B1"), (-1, "wall_a6_tau1_B2")]),
    ("wall a=6 nu=0.003", "wall_a6_nu003_B0", [(+1, "wall_a6_tau1_B0_re0.36"), (-1, "wall_a6_tau1_B2")]),
    (
        "wall a=8 nu=0.003",
        "wall_a8_nu003_B0",
        [(+1, "wall_a8_tau1_B0_re0.72"), (-1, "wall_a8_tau1_B1"), (+1, "wall_a6_tau1_B1"), (-1, "wall_a6_tau1_B2")],
    ),
    ("pair a=6 tau=1", "pair_a6_tau1_P2", []),
    ("pair a=8 tau=1", "pair_a8_tau1_P0_re0.36", [(+1, "pair_a6_tau1_P0_re0.36"), (-1, "pair_a6_tau1_P2")]),
    ("pair a=6 nu=0.003", "pair_a6_nu003_P0", [(+1, "pair_a6_tau1_P0_re0.36"), (-1, "pair_a6_tau1_P2")]),
    (
        "pair a=8 nu=0.003",
        "pair_a8_nu003_P0",
        [
            (+1, "pair_a8_tau1_P0_re0.72"),
            (-1, "pair_a8_tau1_P0_re0.36"),
            (+1, "pair_a6_tau1_P0_re0.36"),
            (-1, "pair_a6_tau1_P2"),
        ],
    ),
]
EXTRA = [
    ("wall a=6 tau=0.6", "wall_a6_tau0.6_B0", [(+1, "wall_a6_tau1_B0_re0.36"), (-1, "wall_a6_tau1_B2")]),
    ("pair a=6 tau=0.6", "pair_a6_tau0.6_P0", [(+1, "pair_a6_tau1_P0_re0.36"), (-1, "pair_a6_tau1_P2")]),
    ("wall a=6 tau=0.55", "wall_a6_tau0.55_B0", [(+1, "wall_a6_tau1_B0_re0.36"), (-1, "wall_a6_tau1_B2")]),
    ("pair a=6 tau=0.55", "pair_a6_tau0.55_P0", [(+1, "pair_a6_tau1_P0_re0.36"), (-1, "pair_a6_tau1_P2")]),
]
# Held out of the fit (checks of the fitted constants): tau = 0.55 and a = 8 at nu = 0.003.
HELD_OUT = {"wall a=6 tau=0.55", "pair a=6 tau=0.55", "wall a=8 nu=0.003", "pair a=8 nu=0.003"}
GAPS = approach.GAPS


def build(data_dir):
    cache = {}

    def get(name):
        if name not in cache:
            path = os.path.join(data_dir, name + ".csv")
            cache[name] = approach.load(path) if os.path.exists(path) else None
        return cache[name]

    sets = []
    for label, main, corr in SETS + EXTRA:
        run = get(main)
        if run is None or any(get(n) is None for _, n in corr):
            print(f"skipping {label}: missing data")
            continue
        rows = []
        for g in GAPS:
            res = approach.at_gap(run, g, "resolved")
            d_box = sum(sg * approach.at_gap(get(n), g, "resolved") for sg, n in corr)
            rows.append({"g": g, "s": g * run["a"], "exact": approach.exact_lambda(run["geometry"], g),
                         "res": res - d_box, "box": d_box, "rec": approach.at_gap(run, g, "recorded") - d_box})
        sets.append({"label": label, "run": run, "rows": rows, "name": main})
    return sets


def total(st, r, model, p=None):
    if model == "resolved":
        return r["res"]
    return r["res"] + approach.correction(st["run"], r["s"], model, p)


def cost(sets, p):
    c = 0.0
    for st in sets:
        for r in st["rows"]:
            if r["g"] <= 1.0 and not math.isnan(r["res"]):
                c += math.log(max(total(st, r, "exact", p), 1e-9) / r["exact"]) ** 2
    return c


def nelder_mead(f, x0, step=0.1, iters=600):
    """Minimises f from x0 (a small Nelder-Mead: numpy only)."""
    n = len(x0)
    pts = [np.array(x0, float)] + [np.array(x0, float) + step * np.eye(n)[i] for i in range(n)]
    vals = [f(x) for x in pts]
    for _ in range(iters):
        order = np.argsort(vals)
        pts, vals = [pts[i] for i in order], [vals[i] for i in order]
        c = np.mean(pts[:-1], axis=0)
        xr = c + (c - pts[-1])
        fr = f(xr)
        if fr < vals[0]:
            xe = c + 2 * (c - pts[-1])
            fe = f(xe)
            pts[-1], vals[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < vals[-2]:
            pts[-1], vals[-1] = xr, fr
        else:
            xc = c + 0.5 * (pts[-1] - c)
            fc = f(xc)
            if fc < vals[-1]:
                pts[-1], vals[-1] = xc, fc
            else:
                pts = [pts[0] + 0.5 * (x - pts[0]) for x in pts]
                vals = [f(x) for x in pts]
    i = int(np.argmin(vals))
    return pts[i], vals[i]


def max_dev(st, model, p=None):
    return max(abs(total(st, r, model, p) / r["exact"] - 1) for r in st["rows"] if not math.isnan(r["res"]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=os.path.join(HERE, "data"))
    ap.add_argument("--out", default=HERE)
    o = ap.parse_args()
    sets = build(o.data)
    if not sets:
        raise SystemExit("no data")
    keys = list(approach.DEFAULT)
    fit_sets = [st for st in sets if st["label"] not in HELD_OUT]
    forms = {  # name: (free constants, the rest 0)
        "delta = k sqrt(a dx) (1 constant)": ["d0"],
        "delta = sqrt(a dx)(d0 + d1 l) (2 constants)": ["d0", "d1"],
        "delta(l) and eps(l) for walls and pairs (6 constants)": keys,
    }
    lines = ["# Fits of the exact model's constants: least squares of ln(lambda/lambda_exact) at s <= a over the sets",
             "# not held out (" + ", ".join(sorted(HELD_OUT)) + " are checks);",
             "# l = sqrt(nu dt)/dx; worst = max |lambda/lambda_exact - 1| over 2a ... 0.05a, every set", ""]
    # Start: the per-viscosity fits of README.md (delta/sqrt(a) and eps linear in l).
    start = {"d0": 0.063, "d1": 0.61, "ew0": 0.04, "ew1": -0.065, "ep0": 0.12, "ep1": -0.26}
    best = None
    for name, free in forms.items():
        def f(x, free=free):
            p = dict(start, **{k: 0.0 for k in keys if k not in free})
            p.update(dict(zip(free, x)))
            return cost(fit_sets, p)
        x, c = nelder_mead(f, [start[k] for k in free] if len(free) > 1 else [0.3], step=0.05, iters=1500)
        p = {k: 0.0 for k in keys}
        p.update(dict(zip(free, x)))
        devs = [max_dev(st, "exact", p) for st in sets]
        lines.append(f"{name}: " + ", ".join(f"{k} = {p[k]:.4f}" for k in free)
                     + f"; rms ln-ratio {math.sqrt(c / sum(len(st['rows']) for st in fit_sets)):.4f}; worst {max(devs):.4f}")
        lines.append("    " + ", ".join(f"{st['label']}: {d:.3f}" for st, d in zip(sets, devs)))
        best = p
    code = approach.DEFAULT
    lines.append("")
    lines.append("code constants (particles/near_contact.hpp, approach.DEFAULT): "
                 + ", ".join(f"{k} = {code[k]}" for k in keys))
    lines.append("    worst " + ", ".join(f"{st['label']}: {max_dev(st, 'exact', code):.3f}" for st in sets))
    lines.append("paper (Eq. 4) worst " + ", ".join(f"{st['label']}: {max_dev(st, 'paper'):.3f}" for st in sets))
    lines.append("resolved alone worst " + ", ".join(f"{st['label']}: {max_dev(st, 'resolved'):.3f}" for st in sets))
    txt = "\n".join(lines)
    print(txt)
    with open(os.path.join(o.out, "fit.txt"), "w") as f:
        f.write(txt + "\n")

    with open(os.path.join(o.out, "lambda_ratios.csv"), "w") as f:
        f.write("# lambda/lambda_exact of driven spheres approaching a wall or each other (equal pair), box-corrected\n")
        f.write("# (box_correction subtracted, in lambda units); resolved: IB force only (before); paper: + Eq. 4\n")
        f.write("# (s0 = 0.2 a, s1 = 2e-4 a); exact: + the exact-solution correction with the code's constants\n")
        f.write("# (particles/near_contact.hpp). Written by figures.py.\n")
        f.write("set,data,a,tau,Re,gap_over_a,gap_dx,lambda_exact,box_correction,resolved,paper,exact\n")
        for st in sets:
            run = st["run"]
            for r in st["rows"]:
                f.write(f"{st['label']},{st['name']},{run['a']:g},{run['tau']:.6g},{run['Re']:.3g},{r['g']:g},{r['s']:.4g},"
                        f"{r['exact']:.6g},{r['box']:.5f},{r['res'] / r['exact']:.4f},{total(st, r, 'paper') / r['exact']:.4f},"
                        f"{total(st, r, 'exact', code) / r['exact']:.4f}\n")

    # Markdown tables (README.md): lambda/lambda_exact per set, before and after.
    with open(os.path.join(o.out, "tables.md"), "w") as f:
        f.write("<!-- written by figures.py -->\n")
        hdr = "| s/a | " + " | ".join(f"{g:g}" for g in GAPS) + " |\n|---|" + "---|" * len(GAPS) + "\n"
        for st in sets:
            run = st["run"]
            f.write(f"\n**{st['label']}**{' (held out of the fit)' if st['label'] in HELD_OUT else ''}: "
                    f"Re = {run['Re']:.2g}, data `{st['name']}`; worst |ratio - 1|: resolved "
                    f"{max_dev(st, 'resolved'):.3f}, Eq. 4 {max_dev(st, 'paper'):.3f}, exact model "
                    f"{max_dev(st, 'exact', code):.3f}\n\n")
            f.write(hdr)
            f.write("| lambda_exact | " + " | ".join(f"{r['exact']:.3g}" for r in st["rows"]) + " |\n")
            for name, model in (("resolved (before)", "resolved"), ("+ Eq. 4 (paper)", "paper"),
                                ("+ exact model (after)", "exact")):
                f.write(f"| {name} | " + " | ".join(f"{total(st, r, model, code) / r['exact']:.3f}" for r in st["rows"])
                        + " |\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"a=6 tau=1": "C0", "a=8 tau=1": "C1", "a=6 nu=0.003": "C2", "a=8 nu=0.003": "C3",
               "a=6 tau=0.6": "C4", "a=6 tau=0.55": "C5"}
    for geom in ("wall", "pair"):
        fig, ax = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
        g = np.geomspace(0.01, 3.0, 200)
        ex = [approach.exact_lambda(geom, x) for x in g]
        for a_, title, model in ((ax[0], "before: resolved (IB) force, and + Eq. 4 (paper)", "paper"),
                                 (ax[1], "after: resolved + exact-solution correction", "exact")):
            a_.loglog(g, ex, "k-", lw=1.5, label="exact (Brenner 1961" + (")" if geom == "wall" else ", free surface)"))
            for st in sets:
                if st["run"]["geometry"] != geom:
                    continue
                key = st["label"].split(" ", 1)[1]
                xs = [r["g"] for r in st["rows"]]
                if model == "paper":
                    a_.loglog(xs, [r["res"] for r in st["rows"]], "o", mfc="none", color=colours[key], label=f"{key} resolved")
                    a_.loglog(xs, [total(st, r, "paper") for r in st["rows"]], "x", color=colours[key], label=f"{key} + Eq. 4")
                else:
                    a_.loglog(xs, [total(st, r, "exact", code) for r in st["rows"]], "o", color=colours[key], label=key)
            a_.set_xlabel("gap s/a" + (" (surface to wall)" if geom == "wall" else " (surface to surface)"))
            a_.set_title(title, fontsize=9)
            a_.grid(True, which="both", alpha=0.3)
            a_.legend(fontsize=7)
        ax[0].set_ylabel("lambda = F / (6 pi mu a U)")
        fig.suptitle(f"Sphere {'approaching a plane wall' if geom == 'wall' else 'pair approaching each other (equal radii, +-U)'}"
                     ": force against gap, driven at Re <= 0.72", fontsize=10)
        fig.tight_layout()
        fig.savefig(os.path.join(o.out, f"near_contact_lambda_{geom}.png"), dpi=120)
        plt.close(fig)

    fig, axs = plt.subplots(2, 2, figsize=(11, 8), sharex=True)
    for col, geom in enumerate(("wall", "pair")):
        for row in range(2):
            a_ = axs[row, col]
            for st in sets:
                if st["run"]["geometry"] != geom:
                    continue
                key = st["label"].split(" ", 1)[1]
                xs = [r["g"] for r in st["rows"]]
                if row == 0:
                    a_.semilogx(xs, [r["res"] / r["exact"] for r in st["rows"]], ":", marker="o", mfc="none",
                                color=colours[key])
                    a_.semilogx(xs, [total(st, r, "paper") / r["exact"] for r in st["rows"]], "--", marker="x",
                                color=colours[key])
                a_.semilogx(xs, [total(st, r, "exact", code) / r["exact"] for r in st["rows"]], "-", marker="o",
                            color=colours[key], label=key + (" (held out)" if st["label"] in HELD_OUT else ""))
            a_.axhspan(0.95, 1.05, color="0.85", zorder=0)
            a_.grid(True, which="both", alpha=0.3)
            if row == 0:
                a_.set_title(f"{geom}: dotted resolved (before), dashed + Eq. 4, solid + exact correction", fontsize=9)
                a_.set_ylim(0.35, 2.2)
            else:
                a_.set_title(f"{geom}: resolved + exact correction (zoom; grey +-5 %)", fontsize=9)
                a_.set_ylim(0.93, 1.07)
                a_.set_xlabel("gap s/a")
                a_.legend(fontsize=7)
    axs[0, 0].set_ylabel("lambda / lambda_exact")
    axs[1, 0].set_ylabel("lambda / lambda_exact")
    fig.tight_layout()
    fig.savefig(os.path.join(o.out, "near_contact_ratio.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
