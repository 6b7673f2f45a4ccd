#!/usr/bin/env bash
# benches/scripts/ab.sh OLD NEW [ROUNDS [CASE...]]: the same runs of two sph1d binaries,
# alternating, ROUNDS times (default 4), printing each run's particle-updates/s and, at
# the end, the median of each binary and their ratio NEW/OLD per case. A CASE is
# "label|arguments of sph1d run"; the default cases are the seed, N = 36 000 at k = 64
# and k = 8, and sod-matched, all on 2 threads.
old=$1; new=$2; rounds=${3:-4}; shift 3 2>/dev/null
cases=("$@")
if [ ${#cases[@]} -eq 0 ]; then
  cases=("seed|--threads 2"
         "36000|--threads 2 --particles 36000 --t-end 6e-3 --snapshot-every 1"
         "k8|--threads 2 --particles 36000 --neighbors 8 --t-end 2e-3 --snapshot-every 1"
         "sod-matched|sod-matched --threads 2")
fi
# One temporary folder for the results and the runs, removed however the script ends.
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
results=$tmp/results
run() { local bin=$1 label=$2; shift 2; local d=$tmp/run
  if "$bin" run --quiet --out $d/r "$@" >/dev/null 2>&1; then
    python3 -c "import json;s=json.load(open('$d/r/summary.json'));print('%-22s %9.3e' % ('$label', s['particle_updates_per_second']))" | tee -a "$results"
  else echo "$label: run failed"; fi
  rm -rf $d; }
for r in $(seq 1 $rounds); do
  echo "== round $r $(date +%T) load $(cut -d' ' -f1 /proc/loadavg)"
  for case in "${cases[@]}"; do
    label=${case%%|*}; args=${case#*|}
    run $old "old $label" $args; run $new "new $label" $args
  done
done
echo "== medians (particle-updates/s) and ratio new/old"
python3 - "$results" <<'PY'
import sys, statistics, collections
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    which, label, value = line.split()
    runs[(which, label)].append(float(value))
for label in dict.fromkeys(l for _, l in runs):
    old, new = statistics.median(runs[("old", label)]), statistics.median(runs[("new", label)])
    print(f"{label:<14} old {old:9.3e}  new {new:9.3e}  ratio {new / old:5.3f}")
PY
