#!/usr/bin/env bash
# The current sweep behind docs/results.md "Currents": one bench per current peak, every
# planner, simple, dense and vortex, each episode in the bench's random current field of
# that peak (pgoa bench --current: uniform drift, eddies and a tide, drawn from the seed).
# Each peak's rows go to OUT_DIR/PEAK/ ("none": still water).
# Usage: benchmarks/current_sweep.sh OUT_DIR SEEDS [WORKERS]   (e.g. docs/results/currents 1001-1005)
set -euo pipefail
out=${1:?out dir}; seeds=${2:?seeds}; workers=${3:-2}
pgoa=${PGOA:-pgoa}
common=(--kinds simple,dense,vortex --planners pgoa,apf,pso,dwa --seeds "$seeds" --workers "$workers")
for peak in none 0.25 0.5 0.75 1.0; do
  if [[ -f "$out/$peak/summary.md" ]]; then continue; fi    # done: rerun by deleting it
  if [[ $peak == none ]]; then "$pgoa" bench "${common[@]}" --out "$out/$peak"
  else "$pgoa" bench "${common[@]}" --current "$peak" --out "$out/$peak"; fi
done
