#!/usr/bin/env bash
# benches/scripts/suite.sh BIN [ROUNDS]: sph1d's speed beside a reference, alternating sph1d (BIN) and
# the minimal reference step of ../shared/limit (built as its README says; SPHLIMIT=path
# for another build), ROUNDS times (default 5). Prints particle-updates/s per run.
bin=$1; rounds=${2:-5}
# The runs' temporary folder, removed however the script ends.
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
run() { local label=$1; shift; local d=$tmp/run
  "$bin" run --quiet --out $d/r "$@" >/dev/null 2>&1 || echo "$label: run failed"
  python3 -c "import json;s=json.load(open('$d/r/summary.json'));print('%-22s %9.3e' % ('$label', s['particle_updates_per_second']))"
  rm -rf $d; }
ref() { local label=$1 ns=$2 key=$3; shift 3
  env "$@" "${SPHLIMIT:-../shared/limit/target/release/sphlimit}" --ns $ns --target 0.3 --skip stream,grid,brute 2>&1 | grep -E "^FULL STEP $key" | python3 -c "
import sys,re
l=sys.stdin.read(); m=re.findall(r'([0-9.]+e[0-9]+) particle-updates/s', l); print('%-22s %9.3e' % ('$label', float(m[-1])))"; }
for r in $(seq 1 $rounds); do
  echo "== round $r $(date +%T) load $(cut -d' ' -f1 /proc/loadavg)"
  run "seed T2" --threads 2; run "seed T1" --threads 1; ref "ref SPMD 3600" 3600 SPMD
  run "36000 T2" --threads 2 --particles 36000 --t-end 6e-3 --snapshot-every 1
  run "36000 T1" --threads 1 --particles 36000 --t-end 6e-3 --snapshot-every 1
  ref "ref T2 36000" 36000 T2
  run "k8 T2" --threads 2 --particles 36000 --neighbors 8 --t-end 2e-3 --snapshot-every 1
  run "sod-matched T2" sod-matched --threads 2; ref "ref T2 7200 eta1" 7200 T2 SPHLIMIT_ETA=1.0
done
