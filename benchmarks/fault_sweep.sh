#!/usr/bin/env bash
# The fault sweep behind docs/results.md "Faults": one bench per fault level, each fault
# alone at half, once and twice the level of issue 12's acceptance run, then all four
# together at the acceptance level. Each level's rows go to OUT_DIR/LEVEL/.
# Usage: benchmarks/fault_sweep.sh OUT_DIR SEEDS [WORKERS]   (e.g. docs/results/faults 1-2)
set -euo pipefail
out=${1:?out dir}; seeds=${2:?seeds}; workers=${3:-2}
pgoa=${PGOA:-pgoa}
common=(--kinds simple,dense,vortex --planners pgoa,apf,pso,dwa --seeds "$seeds" --workers "$workers")
levels=(
  "none="
  "noise_1m=sonar.noise_std_abs=1" "noise_2m=sonar.noise_std_abs=2" "noise_4m=sonar.noise_std_abs=4"
  "dropout_5pc=sonar.dropout_prob=0.05" "dropout_10pc=sonar.dropout_prob=0.1" "dropout_20pc=sonar.dropout_prob=0.2"
  "clutter_0.5pc=sonar.clutter_rate=0.005" "clutter_1pc=sonar.clutter_rate=0.01" "clutter_2pc=sonar.clutter_rate=0.02"
  "drift_0.25pc=navigation.drift_fraction=0.0025" "drift_0.5pc=navigation.drift_fraction=0.005"
  "drift_1pc=navigation.drift_fraction=0.01"
  "all=sonar.noise_std_abs=2,sonar.dropout_prob=0.05,sonar.clutter_rate=0.01,navigation.drift_fraction=0.005"
)
for entry in "${levels[@]}"; do
  level=${entry%%=*}; faults=${entry#*=}
  if [[ -f "$out/$level/summary.md" ]]; then continue; fi    # done: rerun by deleting it
  "$pgoa" bench "${common[@]}" ${faults:+--faults "$faults"} --out "$out/$level"
done
