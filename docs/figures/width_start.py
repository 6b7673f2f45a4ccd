"""How far a smoothed start is from the sharp one at t = 0 (docs/accuracy.md, "A smoothed
start").

    python3 docs/figures/width_start.py SNAPSHOT ...

For each `snapshot_0000.npy` of a two-state run, the smoothed profile of its scene's
`interface_width` w (the cumulative cubic spline S over x_c ± w dx_L at x0 and at
0 = L, written here from its formula, not taken from sph1d) against the sharp start,
over the scene's `l1_window` W = (A, B), for rho, v, P and u: the continuum L1
(1/|W|) ∫_W |q_smooth - q_sharp| dx, by 20-point Gauss-Legendre between the spline's
knots (the snapshot gives the scene only).

Needs numpy.
"""
import sys
import tomllib

import numpy as np


def cumulative(xi):
    """S(xi) = integral of the M4 cubic spline W(s, 1) from -inf to xi."""
    a = np.abs(xi)
    tail = (np.maximum(2 - a, 0) ** 4 - 4 * np.maximum(1 - a, 0) ** 4) / 24
    return np.where(xi >= 0, 1 - tail, tail)


def scale(scene):
    """h_s = w dx_L / 2, with dx_L = x0 / N_L the placement's left spacing."""
    length, x0 = scene["length"], scene["interface"]
    left, right = scene["left"]["density"] * x0, scene["right"]["density"] * (length - x0)
    fraction = left / (left + right)
    if scene.get("placement") == "equal-spacing":
        fraction = x0 / length
    n_left = round(scene["particles"] * fraction)
    return 0.5 * scene.get("interface_width", 0.0) * x0 / n_left


def profiles(scene, x):
    """(smoothed, sharp): arrays of rho, v, P, u at x in [0, L)."""
    length, x0, gamma = scene["length"], scene["interface"], scene.get("gamma", 1.4)
    left, right = scene["left"], scene["right"]
    h = scale(scene)
    if h > 0:
        sigma = cumulative((x - x0) / h) + cumulative(-x / h) + cumulative((length - x) / h) - 1
    else:
        sigma = (x >= x0).astype(float)
    sharp = (x >= x0).astype(float)
    out = []
    for s in (sigma, sharp):
        q = {k: left[k] + (right[k] - left[k]) * s for k in ("density", "velocity", "pressure")}
        u = q["pressure"] / ((gamma - 1) * q["density"])
        out.append(np.array([q["density"], q["velocity"], q["pressure"], u]))
    return out


def continuum(scene, lower, upper):
    """(1/|W|) ∫_W |q_smooth - q_sharp| dx for the four quantities."""
    length, x0, h = scene["length"], scene["interface"], scale(scene)
    nodes, weights = np.polynomial.legendre.leggauss(20)
    knots = {lower, upper}
    for centre in (0.0, x0, length):
        knots.update(centre + k * h for k in (-2, -1, 0, 1, 2))
    knots = sorted(k for k in knots if lower <= k <= upper)
    total = np.zeros(4)
    for a, b in zip(knots[:-1], knots[1:]):
        x = 0.5 * (a + b) + 0.5 * (b - a) * nodes
        smooth, sharp = profiles(scene, x)
        total += (np.abs(smooth - sharp) * weights).sum(axis=1) * 0.5 * (b - a)
    return total / (upper - lower)


print("| w | L1(ρ) | L1(v) | L1(P) | L1(u) |")
print("|---|---|---|---|---|")
for path in sys.argv[1:]:
    s = np.load(path, mmap_mode="r")
    scene = tomllib.loads(s["scene"].item().decode())
    cells = [f"{v:.3e}" for v in continuum(scene, *scene["l1_window"])]
    print(f"| {scene.get('interface_width', 0)} | " + " | ".join(cells) + " |")
