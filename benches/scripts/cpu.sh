#!/usr/bin/env bash
# benches/scripts/cpu.sh OLD NEW [ROUNDS]: the user CPU seconds of the same one-thread
# runs of two sph1d binaries, alternating, ROUNDS times (default 3), and per case the
# median of each and their ratio OLD/NEW. CPU time, unlike wall time, hardly moves
# when other jobs share the machine. Cases: the seed (N = 3600, k = 64), N = 36 000 at
# k = 64 and at k = 8. OLD_LANES and NEW_LANES, when set, force each binary's lane form
# (SPH1D_LANES), e.g. `OLD_LANES=portable NEW_LANES=avx512 cpu.sh BIN BIN`.
set -euo pipefail
old=$1; new=$2; rounds=${3:-3}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cases=("seed|" "36000 k64|--particles 36000 --t-end 4e-3 --snapshot-every 4e-3"
  "36000 k8|--particles 36000 --neighbors 8 --t-end 1e-3 --snapshot-every 1e-3")
cpu() { env ${3:+SPH1D_LANES=$3} /usr/bin/time -f "%U %S" -o "$tmp/t" "$1" run sod --quiet \
  --threads 1 --overwrite --out "$tmp/r" $2 >/dev/null; awk '{print $1 + $2}' "$tmp/t"; }
echo "| case | OLD CPU s | NEW CPU s | OLD / NEW |"
echo "|---|---:|---:|---:|"
for c in "${cases[@]}"; do
  label=${c%%|*}; args=${c#*|}; : >"$tmp/old"; : >"$tmp/new"
  for r in $(seq 1 "$rounds"); do
    cpu "$old" "$args" "${OLD_LANES:-}" >>"$tmp/old"; cpu "$new" "$args" "${NEW_LANES:-}" >>"$tmp/new"
  done
  python3 - "$label" "$tmp/old" "$tmp/new" <<'PY'
import statistics, sys
label, a, b = sys.argv[1], *(statistics.median(map(float, open(p))) for p in sys.argv[2:])
print(f"| {label} | {a:.2f} | {b:.2f} | {a / b:.2f} |")
PY
done
