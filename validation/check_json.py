#!/usr/bin/env python3
"""Checks figures in a flat JSON file (the --json output of an lbmix subcommand) against bounds.

Usage: check_json.py FILE 'key <= value' ['key >= value' ...]
Prints each figure with its bound and exits 1 if any bound fails (2 if a key is missing), so
that CTest reports the validation case as failed.
"""
import json
import operator
import sys

OPS = {"<=": operator.le, ">=": operator.ge, "<": operator.lt, ">": operator.gt}


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    with open(argv[1]) as f:
        figures = json.load(f)
    failed = False
    for cond in argv[2:]:
        parts = cond.split()
        if len(parts) != 3 or parts[1] not in OPS:
            print(f"bad condition '{cond}'")
            return 2
        key, op, bound = parts[0], parts[1], float(parts[2])
        if key not in figures or figures[key] is None:
            print(f"{key}: missing in {argv[1]}")
            return 2
        value = float(figures[key])
        ok = OPS[op](value, bound)
        failed |= not ok
        print(f"{key} = {value:.6g}  (required {op} {bound:g})  {'ok' if ok else 'FAILED'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
