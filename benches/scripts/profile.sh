#!/usr/bin/env bash
# benches/scripts/profile.sh [BIN] [ROUNDS]: where a step's time goes. Runs the seed, N =
# 36 000 at k = 64 and k = 8, and sod-matched on 1 and 2 threads, ROUNDS times (default
# 3), with `BIN run --quiet` (default target/release/sph1d), and prints one Markdown row
# per case and thread count: the medians of summary.json's step_seconds per part
# (drift with the opening kick, smoothing lengths, density with the equation of state,
# forces, closing kick) and of the whole step loop, in ns per particle per step.
# Needs python3 (standard library only).
set -euo pipefail
bin=${1:-target/release/sph1d}; rounds=${2:-3}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cases=("seed|sod" "36000 k=64|--particles 36000 --t-end 6e-3 --snapshot-every 1"
       "36000 k=8|--particles 36000 --neighbors 8 --t-end 2e-3 --snapshot-every 1"
       "sod-matched|sod-matched")
for r in $(seq 1 "$rounds"); do
  for case in "${cases[@]}"; do
    label=${case%%|*}; args=${case#*|}
    for threads in 1 2; do
      rm -rf "$tmp/r"
      # shellcheck disable=SC2086
      "$bin" run --quiet --threads "$threads" --out "$tmp/r" $args >/dev/null
      python3 - "$tmp/r/summary.json" "$label" "$threads" >>"$tmp/rows" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
per = 1e9 / (s["particles"] * s["steps"])
parts = [s["step_seconds"][k] * per for k in ("drift", "smoothing", "density", "forces", "kick")]
print("\t".join([sys.argv[2], sys.argv[3]] + ["%.2f" % p for p in parts + [s["wall_seconds"] * per]]))
PY
    done
  done
done
python3 - "$tmp/rows" <<'PY'
import statistics, sys
rows = {}
for line in open(sys.argv[1]):
    label, threads, *values = line.rstrip("\n").split("\t")
    rows.setdefault((label, threads), []).append([float(v) for v in values])
print("| case | threads | drift | smoothing | density+EOS | forces | kick | step (ns/particle) |")
print("|---|---:|---:|---:|---:|---:|---:|---:|")
for (label, threads), runs in rows.items():
    medians = [statistics.median(column) for column in zip(*runs)]
    print(f"| {label} | {threads} | " + " | ".join("%.1f" % m for m in medians) + " |")
PY
