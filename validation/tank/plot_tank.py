#!/usr/bin/env python3
"""Draws the figures of Derksen (AIChE J 58:3266, 2012) from a tank run's run.h5, as PNG files.

Usage: /usr/bin/python3 validation/tank/plot_tank.py RUN_DIR [OUT_DIR] [--paper-levels]

RUN_DIR holds run.h5 (written by `lbmix tank`, datasets of coupling/scenarios/tank_diagnostics.hpp);
OUT_DIR (default RUN_DIR/figures) receives
  fig03_height.png          <z_p>/H and rms z_p'/H against tN, mass-averaged (the paper's red and blue
                            lines) and per kind (Figs. 9, 14 for the theta and bidisperse cases)
  fig04_slip_reynolds.png   pdf of Re_slip = |u_p - u| 2a/nu at each slip time, cubes 3a and 4a
  fig05_profiles.png        vertical profiles per window: solids fraction, <|u_p|>/v_tip, <|omega_p|>/Omega
  fig15_profiles_per_kind.png  solids fraction per kind (two-kind runs), per window
  fig06_solids_planes.png   time-averaged solids fraction, vertical mid-plane and plane z = a0
  fig07_velocity_planes.png time-averaged liquid and solids speed over v_tip in the vertical mid-plane
                            (white: never liquid / never solid in the window, as in the paper)
  fig11_near_bottom.png     pdf of |u_p|/v_tip of spheres with z_p <= 1.01 a, and the still times
  fig12_angle_resolved.png  solids fraction and u_p,z/v_tip at the impeller's lower edge, 45 degrees
  power_number.png          the power number N_p against tN
--paper-levels marks the base case's levels of Fig. 3 as the paper states them in its text
(max <z_p> ~ 0.36 H at tN ~ 10, then ~ 0.30 H): reference levels, not digitised data.
A dataset that is absent (a short run: windows not reached yet) is skipped and said so; the command
fails only if run.h5 cannot be read.
"""
import argparse
import os
import sys

import h5py
import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

skipped = []
written = []


def skip(figure, why):
    skipped.append(f"{figure}: {why}")


def save(fig, out_dir, name):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)
    written.append(path)


def series(f):
    """The /series/tank table as {column: array}, or None."""
    if "series/tank" not in f:
        return None
    d = f["series/tank"][()]
    cols = f["series/tank"].attrs["columns"]
    cols = cols.decode() if isinstance(cols, bytes) else cols
    return {c: d[:, k] for k, c in enumerate(cols.split(","))}


def kinds(s):
    k = 0
    while f"z_mean_over_H_kind{k}" in s:
        k += 1
    return k


def attr(obj, name, default=None):
    return obj.attrs[name] if name in obj.attrs else default


def window_text(g):
    """'t0 < tN <= t1', or, for a window the run has not reached the end of (its attribute
    complete = 0), 't0 < tN <= t (partial: of t1)' with t the last sampled time."""
    t0, t1 = float(attr(g, "tN_from", 0)), float(attr(g, "tN_to", 0))
    if float(attr(g, "complete", 1)) == 0:
        ts = float(attr(g, "tN_sampled_to", t1))
        return f"{t0:g} < tN \u2264 {ts:.3g} (partial: of {t1:g})"
    return f"{t0:g} < tN \u2264 {t1:g}"


def windows(f):
    """Profile groups in time order: (name, group, label)."""
    if "tank/profiles" not in f:
        return []
    out = []
    for name, g in f["tank/profiles"].items():
        if name == "initial":
            out.append((-1.0, name, g, "initial"))
        else:
            t0, t1 = float(attr(g, "tN_from", 0)), float(attr(g, "tN_to", 0))
            label = f"{window_text(g)} ({int(attr(g, 'samples', 0))} samples)"
            out.append((t0 + 1e-3 * (t1 - t0), name, g, label))
    return [(n, g, lab) for _, n, g, lab in sorted(out, key=lambda x: x[0])]


