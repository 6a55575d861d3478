#!/usr/bin/env python3
"""Exact creeping-flow resistance of spheres approaching a plane wall or each other along the line
of centres, computed from the series solutions, and written to the reference CSVs beside this file.

Independent of the C++ (particles/src/resistance_functions.cpp): a different basis for the
bispherical series (hyperbolic functions here, exponentials there), numpy's LAPACK solver instead of
Eigen, and an mpmath (50-digit) spot check of the ill-conditioned near-contact systems. The unit
test ResistanceFunctions.MatchesReferenceCsv compares the two.

Definitions (mu the viscosity, U the approach speed of each sphere, s the surface gap):
* Sphere-wall, Brenner (1961, Chem. Eng. Sci. 16:242), rigid plane, cosh(alpha) = h/a (h the centre
  to plane distance): lambda_w = F/(6 pi mu a U)
  = (4/3) sinh(alpha) sum_{n>=1} n(n+1)/((2n-1)(2n+3)) [ (2 sinh((2n+1)alpha) + (2n+1) sinh(2 alpha))
    / (4 sinh^2((n+1/2)alpha) - (2n+1)^2 sinh^2(alpha)) - 1 ].
* Sphere-free surface, Brenner (1961), same paper: the bracket is
    (4 cosh^2((n+1/2)alpha) + (2n+1)^2 sinh^2(alpha)) / (2 sinh((2n+1)alpha) - (2n+1) sinh(2 alpha)) - 1.
  Two equal spheres approaching each other at +-U have a free-slip symmetry plane midway, so their
  lambda is the free-surface one at h = a + s/2.
* Two spheres, radii a1, a2, moving along their line of centres with V1, V2: Stimson & Jeffery
  (1926, Proc. R. Soc. A 111:110) in bispherical coordinates, generalised to unequal spheres and
  unequal velocities (Maude 1961; Cooley & O'Neill 1969; Happel & Brenner, Low Reynolds Number
  Hydrodynamics, sec. 6.3). Stream function psi = (cosh xi - mu)^(-3/2) sum_n U_n(xi) C_{n+1}^{-1/2}(mu),
  U_n = A cosh((n-1/2)xi) + B sinh((n-1/2)xi) + C cosh((n+3/2)xi) + D sinh((n+3/2)xi), no slip on
  xi = alpha (sphere 1) and xi = -beta (sphere 2) from the expansion
  (1 - mu^2)(cosh xi - mu)^(-1/2) = sqrt(2) sum_n n(n+1) C_{n+1}^{-1/2}(mu)
                                    [e^{-(n-1/2)|xi|}/(2n-1) - e^{-(n+3/2)|xi|}/(2n+3)]
  (checked numerically below); forces F1 = (2 sqrt(2) pi mu / c) sum (A + B + C + D),
  F2 = (2 sqrt(2) pi mu / c) sum (A - B + C - D) (drag, positive against +z motion).
  That gives the 2x2 resistance R (F = 6 pi mu R V).
* The squeeze resistance of a pair: the force f with which two spheres pushed apart by equal and
  opposite forces (a lubrication force is such an internal force) resist a relative normal velocity
  w: f = c w with c = 6 pi mu / (G11 + G22 - 2 G12), G = R^-1 (mobility). lambda_pair = c/(6 pi mu a*),
  a* = a1 a2/(a1 + a2). It is lambda_w for a sphere and a wall (a2 -> infinity), the free-surface
  lambda for equal spheres, tends to 1 far apart, and to a*/s + K ln(a*/s) + O(1) near contact,
  K = (1 + 7 b + b^2)/(5 (1 + b)^2), b = a2/a1 (Jeffrey & Onishi 1984, JFM 139:261, X11A with
  g1 = 2 b^2/(1+b)^3, g2 = b(1 + 7b + b^2)/(5(1+b)^3) written for lambda_pair; 1/5 for a wall, 9/20
  for equal spheres, the Cox & Brenner 1967 and Jeffrey 1982 values).
Series converge like exp(-2 n alpha): summed until a term is below 1e-17 of the sum (at least 10
terms; about 22/alpha terms), i.e. to round-off; the checks below state the agreement found.

Usage: near_contact_resistance.py [--check-only]   (writes the CSVs in this folder)
"""
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def _series(alpha, bracket):
    total = 0.0
    n = 1
    while True:
        term = n * (n + 1) / ((2 * n - 1) * (2 * n + 3)) * (bracket(n, alpha) - 1.0)
        total += term
        if n > 10 and abs(term) < 1e-17 * abs(total):
            return 4.0 / 3.0 * math.sinh(alpha) * total, n
        n += 1


