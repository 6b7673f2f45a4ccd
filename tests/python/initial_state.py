"""Writes a Sod initial state with numpy for `initial = "state.npy"` (docs/scenes.md):
python3 tests/python/initial_state.py FOLDER writes FOLDER/state.npy and FOLDER/scene.toml.
"""
import pathlib
import sys

import numpy as np

folder = pathlib.Path(sys.argv[1])
folder.mkdir(parents=True, exist_ok=True)
n = 1000
x = (np.arange(n) + 0.5) / n
fields = [(name, "<f8", (n,)) for name in ("x", "v", "m", "u")]
state = np.zeros((), dtype=fields)
state["x"], state["v"] = x, 0.0
state["m"] = 1.0 / n
state["u"] = np.where(x < 0.5, 2.5, 2.0)
np.save(folder / "state.npy", state)
(folder / "scene.toml").write_text(
    'name = "from-numpy"\nlength = 1.0\ninitial = "state.npy"\nt_end = 0.02\n'
    "snapshot_every = 0.01\n[sph]\nneighbors = 16\n"
)