def fig_height(f, out, paper_levels):
    s = series(f)
    if s is None or len(s["tN"]) == 0:
        return skip("fig03", "no /series/tank")
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(s["tN"], s["z_mean_over_H"], "r-", label=r"$\langle z_p\rangle/H$ (mass-averaged)")
    ax.plot(s["tN"], s["z_rms_over_H"], "b-", label=r"$z_p'/H$ (rms, mass-averaged)")
    nk = kinds(s)
    if nk > 1:
        styles = ["--", ":", "-."]
        for k in range(nk):
            ls = styles[k % 3]
            ax.plot(s["tN"], s[f"z_mean_over_H_kind{k}"], "r" + ls, lw=0.9,
                    label=rf"$\langle z_p\rangle/H$ kind {k}")
            ax.plot(s["tN"], s[f"z_rms_over_H_kind{k}"], "b" + ls, lw=0.9, label=rf"$z_p'/H$ kind {k}")
    if paper_levels:
        ax.plot([10], [0.36], "ko", mfc="none", label="paper (text): max 0.36 at tN \u2248 10")
        ax.hlines(0.30, 20, 50, colors="k", linestyles="--", lw=0.8, label="paper (text): steady \u2248 0.30")
    ax.set_xlabel("tN")
    ax.set_ylabel(r"$\langle z_p\rangle/H$,  $z_p'/H$")
    ax.set_xlim(left=0)
    ax.set_ylim(0, max(0.5, float(np.nanmax(s["z_mean_over_H"])) * 1.1))
    ax.legend(fontsize=7)
    ax.set_title("Fig. 3 (Figs. 9, 14): vertical particle location")
    save(fig, out, "fig03_height.png")


def fig_slip(f, out):
    if "tank/slip" not in f or len(f["tank/slip"]) == 0:
        return skip("fig04", "no /tank/slip (the slip times not reached)")
    fig, ax = plt.subplots(figsize=(6, 4))
    allre = np.concatenate([g[c][()] for g in f["tank/slip"].values() for c in g if c.startswith("reynolds")])
    allre = allre[np.isfinite(allre)]
    # The paper's range reaches past Re = 50; a run whose slips are all small gets its own range.
    top = 1.2 * float(np.percentile(allre, 99.5)) if allre.size else 100.0
    top = max(top, 1e-9)
    bins = np.linspace(0, top, 41)
    times = sorted(f["tank/slip"].items(), key=lambda x: float(attr(x[1], "tN", 0)))
    for (name, g), col in zip(times, ["C0", "C3", "C2", "C1"] * 4):
        for cube, ls in (("reynolds_cube_3a", "-"), ("reynolds_cube_4a", "--")):
            re = g[cube][()]
            re = re[np.isfinite(re)]
            if re.size == 0:
                continue
            pdf, edges = np.histogram(re, bins=bins, density=True)
            above = 100.0 * np.mean(re > 50)
            ax.step(edges[:-1], pdf, where="post", color=col, ls=ls,
                    label=f"tN = {float(attr(g, 'tN', 0)):g}, cube {cube[-2:]}: {above:.0f} % above 50")
    if top > 50:
        ax.axvline(50, color="k", lw=0.6)
    else:
        ax.text(0.98, 0.5, "all below Re = 50", transform=ax.transAxes, ha="right", fontsize=8)
    ax.set_xlabel(r"$Re_{p,slp} = |u_p - u|\,2a/\nu$")
    ax.set_ylabel("pdf")
    ax.legend(fontsize=7)
    ax.set_title("Fig. 4: slip Reynolds number (paper: ~20 % above 50)")
    save(fig, out, "fig04_slip_reynolds.png")