def brenner_wall(h_over_a):
    """lambda = F/(6 pi mu a U) of a sphere moving normal to a rigid plane; h = centre-plane distance."""

    def bracket(n, al):
        num = 2 * math.sinh((2 * n + 1) * al) + (2 * n + 1) * math.sinh(2 * al)
        den = 4 * math.sinh((n + 0.5) * al) ** 2 - (2 * n + 1) ** 2 * math.sinh(al) ** 2
        return num / den

    return _series(math.acosh(h_over_a), bracket)


def brenner_free_surface(h_over_a):
    """lambda of a sphere moving normal to a plane free (shear-free) surface."""

    def bracket(n, al):
        num = 4 * math.cosh((n + 0.5) * al) ** 2 + (2 * n + 1) ** 2 * math.sinh(al) ** 2
        den = 2 * math.sinh((2 * n + 1) * al) - (2 * n + 1) * math.sinh(2 * al)
        return num / den

    return _series(math.acosh(h_over_a), bracket)


def bispherical(a1, a2, s):
    """alpha, beta, c of two spheres with surface gap s (sphere 1 at xi = alpha > 0)."""
    d = a1 + a2 + s
    # cosh(alpha) - 1 written without cancellation: ((d - a1)^2 - a2^2)/(2 d a1) = s (s + 2 a2)... no:
    # (d^2 + a1^2 - a2^2)/(2 d a1) - 1 = ((d - a1)^2 - a2^2)/(2 d a1) = (s)(s + 2 a2)/(2 d a1).
    alpha = math.acosh(1.0 + s * (s + 2 * a2) / (2 * d * a1))
    beta = math.acosh(1.0 + s * (s + 2 * a1) / (2 * d * a2))
    return alpha, beta, a1 * math.sinh(alpha)


def two_sphere_resistance(a1, a2, s):
    """R (2x2, F/(6 pi mu) = R V, drag positive) of two spheres on their line of centres.

    U_n is written in exponentials that are at most 1 in the fluid, -beta <= xi <= alpha:
    U_n = a e^{p(xi - alpha)} + b e^{-p(xi + beta)} + c e^{q(xi - alpha)} + d e^{-q(xi + beta)},
    p = n - 1/2, q = n + 3/2 (the hyperbolic form loses A - B once p alpha > ~18), so that
    A + B = 2 a e^{-p alpha}, A - B = 2 b e^{-p beta}, C + D = 2 c e^{-q alpha}, C - D = 2 d e^{-q beta}.
    """
    al, be, c = bispherical(a1, a2, s)
    n_terms = int(22.0 / min(al, be)) + 12
    n = np.arange(1, n_terms + 1, dtype=float)
    p, q = n - 0.5, n + 1.5
    k = n * (n + 1) / math.sqrt(2.0)
    ep, eq = np.exp(-p * (al + be)), np.exp(-q * (al + be))
    one = np.ones_like(n)
    M = np.empty((n_terms, 4, 4))
    M[:, 0] = np.stack([one, ep, one, eq], -1)  # U at xi = alpha
    M[:, 1] = np.stack([p, -p * ep, q, -q * eq], -1)  # dU/dxi at alpha
    M[:, 2] = np.stack([ep, one, eq, one], -1)  # U at xi = -beta
    M[:, 3] = np.stack([p * ep, -p, q * eq, -q], -1)  # dU/dxi at -beta

    def e(x):
        return np.exp(-p * x) / (2 * n - 1) - np.exp(-q * x) / (2 * n + 3)

    def de(x):
        return -p * np.exp(-p * x) / (2 * n - 1) + q * np.exp(-q * x) / (2 * n + 3)

    R = np.zeros((2, 2))
    for col, (v1, v2) in enumerate([(1.0, 0.0), (0.0, 1.0)]):
        rhs = np.stack([k * v1 * e(al), k * v1 * de(al), k * v2 * e(be), -k * v2 * de(be)], -1)
        x = np.linalg.solve(M, rhs[..., None])[..., 0]
        R[0, col] = np.sum(2 * (x[:, 0] * np.exp(-p * al) + x[:, 2] * np.exp(-q * al)))
        R[1, col] = np.sum(2 * (x[:, 1] * np.exp(-p * be) + x[:, 3] * np.exp(-q * be)))
    return R * (2.0 * math.sqrt(2.0) * c / 6.0), n_terms


