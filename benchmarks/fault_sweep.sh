#!/usr/bin/env bash
# The fault sweep behind docs/results.md "Faults": one bench per fault level, each fault
# alone at the level of issue 12's acceptance run, then all of them together.
# Usage: benchmarks/fault_sweep.sh OUT_DIR SEEDS   (e.g. docs/results/faults 1-6)
set -euo pipefail
out=${1:?out dir}; seeds=${2:?seeds}
pgoa=${PGOA:-pgoa}
common=(--kinds simple,dense,vortex --planners pgoa,apf,pso,dwa --seeds "$seeds" --workers 2)
declare -A levels=(
  [none]=""
  [noise_2m]="sonar.noise_std_abs=2"
  [dropout_5pc]="sonar.dropout_prob=0.05"
  [clutter_1pc]="sonar.clutter_rate=0.01"
  [drift_0.5pc]="navigation.drift_fraction=0.005"
  [all]="sonar.noise_std_abs=2,sonar.dropout_prob=0.05,sonar.clutter_rate=0.01,navigation.drift_fraction=0.005"
)
for level in none noise_2m dropout_5pc clutter_1pc drift_0.5pc all; do
  faults=${levels[$level]}
  "$pgoa" bench "${common[@]}" ${faults:+--faults "$faults"} --out "$out/$level"
done