def fig_profiles(f, out):
    ws = windows(f)
    if not ws or "tank/z_over_H" not in f:
        return skip("fig05", "no /tank/profiles")
    z = f["tank/z_over_H"][()]
    fig, axes = plt.subplots(1, 3, figsize=(11, 4.5), sharey=True, layout="constrained")
    quantities = [("solids_fraction", r"$\phi$"), ("speed_over_tip", r"$\langle|u_p|\rangle/v_{tip}$"),
                  ("spin_over_omega", r"$\langle|\omega_p|\rangle/\Omega$")]
    for k, (name, g, label) in enumerate(ws):
        style = dict(color="k", ls=":") if name == "initial" else dict(color=f"C{k % 10}")
        for ax, (q, _) in zip(axes, quantities):
            if q in g and not (name == "initial" and q != "solids_fraction"):
                ax.plot(g[q][()][-1], z, label=label, **style)  # the last row: all spheres
    for ax, (_, xl) in zip(axes, quantities):
        ax.set_xlabel(xl)
        ax.set_xlim(left=0)
        ax.ticklabel_format(axis="x", style="sci", scilimits=(-2, 3))  # small values: 1e-3 x ..., not 0.00025
    axes[0].set_ylabel("z/H")
    axes[0].set_ylim(0, 1)
    axes[0].legend(fontsize=7)
    fig.suptitle("Fig. 5 (Fig. 10): vertical profiles, averaged over horizontal slices and time windows")
    save(fig, out, "fig05_profiles.png")
    nk = ws[0][1]["solids_fraction"].shape[0] - 1
    if nk < 2:
        return skip("fig15", "one kind of sphere")
    # Fig. 15: per kind, over the longest window (the average window unless a longer one is set).
    timed = [w for w in ws if w[0] != "initial"]
    if not timed:
        return skip("fig15", "no profile window reached yet")
    name, g, label = max(timed, key=lambda w: float(attr(w[1], "tN_to", 0)) - float(attr(w[1], "tN_from", 0)))
    fig, ax = plt.subplots(figsize=(5, 4.5), layout="constrained")
    initial = f["tank/profiles/initial"] if "tank/profiles/initial" in f else None
    for kind in range(nk):
        ax.plot(g["solids_fraction"][()][kind], z, color=f"C{kind}", label=f"kind {kind}, {label}")
        if initial is not None:
            ax.plot(initial["solids_fraction"][()][kind], z, color=f"C{kind}", ls=":", lw=0.8,
                    label=f"kind {kind}, initial")
    ax.set_xlabel(r"$\phi$ per kind")
    ax.set_xlim(left=0)
    ax.set_ylabel("z/H")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7)
    ax.set_title("Fig. 15: solids volume fraction per particle type")
    save(fig, out, "fig15_profiles_per_kind.png")


def plane_window(g):
    return f"{window_text(g)}, {int(attr(g, 'samples', 0))} samples"


def show(ax, field, width, height, cmap, label, vmin=None, vmax=None, xlabel="x/L", ylabel="z/L"):
    """A [rows][cols] node field with the walls at -1/2 and n - 1/2, in units of L."""
    rows, cols = field.shape
    im = ax.imshow(np.ma.masked_invalid(field), origin="lower", cmap=cmap, vmin=vmin, vmax=vmax,
                   extent=[0, cols / width, 0, rows / width], interpolation="nearest")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    plt.colorbar(im, ax=ax, label=label, shrink=0.8)
    return im


def fig_planes(f, out):
    if "tank/planes" not in f:
        return skip("fig06/fig07", "no /tank/planes (the average window not reached)")
    g = f["tank/planes"]
    mid = g["mid_solids_fraction"][()]
    H, L = mid.shape
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("white")
    fig, axes = plt.subplots(2, 1, figsize=(6, 9), layout="constrained")
    show(axes[0], mid, L, H, cmap, r"$\phi$", vmin=0)
    axes[0].set_title(f"vertical mid-plane (node row y = {int(attr(g, 'mid_plane_y', 0))})")
    show(axes[1], g["bottom_solids_fraction"][()], L, L, cmap, r"$\phi$", vmin=0, ylabel="y/L")
    axes[1].set_title(r"horizontal plane $z = a_0$")
    fig.suptitle("Fig. 6: time-average solids volume fraction (" + plane_window(g) + ")")
    save(fig, out, "fig06_solids_planes.png")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    liquid = g["mid_liquid_speed_over_tip"][()]
    solid = g["mid_solids_speed_over_tip"][()]
    vmax = np.nanmax(liquid) if np.isfinite(liquid).any() else 1
    show(axes[0], liquid, L, H, cmap, r"$\langle|u|\rangle/v_{tip}$", vmin=0, vmax=vmax)
    axes[0].set_title("liquid (white: never liquid, e.g. hub and shaft)")
    show(axes[1], solid, L, H, cmap, r"$\langle|u_p|\rangle/v_{tip}$", vmin=0, vmax=vmax)
    axes[1].set_title("solids (white: never solid)")
    fig.suptitle("Fig. 7: time-average absolute velocities, vertical mid-plane (" + plane_window(g) + ")")
    save(fig, out, "fig07_velocity_planes.png")


