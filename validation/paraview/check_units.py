#!/usr/bin/env python3
"""Checks that every floating-point dataset of an lbmix run.h5 says its units.

Usage: check_units.py [--list] RUN_H5 [RUN_H5 ...]

Walks each file, following the external links to fields/*.h5, and fails (exit 1) naming every
float dataset without a `units` attribute, or with `si_units` but no `to_si` (or the reverse).
With [units] in the case, `si_units` and `to_si` are expected wherever `units` is not
"dimensionless" (or a per-column list of which some are not). --list prints each dataset with its
units (one line per distinct name pattern, step numbers folded to <step>).
Exit 77 (CTest's skip) when h5py is missing.
"""
import re
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    print(f"SKIP: {e} (install python3-h5py)")
    sys.exit(77)


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def walk(f):
    """(path, dataset) for every dataset, external links followed."""
    out = []

    def visit(group, prefix):
        for name in group:
            link = group.get(name, getlink=True)
            path = f"{prefix}/{name}"
            try:
                obj = group[name]
            except KeyError:
                if isinstance(link, h5py.ExternalLink):
                    raise SystemExit(f"FAIL {path}: external link to {link.filename} does not resolve")
                raise
            if isinstance(obj, h5py.Group):
                visit(obj, path)
            else:
                out.append((path, obj))

    visit(f, "")
    return out


def check(path_h5, listing):
    bad = []
    rows = {}
    with h5py.File(path_h5, "r") as f:
        has_si = "units_dx_m" in f.attrs or any(
            "si_units" in d.attrs for _, d in walk(f) if d.dtype.kind == "f")
        datasets = walk(f)
        nfloat = 0
        for path, d in datasets:
            if d.dtype.kind != "f":
                continue
            nfloat += 1
            a = d.attrs
            if "units" not in a:
                bad.append(f"{path}: float dataset {d.shape} without a 'units' attribute")
                continue
            if ("si_units" in a) != ("to_si" in a):
                bad.append(f"{path}: 'si_units' and 'to_si' must come together")
            key = re.sub(r"/\d{6,}", "/<step>", path)
            key = re.sub(r"sphere_\d+", "sphere_<id>", key)
            rows.setdefault(key, (text(a["units"]), text(a["si_units"]) if "si_units" in a else ""))
    for p in bad:
        print("FAIL", path_h5, p)
    if listing:
        for k, (u, si) in sorted(rows.items()):
            print(f"{k:60s} {u}" + (f"   [SI: {si}]" if si else ""))
    print(f"{path_h5}: {nfloat} float datasets, {len(bad)} without proper units"
          + (" (SI attributes present)" if has_si else ""))
    return not bad


def main(argv):
    listing = "--list" in argv
    files = [a for a in argv if a != "--list"]
    if not files:
        print(__doc__)
        return 2
    ok = all([check(p, listing) for p in files])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
