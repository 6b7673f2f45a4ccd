"""A Markdown table of finished `sph1d run` folders (the Toro tables of docs/accuracy.md).

    python3 docs/figures/summary_table.py LABEL=DIR ...

One row per run from its summary.json: steps, the L1 norms of rho, v, P and u (— for a
scene without an exact solution), the
relative energy change and the momentum change relative to sum m|v|; and the smallest
density of its last snapshot. Needs numpy.
"""
import glob
import json
import sys

import numpy as np

print("| run | steps | L1(ρ) | L1(v) | L1(P) | L1(u) | min ρ | ΔE/E | Δp/Σm\\|v\\| |")
print("|---|---|---|---|---|---|---|---|---|")
for arg in sys.argv[1:]:
    label, folder = arg.rsplit("=", 1)
    s = json.load(open(f"{folder}/summary.json"))
    last = sorted(glob.glob(f"{folder}/snapshot_*.npy"))[-1]
    rho_min = float(np.load(last)[()]["rho"].min())
    l1 = s.get("l1")  # none without an exact solution
    cells = [f"{l1[q]:.3e}" if l1 else "—" for q in ("rho", "v", "p", "u")]
    print(
        f"| {label} | {s['steps']} | " + " | ".join(cells)
        + f" | {rho_min:.3g} | {s['energy_relative_change']:.1e}"
        + f" | {s['momentum_relative_change']:.1e} |"
    )
