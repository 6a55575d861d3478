#!/usr/bin/env python3
"""ten Cate E1-E4 near the floor: `lbmix settle --json` results against the experiment.

Usage: ten_cate_floor.py OUT.png settle_E1.json [...]   (several models of one case may be given)
Prints per run: u_max and its error against Table 2, the time the sphere has slowed to 80 % and 50 %
of u_max after the maximum (t80, t50), t50 minus the experiment's (the digitised curve at half its
largest value; E1, E3), the time the gap falls below 0.1 d, the final gap, the
largest rebound, and, where the experiment was digitised (E1, E3), the simulated u at those times.
Experiment: ../reference/ten_cate_2002_{cases,points}.csv. Plots u(t) near the floor for every run.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from plot_settle import D, interp, read_csv  # noqa: E402  (the experiment's files and helpers)


def crossing(t, u, level, after):
    for k in range(after, len(u)):
        if u[k] <= level:
            return t[k]
    return float("nan")


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    points = read_csv("ten_cate_2002_points.csv")
    cases = {r["case"]: r for r in read_csv("ten_cate_2002_cases.csv")}
    fig, axs = plt.subplots(1, 4, figsize=(16, 3.8))
    col = {"E1": 0, "E2": 1, "E3": 2, "E4": 3}
    # The experiment's t50: where the digitised u(t) falls to half its largest digitised value, after it
    # (linear between the points; E1 and E3 only). The delay t50 - t50_exp is the deceleration timing.
    t50_exp = {}
    for c in ("E1", "E2", "E3", "E4"):
        exp = [(float(p["t_s"]), float(p["u_m_s"])) for p in points if p["case"] == c and p["u_m_s"]]
        if exp:
            t50_exp[c] = crossing([e[0] for e in exp], [e[1] for e in exp], 0.5 * max(e[1] for e in exp),
                                  max(range(len(exp)), key=lambda k: exp[k][1]))
            k = next(k for k in range(1, len(exp)) if exp[k][0] == t50_exp[c])
            (t0, u0), (t1, u1) = exp[k - 1], exp[k]
            half = 0.5 * max(e[1] for e in exp)
            t50_exp[c] = t0 + (t1 - t0) * (u0 - half) / (u0 - u1)
    print("| case | model | d/dx | u_max m/s | error vs Table 2 | t(u_max) s | t80 s | t50 s | t50 - t50_exp s | "
          "t(gap < 0.1 d) s | final gap/d | max rebound m/s | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    devs = []
    for path in argv[2:]:
        with open(path) as f:
            r = json.load(f)
        c, m = r["case"], r.get("lubrication", "?")
        t, u, g = r["t_s"], r["u_m_s"], r["gap_m"]
        kmax = max(range(len(u)), key=lambda k: u[k])
        umax = u[kmax]
        t80 = crossing(t, u, 0.8 * umax, kmax)
        t50 = crossing(t, u, 0.5 * umax, kmax)
        tg = next((t[k] for k in range(len(g)) if g[k] < 0.1 * D), float("nan"))
        delay = f"{t50 - t50_exp[c]:+.3f}" if c in t50_exp else "-"
        print(f"| {c} | {m} | {r['diameter_cells']:.0f} | {r['u_max_m_s']:.5f} | "
              f"{100 * (r['u_max_m_s'] / r['u_max_experiment_m_s'] - 1):+.2f} % | "
              f"{r['t_u_max_s']:.2f} | {t80:.3f} | {t50:.3f} | {delay} | {tg:.3f} | {r['final_gap_m'] / D:.2e} | "
              f"{r['max_rebound_m_s']:.2e} | {r['wall_s']:.0f} |")
        ax = axs[col[c]]
        ax.plot(t, u, label=f"{m} (d = {r['diameter_cells']:.0f})")
        for p in points:
            if p["case"] == c and p["u_m_s"]:
                te, ue = float(p["t_s"]), float(p["u_m_s"])
                devs.append(f"{c} {m}: t = {te:.2f} s  u_exp = {ue:.4f}  u_sim = {interp(t, u, te):.4f}")
        ax.axhline(float(cases[c]["u_max_m_s"]), color="k", ls="--", lw=0.7)
    for c, k in col.items():
        exp = [(float(p["t_s"]), float(p["u_m_s"])) for p in points if p["case"] == c and p["u_m_s"]]
        if exp:
            axs[k].plot(*zip(*exp), "ko", mfc="none", label="experiment (digitised)")
        axs[k].set_title(f"ten Cate {c}: u(t); dashed Table 2 u_max", fontsize=9)
        axs[k].set_xlabel("t [s]")
        axs[k].legend(fontsize=7)
    axs[0].set_ylabel("u [m/s]")
    print()
    print("experiment t50 (digitised): " + ", ".join(f"{c} {t:.3f} s" for c, t in t50_exp.items()))
    print("\n".join(devs))
    fig.tight_layout()
    fig.savefig(argv[1], dpi=110)
    print("wrote", argv[1])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