def two_sphere_resistance_mp(a1, a2, s, digits=40):
    """The same in the hyperbolic form of Stimson & Jeffery, in mpmath with enough digits."""
    import mpmath as mp

    al, be, _ = bispherical(a1, a2, s)
    n_terms = int(22.0 / min(al, be)) + 12
    mp.mp.dps = digits + int(n_terms * max(al, be) * 1.5 / 2.3)
    a1m, a2m, sm = mp.mpf(a1), mp.mpf(a2), mp.mpf(s)
    d = a1m + a2m + sm
    al = mp.acosh(1 + sm * (sm + 2 * a2m) / (2 * d * a1m))
    be = mp.acosh(1 + sm * (sm + 2 * a1m) / (2 * d * a2m))
    c = a1m * mp.sinh(al)
    R = [[mp.mpf(0)] * 2 for _ in range(2)]
    for n in range(1, n_terms + 1):
        p, q = mp.mpf(n) - mp.mpf(1) / 2, mp.mpf(n) + mp.mpf(3) / 2
        k = n * (n + 1) / mp.sqrt(2)
        M = mp.matrix(
            [
                [mp.cosh(p * al), mp.sinh(p * al), mp.cosh(q * al), mp.sinh(q * al)],
                [p * mp.sinh(p * al), p * mp.cosh(p * al), q * mp.sinh(q * al), q * mp.cosh(q * al)],
                [mp.cosh(p * be), -mp.sinh(p * be), mp.cosh(q * be), -mp.sinh(q * be)],
                [-p * mp.sinh(p * be), p * mp.cosh(p * be), -q * mp.sinh(q * be), q * mp.cosh(q * be)],
            ]
        )

        def e(x):
            return mp.exp(-p * x) / (2 * n - 1) - mp.exp(-q * x) / (2 * n + 3)

        def de(x):
            return -p * mp.exp(-p * x) / (2 * n - 1) + q * mp.exp(-q * x) / (2 * n + 3)

        for col, (v1, v2) in enumerate([(1, 0), (0, 1)]):
            x = mp.lu_solve(M, mp.matrix([k * v1 * e(al), k * v1 * de(al), k * v2 * e(be), -k * v2 * de(be)]))
            R[0][col] += x[0] + x[1] + x[2] + x[3]
            R[1][col] += x[0] - x[1] + x[2] - x[3]
    f = 2 * mp.sqrt(2) * c / 6
    return np.array([[float(f * R[i][j]) for j in range(2)] for i in range(2)]), n_terms


def pair_lambda(a1, a2, s):
    """Squeeze resistance lambda_pair = c/(6 pi mu a*) of two spheres (a2 = inf: a wall)."""
    if math.isinf(a2):
        return brenner_wall(1.0 + s / a1)[0]
    R, _ = two_sphere_resistance(a1, a2, s)
    G = np.linalg.inv(R)
    astar = a1 * a2 / (a1 + a2)
    return 1.0 / (G[0, 0] + G[1, 1] - 2 * G[0, 1]) / astar


def log_coefficient(beta):
    return 1.0 / 5.0 if math.isinf(beta) else (1 + 7 * beta + beta * beta) / (5 * (1 + beta) ** 2)


def checks():
    """Known limits and cross-checks; raises AssertionError on failure, prints what was found."""
    out = []

    def check(name, got, want, tol):
        ok = abs(got - want) <= tol
        out.append(f"{'ok  ' if ok else 'FAIL'} {name}: {got:.12g} vs {want:.12g} (tol {tol:g})")
        assert ok, out[-1]

    # The expansion behind the boundary data (Stimson & Jeffery), at a few points.
    for xi, mu in [(0.3, -0.7), (1.0, 0.1), (2.0, 0.9)]:
        lhs = (1 - mu * mu) / math.sqrt(math.cosh(xi) - mu)
        P = [1.0, mu]
        for n in range(1, 400):
            P.append(((2 * n + 1) * mu * P[n] - n * P[n - 1]) / (n + 1))
        rhs = sum(
            math.sqrt(2) * n * (n + 1) * (P[n - 1] - P[n + 1]) / (2 * n + 1)
            * (math.exp(-(n - 0.5) * xi) / (2 * n - 1) - math.exp(-(n + 1.5) * xi) / (2 * n + 3))
            for n in range(1, 399)
        )
        check(f"expansion xi={xi} mu={mu}", rhs, lhs, 1e-13)
    # Far field: Lorentz 1 + (9/8) a/h (wall), 1 + (3/4) a/h (free surface), O((a/h)^2) beyond.
    check("wall h=100a", brenner_wall(100.0)[0], 1 + 9 / 800, 2e-4)
    check("free surface h=100a", brenner_free_surface(100.0)[0], 1 + 3 / 400, 1e-4)
    # Equal spheres: the bispherical squeeze = Brenner's free surface at h = a + s/2.
    for s in [2.0, 0.5, 0.1, 1e-2, 1e-3]:
        fs = brenner_free_surface(1 + s / 2)[0]
        check(f"equal pair = free surface, s={s}", pair_lambda(1.0, 1.0, s), fs, 1e-10 * fs)
    # A sphere much larger is a wall up to O(a1/a2): found -1.19 a1/a2 at s = 0.5 a1 for a2/a1 = 1e2 ... 1e5.
    R, _ = two_sphere_resistance(1.0, 1000.0, 0.5)
    check("a2 = 1000 a1 vs wall, s=0.5", R[0, 0], brenner_wall(1.5)[0], 2e-3 * R[0, 0])
    # Stimson & Jeffery: equal spheres translating together, lambda -> 0.645 at contact.
    R, _ = two_sphere_resistance(1.0, 1.0, 1e-4)
    check("Stimson-Jeffery touching pair", R[0, 0] + R[0, 1], 0.645, 1e-3)
    # 40-digit hyperbolic-basis arithmetic vs the float exponential basis.
    for a2, s in [(1.0, 1e-3), (4.0, 0.1), (2.0, 0.02)]:
        R, _ = two_sphere_resistance(1.0, a2, s)
        Rm, _ = two_sphere_resistance_mp(1.0, a2, s)
        check(f"mpmath a2={a2} s={s}", float(np.abs(R - Rm).max() / np.abs(R).max()), 0.0, 2e-12)
    # Near contact: lambda - a*/s - K ln(a*/s) tends to a constant (Jeffrey & Onishi 1984 form).
    consts = {}
    for b in [math.inf, 1.0, 7 / 6, 2.0, 4.0]:
        astar = 1.0 if math.isinf(b) else b / (1 + b)
        K = log_coefficient(b)
        rem = [pair_lambda(1.0, b, s) - astar / s - K * math.log(astar / s) for s in (1e-3, 1e-4)]
        check(f"near-contact constant converges, b={b}", rem[0], rem[1], 1e-2)
        consts[b] = rem[1]
    check("wall constant (Cox & Brenner; 0.9713 in Costa et al. 2015)", consts[math.inf], 0.9713, 2e-3)
    # For equal spheres in ln(a/s): 1/(2 eps) + (9/20) ln(1/eps) + 1.346 (Jeffrey 1982).
    check("equal-sphere constant (Jeffrey 1982: 1.346)", consts[1.0] - 0.45 * math.log(2.0), 1.346, 2e-3)
    return out, consts


