#!/usr/bin/env bash
# bash docs/figures/make.sh [PART...]: regenerates every figure under docs/ and prints
# the tables of docs/accuracy.md, docs/time-step.md and docs/studies.md into
# output/figures/tables.md (the runs stay in output/figures/). PARTS (default: all, in
# this order): profiles scaling convergence sweep-sod sweep-kernels sweep-density
# sweep-reconstruction sweep-options sweep-eta time-step recommended phase width toro
# smooth blast; each writes
# output/figures/tables-PART.md, and tables.md joins them. REDRAW=1 redraws the sweep
# figures from the sweeps already run (after a change to the plotting code), and runs
# only those not run yet.
# Builds sph1d (SPH1D=BINARY uses that binary instead), then uses only sph1d, and
# Python: the standard library for the sweep
# tables, numpy (installed with pip into output/figures/venv) for the others.
# Takes about 15 minutes on 2 quiet cores. The timings (the x axes of the sweep and
# scaling figures) depend on the machine and its load; L1 norms and step counts do not.
set -euo pipefail
cd "$(dirname "$0")/../.."
if [ -n "${SPH1D:-}" ]; then sph1d=$SPH1D; else cargo build --release; sph1d=target/release/sph1d; fi
work=output/figures
mkdir -p "$work"
parts=("$@")
[ ${#parts[@]} -gt 0 ] || parts=(profiles scaling convergence sweep-sod sweep-kernels
  sweep-density sweep-reconstruction sweep-options sweep-eta time-step recommended phase width
  toro smooth blast)

out=/dev/null
# sod-matched's density-mode settings (docs/accuracy.md, "Recommended settings"), the
# base of the density, viscosity and reconstruction sweeps.
density=(--set sph.smoothing=density --set sph.eta=1.0 --set sph.alpha=0.25 --set sph.beta=2)
table() { # TITLE CSV COLUMN...
  local title=$1; shift
  { echo "### $title"; echo; python3 docs/figures/sweep_table.py "$@"; echo; } >>"$out"
}
numpy() {
  [ -x "$work/venv/bin/python" ] || python3 -m venv "$work/venv"
  "$work/venv/bin/python" -c "import numpy" 2>/dev/null || "$work/venv/bin/pip" install --quiet numpy
  "$work/venv/bin/python" "$@"
}

profiles() { # README, docs/accuracy.md
  "$sph1d" run sod --quiet --overwrite --out "$work/sod"
  "$sph1d" plot "$work/sod/snapshot_0010.npy" -o docs/sod_t0.1.png
  "$sph1d" run sod-matched --quiet --overwrite --out "$work/sod-matched"
  "$sph1d" plot "$work/sod-matched/snapshot_0001.npy" -o docs/sod_matched_t0.2.png
}

scaling() { # README, docs/performance.md, docs/studies.md
  "$sph1d" scaling --particles 1000,2000,5000,10000,20000,50000,100000,200000,500000,1000000 \
    --steps 3 --out "$work/scaling"
  cp "$work/scaling/scaling.png" docs/scaling.png
  { echo "### scaling"; echo; echo '```'; cat "$work/scaling/scaling.csv"; echo '```'; echo; } >>"$out"
}

# A sweep run as its one shard, then merged: the merge writes sweep.csv, sweep.png and
# the convergence files, so REDRAW=1 redraws them from the runs already made.
sweep() { # DIR SWEEP-ARGS...
  local dir=$1; shift
  [ -n "${REDRAW:-}" ] && [ -f "$dir/shard/shard.json" ] ||
    "$sph1d" sweep "$@" --shard 0/1 --out "$dir/shard"
  "$sph1d" sweep merge "$dir/shard" --out "$dir"
}

convergence() { # docs/studies.md
  sweep "$work/convergence-sod" sod --particles 900,1800,3600,7200 \
    --set sph.smoothing=density --set sph.eta=1.0 --set sph.alpha=0.25 --set sph.beta=2 \
    --set sph.cfl=0.8
  cp "$work/convergence-sod/convergence.png" docs/convergence_sod.png
  table "sod: convergence" "$work/convergence-sod/sweep.csv" particles steps l1_rho l1_v l1_p l1_u
  table "sod: convergence orders" "$work/convergence-sod/convergence.csv" quantity runs order
}

# docs/accuracy.md: each figure is the sweep's sweep.png.
sweep-sod() {
  sweep "$work/sweep-sod" sod --neighbors 4,8,16,32,64 --kernel cubic-spline,wendland-c4
  cp "$work/sweep-sod/sweep.png" docs/sweep_sod.png
  table "sod: neighbours and kernels" "$work/sweep-sod/sweep.csv" \
    neighbors kernel steps l1_rho l1_v l1_p l1_u pareto
}

sweep-kernels() {
  sweep "$work/sweep-matched-kernels" sod-matched --set interface_phase=0 --set sph.smoothing=neighbors \
    --set sph.alpha=1 --set sph.beta=2 --set sph.cfl=0.8 --neighbors 4,8,16 \
    --kernel cubic-spline,quintic-spline,wendland-c2,wendland-c4
  cp "$work/sweep-matched-kernels/sweep.png" docs/sweep_sod_matched.png
  table "sod-matched: neighbours and kernels" "$work/sweep-matched-kernels/sweep.csv" \
    neighbors kernel steps l1_rho
}

sweep-density() {
  sweep "$work/sweep-matched-density" sod-matched --set interface_phase=0 --set sph.eta=1.0 --set sph.alpha=0.25 \
    --set sph.beta=2 --vary sph.smoothing=neighbors,density --vary sph.cfl=0.6,0.8
  cp "$work/sweep-matched-density/sweep.png" docs/sweep_sod_matched_density.png
  table "sod-matched: density against neighbour smoothing" \
    "$work/sweep-matched-density/sweep.csv" neighbors eta sph.smoothing sph.cfl steps l1_rho
}

sweep-reconstruction() {
  sweep "$work/sweep-matched-reconstruction" sod-matched --set interface_phase=0 "${density[@]}" \
    --vary sph.reconstruction=none,van-leer,minmod --vary sph.cfl=0.5,0.8
  cp "$work/sweep-matched-reconstruction/sweep.png" docs/sweep_sod_matched_reconstruction.png
  table "sod-matched: reconstructed viscosity" \
    "$work/sweep-matched-reconstruction/sweep.csv" sph.reconstruction sph.cfl steps \
    l1_rho l1_v l1_p l1_u
}

sweep-options() {
  sweep "$work/sweep-matched-options" sod-matched --set interface_phase=0 "${density[@]}" \
    --vary sph.viscosity=constant,morris-monaghan,cullen-dehnen --vary sph.conductivity=false,true
  table "sod-matched: viscosity switches and conductivity" \
    "$work/sweep-matched-options/sweep.csv" sph.viscosity sph.conductivity steps l1_rho
}

sweep-eta() {
  sweep "$work/sweep-matched-eta" sod-matched --set interface_phase=0 --set sph.smoothing=density \
    --set sph.alpha=0.25 --set sph.beta=2 --vary sph.eta=0.9,1.0,1.1,1.2,1.5,2.0
  table "sod-matched: eta" "$work/sweep-matched-eta/sweep.csv" eta steps l1_rho
}

time-step() { # docs/time-step.md: crossings at the contact against k and the step
  local runs=()
  for run in "64 0.3" "16 0.3" "8 0.3" "64 0.01875"; do
    read -r k cfl <<<"$run"
    "$sph1d" run sod --quiet --overwrite --neighbors "$k" --set sph.cfl="$cfl" \
      --out "$work/ts-$k-$cfl"
    runs+=("C = $cfl, k = $k=$work/ts-$k-$cfl")
  done
  { echo "### time step"; echo; numpy docs/figures/time_step.py "${runs[@]}"; echo; } >>"$out"
}

recommended() { # docs/accuracy.md, "Recommended settings"
  "$sph1d" run sod-matched --quiet --overwrite --out "$work/sod-matched"
  "$sph1d" run sod-matched --quiet --overwrite --set sph.cfl=0.6 \
    --out "$work/sod-matched-cfl0.6"
  "$sph1d" run sod-matched --quiet --overwrite "${density[@]}" --out "$work/sod-matched-density"
  { echo "### sod-matched, recommended settings"; echo
    numpy docs/figures/summary_table.py "built-in=$work/sod-matched" \
      "cfl 0.6=$work/sod-matched-cfl0.6" "density=$work/sod-matched-density"; echo; } >>"$out"
}

phase() { # docs/accuracy.md, "Where the interface falls"
  for scene in sod sod-matched toro1 toro2 toro3 toro4 toro5; do
    sweep "$work/phase-$scene" "$scene" --vary interface_phase=0,0.25,0.5,0.75
    table "$scene: interface phase" "$work/phase-$scene/sweep.csv" interface_phase steps \
      l1_rho l1_v l1_p l1_u
  done
  # sod-matched in density mode, over the same phases and a finer set.
  sweep "$work/phase-sod-matched-density" sod-matched "${density[@]}" \
    --vary interface_phase=0,0.25,0.5,0.75
  table "sod-matched, density smoothing: interface phase" \
    "$work/phase-sod-matched-density/sweep.csv" interface_phase steps l1_rho l1_v l1_p l1_u
  sweep "$work/phase-sod-matched-density-fine" sod-matched "${density[@]}" --vary \
    interface_phase=0,0.1,0.2,0.25,0.3,0.4,0.45,0.5,0.55,0.6,0.62,0.65,0.68,0.7,0.72,0.74,0.75,0.76,0.78,0.8,0.9
  table "sod-matched, density smoothing: interface phase, finer" \
    "$work/phase-sod-matched-density-fine/sweep.csv" interface_phase steps l1_rho l1_v l1_p l1_u
  cp "$work/phase-sod-matched-density-fine/phase_spread.png" docs/phase_spread_sod_matched.png
  local columns=(l1_rho_mean l1_rho_min l1_rho_max best_phase worst_phase)
  { echo "### interface phase spread"; echo
    python3 docs/figures/sweep_table.py "$work/phase-sod/phase_spread.csv" "${columns[@]}" |
      sed -n 1,2p | sed '1s/^|/| scene |/; 2s/^|/|---|/'
    for scene in sod sod-matched sod-matched-density toro1 toro2 toro3 toro4 toro5; do
      python3 docs/figures/sweep_table.py "$work/phase-$scene/phase_spread.csv" "${columns[@]}" |
        tail -n +3 | sed "s/^|/| $scene |/"
    done
    echo; echo "### sod-matched: spread of the other norms"; echo
    echo "| scene | L1(v) mean | min | max | L1(P) mean | min | max | L1(u) mean | min | max |"
    echo "|---|---|---|---|---|---|---|---|---|---|"
    for scene in sod-matched sod-matched-density; do
      python3 docs/figures/sweep_table.py "$work/phase-$scene/phase_spread.csv" \
        l1_v_mean l1_v_min l1_v_max l1_p_mean l1_p_min l1_p_max l1_u_mean l1_u_min l1_u_max |
        tail -n +3 | sed "s/^|/| $scene |/"
    done; echo; } >>"$out"
}

width() { # docs/accuracy.md, "A smoothed start"
  local columns=(steps l1_rho l1_v l1_p l1_u)
  sweep "$work/width" sod-matched --vary interface_width=0,0.5,1,1.5,2
  table "sod-matched: interface width" "$work/width/sweep.csv" interface_width "${columns[@]}"
  { echo "### sod-matched: smoothed against sharp start at t = 0"; echo
    numpy docs/figures/width_start.py "$work"/width/shard/runs/*/snapshot_0000.npy; echo; } >>"$out"
  # The same profiles at 4 times the particles: 4 times as many of its spacings.
  sweep "$work/width-28800" sod-matched --particles 28800 --vary interface_width=0,2,4,6,8
  table "sod-matched, N = 28800: interface width" "$work/width-28800/sweep.csv" \
    interface_width "${columns[@]}"
  sweep "$work/width-phase" sod-matched --vary interface_width=0,1,2 \
    --vary interface_phase=0,0.25,0.5,0.75
  table "sod-matched: interface width and phase" "$work/width-phase/sweep.csv" \
    interface_width interface_phase steps l1_rho
  table "sod-matched: interface width, spread over the phase" \
    "$work/width-phase/phase_spread.csv" interface_width l1_rho_mean l1_rho_min l1_rho_max
}

toro() { # docs/accuracy.md: Toro's tests with their built-in settings
  local runs=()
  for n in 1 2 3 4 5; do
    "$sph1d" run "toro$n" --quiet --overwrite --out "$work/toro$n"
    runs+=("toro$n=$work/toro$n")
  done
  { echo "### Toro, default settings"; echo
    numpy docs/figures/summary_table.py "${runs[@]}"; echo; } >>"$out"
}

smooth() { # docs/accuracy.md, "Smooth flow"; docs/scenes.md
  local n=200,400,800,1600,3200 orders=(kernel eta quantity particles_min particles_max order)
  "$sph1d" run sound-wave --quiet --overwrite --out "$work/sound-wave"
  "$sph1d" plot "$work/sound-wave/snapshot_0010.npy" -o docs/sound_wave_t1.png
  sweep "$work/wave" sound-wave --particles "$n"
  cp "$work/wave/convergence.png" docs/convergence_wave.png
  table "sound-wave as built in" "$work/wave/sweep.csv" particles steps l1_rho l1_v l1_p l1_u
  table "sound-wave as built in: orders" "$work/wave/convergence.csv" quantity order
  sweep "$work/wave-kernels" sound-wave --particles "$n,6400" --set sph.smoothing_tolerance=1e-10 \
    --kernel cubic-spline,quintic-spline,wendland-c2,wendland-c4 --vary sph.eta=1.2,1.6,2.4
  table "sound-wave: kernels and eta, L1(v)" "$work/wave-kernels/sweep.csv" kernel eta particles l1_v
  table "sound-wave: kernels and eta, orders" "$work/wave-kernels/convergence.csv" "${orders[@]}"
  sweep "$work/wave-tolerance" sound-wave --particles 3200,6400 \
    --vary sph.smoothing_tolerance=1e-10,1e-13 --vary sph.eta=1.6,2.4
  table "sound-wave: the tolerance of the solve for h" "$work/wave-tolerance/sweep.csv" \
    particles eta sph.smoothing_tolerance steps l1_v l1_u
  sweep "$work/wave-neighbors" sound-wave --particles "$n" --set sph.smoothing=neighbors \
    --neighbors 16,64 --kernel cubic-spline,wendland-c4 --vary sph.alpha=0,1
  table "sound-wave: neighbour smoothing, L1(v)" "$work/wave-neighbors/sweep.csv" \
    kernel neighbors sph.alpha particles l1_v
  sweep "$work/wave-amplitude" sound-wave --particles 800,3200 --vary wave.amplitude=1e-4,1e-3,1e-2
  table "sound-wave: amplitude" "$work/wave-amplitude/sweep.csv" wave.amplitude particles l1_rho l1_v
  { echo "### sound-wave: linear against exact"; echo
    numpy docs/figures/wave_reference.py "$sph1d"; echo; } >>"$out"
}

blast() { # docs/scenes.md: blast-waves against a run of 4 times the particles
  "$sph1d" run blast-waves --quiet --overwrite --out "$work/blast"
  "$sph1d" run blast-waves --quiet --overwrite --particles 16000 --out "$work/blast-16000"
  "$sph1d" plot "$work/blast/snapshot_0010.npy" -o docs/blast_waves_t0.038.png
  { echo "### blast-waves against N = 16000"; echo
    "$sph1d" compare "$work/blast/snapshot_0010.npy" \
      --reference "$work/blast-16000/snapshot_0010.npy" --out "$work/blast/l1.json"
    numpy docs/figures/summary_table.py "4000=$work/blast" "16000=$work/blast-16000"
    echo; } >>"$out"
}

for part in "${parts[@]}"; do
  out="$work/tables-$part.md"
  : >"$out"
  "$part"
done
cat "$work"/tables-*.md >"$work/tables.md"
echo "wrote the figures under docs/ and $work/tables.md" >&2
