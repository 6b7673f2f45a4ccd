"""Regenerates the table of the finite-volume reference's convergence in docs/accuracy.md
and compares it with the doc (standard library only; CI runs it).

    python3 docs/figures/reference_table.py [--write] [--sph1d BINARY]

For each scene and cell count M, `sph1d reference SCENE --cells M` solves the scene to
its end time and `sph1d compare` gives the L1 norms of the solve against the exact
solution over the scene's `l1_window`; the order p is the least-squares slope of
log L1 against log M. The solves are deterministic (the same bit for bit on any thread
count), so the rows must be the doc's, line for line, under the line
`<!-- table: reference-convergence -->`. A difference is printed and the exit code is
1; `--write` puts the regenerated rows into the doc instead.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_tables import doc_rows  # noqa: E402

DOC = "docs/accuracy.md"
MARKER = "<!-- table: reference-convergence -->"
CELLS = [200, 400, 800, 1600, 3200]
# (scene, quantity)
SERIES = [("sod", "rho"), ("toro1", "rho"), ("toro2", "rho"), ("toro3", "rho"),
          ("toro4", "rho"), ("toro5", "rho"), ("sound-wave", "v")]
NAMES = {"rho": "ρ", "v": "v", "p": "P", "u": "u"}


def l1_norms(binary, scene, cells, work):
    """The L1 norms of the reference solve of `scene` on `cells` cells."""
    out = os.path.join(work, f"{scene}_{cells}.npy")
    json_out = os.path.join(work, f"{scene}_{cells}.json")
    for args in (["reference", scene, "--cells", str(cells), "-o", out],
                 ["compare", out, "-o", json_out]):
        done = subprocess.run([binary, *args], capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"sph1d {' '.join(args)} failed:\n{done.stderr}")
    return json.load(open(json_out, encoding="utf-8"))["l1"]


def order(errors):
    """The least-squares slope p of log L1 = c - p log M."""
    xs = [math.log(m) for m in CELLS]
    ys = [math.log(e) for e in errors]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    return -slope


def rows(binary):
    """The table's Markdown lines."""
    lines = ["| scene | L1 of | " + " | ".join(f"M = {m}" for m in CELLS) + " | order p |",
             "|---|---|" + "---:|" * (len(CELLS) + 1)]
    with tempfile.TemporaryDirectory() as work:
        norms = {}
        for scene in dict.fromkeys(scene for scene, _ in SERIES):
            norms[scene] = [l1_norms(binary, scene, m, work) for m in CELLS]
        for scene, quantity in SERIES:
            errors = [n[quantity] for n in norms[scene]]
            cells = " | ".join(f"{e:.3e}" for e in errors)
            lines.append(f"| `{scene}` | {NAMES[quantity]} | {cells} | {order(errors):.2f} |")
    return lines


def main(argv):
    write = "--write" in argv
    binary = "target/release/sph1d"
    if "--sph1d" in argv:
        binary = argv[argv.index("--sph1d") + 1]
    generated = rows(binary)
    text = open(DOC, encoding="utf-8").read()
    if MARKER not in text:
        print(f"{DOC} has no line `{MARKER}`")
        return 1
    lines, at, end = doc_rows(text, MARKER)
    if lines[at:end] == generated:
        print(f"reference-convergence: {DOC} matches")
        return 0
    if write:
        lines[at:end] = generated
        open(DOC, "w", encoding="utf-8").write("\n".join(lines))
        print(f"reference-convergence: {DOC} rewritten")
        return 0
    print(f"reference-convergence: {DOC} differs:")
    for line in lines[at:end]:
        if line not in generated:
            print(f"  doc:  {line}")
    for line in generated:
        if line not in lines[at:end]:
            print(f"  made: {line}")
    return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