def gaps():
    g = set(np.round(np.geomspace(2e-4, 4.0, 61), 12))
    g |= {2.0, 1.5, 1.0, 0.75, 0.5, 0.4, 0.3, 0.2, 0.15, 0.1, 0.075, 0.05, 0.03, 0.02, 0.01}
    return sorted(g)


def write_csv(path):
    ratios = [0.0, 1.0, 7 / 6, 2.0, 4.0]
    with open(path, "w") as f:
        f.write(
            "# Squeeze resistance lambda = c/(6 pi mu a*) of a sphere (radius a1 = 1) and a wall (a2_over_a1 = 0)\n"
            "# or a second sphere (radius a2), surface gap s: the force f = c w with which the pair resists a\n"
            "# relative normal velocity w under equal and opposite forces, a* = a1 a2/(a1 + a2) (a1 for the wall).\n"
            "# Wall: Brenner (1961) rigid-plane series. Spheres: the bispherical-coordinate solution (Stimson &\n"
            "# Jeffery 1926; Maude 1961; Cooley & O'Neill 1969), c = 6 pi mu/(G11 + G22 - 2 G12), G the 2x2 mobility.\n"
            "# Equal spheres: lambda equals Brenner's free-surface series at h = a + s/2 (column lambda_brenner).\n"
            "# r11, r12, r22: resistance F_i/(6 pi mu) = r_ij V_j (drag) in units of a1 (empty for the wall).\n"
            "# Computed by validation/reference/near_contact_resistance.py (series to round-off, ~1e-12).\n"
        )
        f.write("a2_over_a1,s_over_a1,lambda_squeeze,lambda_brenner,r11,r12,r22,terms\n")
        for b in ratios:
            for s in gaps():
                if b == 0.0:
                    lam, n = brenner_wall(1 + s)
                    f.write(f"0,{s:.12g},{lam:.15g},{lam:.15g},,,,{n}\n")
                    continue
                R, n = two_sphere_resistance(1.0, b, s)
                G = np.linalg.inv(R)
                lam = 1.0 / (G[0, 0] + G[1, 1] - 2 * G[0, 1]) / (b / (1 + b))
                br = f"{brenner_free_surface(1 + s / 2)[0]:.15g}" if b == 1.0 else ""
                f.write(f"{b:.15g},{s:.12g},{lam:.15g},{br},{R[0,0]:.15g},{R[0,1]:.15g},{R[1,1]:.15g},{n}\n")


def main(argv):
    lines, consts = checks()
    print("\n".join(lines))
    print("near-contact constants C(b) in lambda = a*/s + K ln(a*/s) + C:",
          ", ".join(f"b={b:.4g}: {c:.5f}" for b, c in consts.items()))
    if "--check-only" in argv:
        return 0
    path = os.path.join(HERE, "near_contact_squeeze.csv")
    write_csv(path)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
