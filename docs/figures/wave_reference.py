"""The sound wave's references: the exact simple wave against its linear limit.

Solves the simple wave of src/exact/wave.rs independently (numpy, Newton on the
characteristics), checks it against `sph1d exact sound-wave --csv`, and prints the L1
distance between the linear travelling wave and the exact wave at t = 1 for several
amplitudes A, relative to the amplitude c0 A of v: the error a run would be charged
if it were compared with the linear solution.

    python3 docs/figures/wave_reference.py SPH1D
"""
import subprocess
import sys
import tempfile

import numpy as np

GAMMA, RHO0, P0, T, N = 5.0 / 3.0, 1.0, 0.6, 1.0, 3200
C0 = np.sqrt(GAMMA * P0 / RHO0)
K = 2.0 * np.pi


def initial(xi, amplitude):
    ratio = 1.0 + amplitude * np.sin(K * xi)
    c = C0 * ratio ** (0.5 * (GAMMA - 1.0))
    return RHO0 * ratio, 2.0 * (c - C0) / (GAMMA - 1.0), c


def exact(x, t, amplitude):
    xi = x - C0 * t
    for _ in range(50):
        ratio = 1.0 + amplitude * np.sin(K * xi)
        _, v, c = initial(xi, amplitude)
        slope = 0.5 * (GAMMA + 1.0) * C0 * ratio ** (0.5 * (GAMMA - 3.0)) * amplitude * K
        slope *= np.cos(K * xi)
        residual = xi + (v + c) * t - x
        xi = xi - residual / (1.0 + slope * t)
    rho, v, _ = initial(xi, amplitude)
    return rho, v


def linear(x, t, amplitude):
    wave = amplitude * np.sin(K * (x - C0 * t))
    return RHO0 * (1.0 + wave), C0 * wave


def main():
    sph1d = sys.argv[1] if len(sys.argv) > 1 else "sph1d"
    x = (np.arange(N) + 0.5) / N
    with tempfile.TemporaryDirectory() as folder:
        out = f"{folder}/exact.csv"
        subprocess.run(
            [sph1d, "exact", "sound-wave", "--time", str(T), "--points", str(N),
             "--csv", "--out", out],
            check=True, capture_output=True,
        )
        table = np.genfromtxt(out, delimiter=",", names=True)
    rho, v = exact(table["x"], T, 1e-4)
    gap = max(np.abs(rho - table["rho"]).max(), np.abs(v - table["v"]).max())
    assert gap < 1e-14, f"sph1d's exact wave differs from this one by {gap}"
    print(f"sph1d exact sound-wave agrees with this solver to {gap:.1e}\n")
    print("| A | L1(v) linear - exact | relative to c0 A | L1(rho) linear - exact |")
    print("|---|---|---|---|")
    for amplitude in [1e-4, 1e-3, 1e-2]:
        rho, v = exact(x, T, amplitude)
        rho_lin, v_lin = linear(x, T, amplitude)
        l1_v = np.abs(v - v_lin).mean()
        l1_rho = np.abs(rho - rho_lin).mean()
        print(f"| {amplitude:.0e} | {l1_v:.3e} | {l1_v / (C0 * amplitude):.2e} | {l1_rho:.3e} |")


if __name__ == "__main__":
    main()