def fig_near_bottom(f, out):
    if "tank/near_bottom" not in f:
        return skip("fig11", "no /tank/near_bottom (the average window not reached)")
    g = f["tank/near_bottom"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    edges = g["speed_edges_over_tip"][()]
    counts = g["speed_counts"][()]
    total = counts.sum() + float(attr(g, "speed_above", 0))
    if total > 0:
        pdf = counts / (total * np.diff(edges))
        centres = np.sqrt(edges[1:] * np.maximum(edges[:-1], edges[1] / 10))
        a1.loglog(centres[1:], pdf[1:], "k.-")
        share = 100 * float(attr(g, "near_bottom_fraction", np.nan))
        a1.set_title(f"near the bottom: {share:.1f} % of the spheres; "
                     f"{100 * counts[0] / total:.0f} % below {edges[1]:g}", fontsize=8)
    a1.set_xlabel(r"$|u_p|/v_{tip}$")
    a1.set_ylabel("pdf")
    te = g["still_time_edges_revolutions"][()]
    sc = g["still_time_counts"][()]
    cc = g["still_time_counts_censored"][()]
    a2.stairs(sc, te, color="k", label="still periods")
    a2.stairs(cc, te, color="C3", ls="--", label="of them clipped by the window")
    a2.set_xscale("log")
    a2.set_xlabel(r"$\tau N$")
    a2.set_ylabel("number of periods")
    a2.legend(fontsize=7)
    a2.set_title(r"lying still ($|u_p| \leq 5\cdot10^{-3} v_{tip}$) near the bottom", fontsize=8)
    t0, t1 = float(attr(g, "tN_from", 0)), float(attr(g, "tN_to", 0))
    fig.suptitle(rf"Fig. 11: spheres with $z_p \leq 1.01a$, {t0:g} < tN $\leq$ {t1:g} "
                 f"({int(attr(g, 'steps', 0))} steps)")
    save(fig, out, "fig11_near_bottom.png")


def fig_angle(f, out):
    if "tank/angle_resolved" not in f:
        return skip("fig12", "no /tank/angle_resolved (the average window not reached)")
    g = f["tank/angle_resolved"]
    phi = g["solids_fraction"][()]
    uz = g["particle_uz_over_tip"][()]
    L = phi.shape[1]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.6), layout="constrained")
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("white")
    show(a1, phi, L, L, cmap, r"$\phi$", vmin=0, vmax=max(float(np.nanmax(phi)), 1e-3), ylabel="y/L")
    a1.set_title("solids volume fraction")
    div = plt.get_cmap("RdBu_r").copy()
    div.set_bad("white")
    lim = np.nanmax(np.abs(uz)) if np.isfinite(uz).any() else 1
    show(a2, uz, L, L, div, r"$u_{p,z}/v_{tip}$", vmin=-lim, vmax=lim, ylabel="y/L")
    a2.set_title("vertical particle velocity (white: never solid)")
    z = float(attr(g, "plane_z", 0))
    fig.suptitle(f"Fig. 12: horizontal plane at the blades' lower edge (z = {z:.4g}), impeller at "
                 f"{float(attr(g, 'angle_degrees', 45)):g}\u00b0, {int(attr(g, 'samples', 0))} samples")
    save(fig, out, "fig12_angle_resolved.png")


def fig_power(f, out):
    s = series(f)
    if s is None or not np.isfinite(s["power_number"]).any():
        return skip("power_number", "no power number in /series/tank")
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ok = np.isfinite(s["power_number"])
    ax.plot(s["tN"][ok], s["power_number"][ok], "k-", lw=0.8)
    ax.set_xlabel("tN")
    ax.set_ylabel(r"$N_p = 2\pi N T/(\rho N^3 D^5)$")
    ax.set_xlim(left=0)
    ax.set_title("power number (the torque averaged between samples)")
    save(fig, out, "power_number.png")


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir")
    p.add_argument("out_dir", nargs="?")
    p.add_argument("--paper-levels", action="store_true",
                   help="mark the base case's Fig. 3 levels of the paper's text")
    a = p.parse_args(argv[1:])
    out = a.out_dir or os.path.join(a.run_dir, "figures")
    path = os.path.join(a.run_dir, "run.h5")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        print(f"plot_tank: cannot read {path}: {e}", file=sys.stderr)
        return 1
    if "series/tank" not in f and "tank" not in f:
        print(f"plot_tank: {path} is not a tank run's (no /series/tank, no /tank): nothing to draw",
              file=sys.stderr)
        return 2
    os.makedirs(out, exist_ok=True)
    with f:
        fig_height(f, out, a.paper_levels)
        for fn in (fig_slip, fig_profiles, fig_planes, fig_near_bottom, fig_angle, fig_power):
            fn(f, out)
    for w in written:
        print("wrote", w)
    for s in skipped:
        print("skipped", s)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
