"""Checks a snapshot written by sph1d with numpy alone (run by .ci/run).

Usage: python3 tests/python/check_snapshot.py SNAPSHOT.npy N

Loads the file memory-mapped, checks the field names, dtypes, contiguity and the
particle count N (with the optional `alpha` column exactly when the scene uses a viscosity
switch, its values in [alpha_min, alpha_max]), the `provenance` JSON (version, commit,
lane form, thread count), the closing `crc32` field against zlib's CRC-32 of every other
field, the equation of state P = (gamma - 1) rho u and c^2 = gamma P / rho to
1e-12 relative, and that numpy's own re-save of the record is byte-identical to the file.
The block between the README markers is quoted verbatim in README.md (a Rust test,
tests/snapshot_format.rs, keeps the two in sync).
"""

import json
import os
import re
import sys
import tempfile
import zlib

path, n_expected = sys.argv[1], int(sys.argv[2])

# README example begins
import numpy as np

s = np.load(path, mmap_mode="r")  # one record, memory-mapped: nothing is copied
x, v, rho, u, p = s["x"], s["v"], s["rho"], s["u"], s["p"]  # float64 arrays, length N
time, gamma = float(s["time"]), float(s["gamma"])
scene = s["scene"].item().decode()  # the scene TOML that produced this run
order = np.argsort(x)  # rows are in cyclic position order; sort to plot against x
# README example ends

FLOAT_FIELDS = ["x", "v", "u", "m", "rho", "p", "c", "h", "a", "dudt", "vsig"]


def sph_key(key):  # the stored scene writes every key, defaults included
    found = re.search(rf"^{key} = (\S+)$", scene, re.MULTILINE)
    assert found, f"the stored scene has no `{key}`"
    return found.group(1)


switched = sph_key("viscosity") != '"constant"'
if switched:
    FLOAT_FIELDS.append("alpha")
checksummed = [
    "time", "step", "gamma", "length", *FLOAT_FIELDS, "id", "neighbors", "scene", "provenance"
]
names = [*checksummed, "crc32"]
assert s.shape == (), s.shape
assert list(s.dtype.names) == names, s.dtype.names
for name, kind in [("time", "<f8"), ("step", "<u8"), ("gamma", "<f8"), ("length", "<f8")]:
    assert s[name].dtype == np.dtype(kind) and s[name].shape == (), (name, s[name].dtype)
for name, kind in [*((f, "<f8") for f in FLOAT_FIELDS), ("id", "<u4"), ("neighbors", "<u4")]:
    column = s[name]
    assert column.dtype == np.dtype(kind), (name, column.dtype)
    assert column.shape == (n_expected,), (name, column.shape)
    assert column.flags["C_CONTIGUOUS"] and column.flags["ALIGNED"], name
assert s["scene"].dtype.kind == "S"
assert s["provenance"].dtype == np.dtype("S256"), s["provenance"].dtype
made = json.loads(s["provenance"].item())
assert sorted(made) == ["commit", "lanes", "threads", "version"], made
assert made["lanes"] in ("avx512", "avx2", "portable") and made["threads"] >= 1, made
crc = s["crc32"]
assert crc.dtype == np.dtype("<u4") and crc.shape == (len(checksummed),), (crc.dtype, crc.shape)
for name, stored in zip(checksummed, crc):
    assert zlib.crc32(s[name].tobytes()) == int(stored), f"CRC-32 of {name} differs"
assert f"particles = {n_expected}\n" in scene, scene
assert np.array_equal(np.sort(s["id"]), np.arange(n_expected, dtype=np.uint32))
assert time >= 0.0 and gamma > 1.0
if switched:
    low, high = float(sph_key("alpha_min")), float(sph_key("alpha_max"))
    alpha = s["alpha"]
    assert np.all((alpha >= low) & (alpha <= high)), (float(alpha.min()), float(alpha.max()))

pressure = (gamma - 1.0) * rho * u
worst = float(np.max(np.abs(p - pressure) / np.abs(pressure)))
assert worst < 1e-12, f"P = (gamma - 1) rho u violated by {worst:.3e} (relative)"
sound = np.sqrt(gamma * p / rho)
worst_c = float(np.max(np.abs(s["c"] - sound) / sound))
assert worst_c < 1e-12, f"c = sqrt(gamma P / rho) violated by {worst_c:.3e} (relative)"

with tempfile.TemporaryDirectory() as folder:
    copy = os.path.join(folder, "resaved.npy")
    np.save(copy, np.load(path))
    with open(path, "rb") as a, open(copy, "rb") as b:
        assert a.read() == b.read(), "numpy's re-save of the snapshot differs from the file"

print(
    f"{path}: numpy {np.__version__} reads N = {x.size} at t = {time}, step {int(s['step'])}"
    f"{' with alpha' if switched else ''}, written by sph1d {made['version']} "
    f"({made['commit']}, {made['lanes']} lanes, {made['threads']} threads); "
    f"P = (gamma-1) rho u to {worst:.1e}, c to {worst_c:.1e}; numpy re-save identical"
)
