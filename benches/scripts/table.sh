#!/usr/bin/env bash
# benches/scripts/table.sh [BIN] [ROUNDS] [FINDER]: the speed table of docs/performance.md.
# Runs each case ROUNDS times (default 3) with `BIN run --quiet` (default
# target/release/sph1d) and prints one Markdown row per case: the median of
# summary.json's particle_updates_per_second, and the peak resident set
# (/usr/bin/time -v) divided by N. FINDER (grid or sort) runs only that finder's cases.
# Needs python3 (standard library only).
set -euo pipefail
bin=${1:-target/release/sph1d}; rounds=${2:-3}; only=${3:-}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# finder N k threads t_end (about 100-300 steps, or a few at N = 3.6e6)
cases=(
  "grid 3600 64 1 0.1" "grid 3600 64 2 0.1" "grid 3600 8 1 0.02" "grid 3600 8 2 0.02"
  "grid 36000 64 1 4e-3" "grid 36000 64 2 4e-3" "grid 36000 8 1 1e-3" "grid 36000 8 2 1e-3"
  "grid 360000 64 2 3e-4" "grid 360000 8 2 5e-5" "grid 3600000 64 2 2e-6"
  "sort 3600 64 1 0.005" "sort 3600 64 2 0.005" "sort 3600 8 2 0.001"
)
echo "| finder | N | k | threads | steps | particle-updates/s | bytes/particle |"
echo "|---|---:|---:|---:|---:|---:|---:|"
for c in "${cases[@]}"; do
  read -r finder n k threads tend <<<"$c"
  [ -z "$only" ] || [ "$only" = "$finder" ] || continue
  for r in $(seq 1 "$rounds"); do
    rm -rf "$tmp/r"
    /usr/bin/time -f %M -o "$tmp/rss" "$bin" run sod --quiet --finder "$finder" \
      --particles "$n" --neighbors "$k" --threads "$threads" --t-end "$tend" \
      --snapshot-every "$tend" --out "$tmp/r" >/dev/null
    python3 -c "import json;s=json.load(open('$tmp/r/summary.json'));print(s['steps'],s['particle_updates_per_second'],int(open('$tmp/rss').read().split()[-1])*1024/$n)" >>"$tmp/rows"
  done
  python3 - "$tmp/rows" "$finder" "$n" "$k" "$threads" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
steps = rows[0][0]
ups = statistics.median(float(r[1]) for r in rows)
mem = statistics.median(float(r[2]) for r in rows)
f, n, k, t = sys.argv[2:]
print(f"| {f} | {int(n):,} | {k} | {t} | {steps} | {ups:.2e} | {mem:.0f} |".replace(",", " "))
PY
  rm -f "$tmp/rows"
done
