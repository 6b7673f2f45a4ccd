#!/usr/bin/env python3
"""Compares the snapshots of two runs of one scene, field by field: how far apart they
are relative to each field's scale, and the runs' L1 norms against the exact solution.

    python3 tests/golden/roundoff.py OLD_FOLDER NEW_FOLDER

A change of the loops' arithmetic that is meant (a different order of a sum) moves the
golden digests; before they are regenerated, the old and new binaries run the moved
cases and this script shows that the runs agree to round-off grown over the steps (the
largest difference, relative to the field's largest magnitude, printed per snapshot),
with the same step count and L1 norms to the digits summary.json gives.
"""
import json
import pathlib
import sys

import numpy as np


def main(old, new):
    old, new = pathlib.Path(old), pathlib.Path(new)
    snaps = sorted(p.name for p in old.glob("snapshot_*.npy"))
    if not snaps or snaps != sorted(p.name for p in new.glob("snapshot_*.npy")):
        sys.exit("the two folders do not hold the same snapshots")
    worst = 0.0
    for name in snaps:
        a, b = np.load(old / name), np.load(new / name)
        if a["step"] != b["step"] or a["time"] != b["time"]:
            sys.exit(f"{name}: step/time differ: {a['step']} {a['time']} vs {b['step']} {b['time']}")
        # Same particles in the same order (the slots are sorted by position; ids tell).
        order_a, order_b = np.argsort(a["id"]), np.argsort(b["id"])
        row = []
        for field in ("x", "v", "u", "rho", "p", "h", "a", "dudt", "vsig"):
            fa, fb = a[field][order_a], b[field][order_b]
            scale = max(np.abs(fa).max(), np.finfo(float).tiny)
            d = np.abs(fa - fb).max() / scale
            if field in ("x", "v", "u", "rho", "p", "h"):
                worst = max(worst, d)
            row.append(f"{field} {d:.1e}")
        print(f"{name} t={a['time']:.4g} step {a['step']}: " + ", ".join(row))
    sa = json.loads((old / "summary.json").read_text())
    sb = json.loads((new / "summary.json").read_text())
    for key in ("steps",):
        print(f"{key}: {sa.get(key)} vs {sb.get(key)}")
    for key in sorted(k for k in sa.get("l1", {})):
        print(f"L1 {key}: {sa['l1'][key]:.6e} vs {sb['l1'][key]:.6e}")
    print(f"largest relative difference of the state (x, v, u, rho, P, h): {worst:.1e}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(*sys.argv[1:])
