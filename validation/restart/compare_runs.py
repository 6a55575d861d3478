#!/usr/bin/env python3
"""Compares two lbmix output folders bit for bit: every dataset of run.h5 (fields through their
external links), every XDMF file, and summary.json without the timings. Exit 0 if equal, 1 with
the first differences otherwise.

    /usr/bin/python3 validation/restart/compare_runs.py OUT_A OUT_B
"""
import json
import pathlib
import sys

import h5py
import numpy as np

TIMING = ("time_", "wall_s", "mlups", "step_wall_s", "steps_run", "resumed", "output")


def datasets(path):
    out = {}
    with h5py.File(path / "run.h5", "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[...]
        f.visititems(visit)
        # visititems does not follow external links: the 3-D fields
        if "fields/fluid" in f:
            for step in f["fields/fluid"]:
                g = f["fields/fluid/" + step]
                for k in g:
                    out["fields/fluid/%s/%s" % (step, k)] = g[k][...]
    return out


def figures(path):
    j = json.loads((path / "summary.json").read_text())
    return {k: v for k, v in j.items() if not k.startswith(TIMING)}


def main(a, b):
    a, b = pathlib.Path(a), pathlib.Path(b)
    problems = []
    da, db = datasets(a), datasets(b)
    if da.keys() != db.keys():
        problems.append("datasets differ: only in A %s, only in B %s"
                        % (sorted(da.keys() - db.keys())[:5], sorted(db.keys() - da.keys())[:5]))
    for k in sorted(da.keys() & db.keys()):
        x, y = da[k], db[k]
        if x.shape != y.shape or x.dtype != y.dtype or x.tobytes() != y.tobytes():
            problems.append("dataset %s differs" % k)
    for x in sorted(p.name for p in a.glob("*.xdmf")):
        if (a / x).read_text() != (b / x).read_text():
            problems.append("%s differs" % x)
    fa, fb = figures(a), figures(b)
    for k in sorted(fa.keys() | fb.keys()):
        if fa.get(k) != fb.get(k):
            problems.append("summary %s: %r vs %r" % (k, fa.get(k), fb.get(k)))
    print("%d datasets compared, %d differences" % (len(da), len(problems)))
    for p in problems[:20]:
        print("  " + p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
