"""The table of docs/time-step.md from the runs `bash docs/figures/make.sh` makes.

    python3 docs/figures/time_step.py LABEL=DIR ...

Each DIR is a finished `sph1d run sod` folder. Prints one Markdown row per run: the
steps (summary.json), the particles out of order at the last snapshot (descents of `id`
along x, less the one at the periodic wrap) and the mean and standard deviation of rho
on the plateau 0.61 < x < 0.655. Needs numpy.
"""
import json
import sys

import numpy as np

for arg in sys.argv[1:]:
    label, folder = arg.rsplit("=", 1)
    steps = json.load(open(f"{folder}/summary.json"))["steps"]
    s = np.load(f"{folder}/snapshot_0010.npy")[()]
    order = np.argsort(s["x"])
    ids = s["id"][order].astype(np.int64)
    descents = int(np.sum(np.diff(ids) < 0)) - 1
    plateau = (s["x"] > 0.61) & (s["x"] < 0.655)
    rho = s["rho"][plateau]
    print(f"| {label} | {steps} | {descents} | {rho.mean():.5f} ± {rho.std():.5f} |")
