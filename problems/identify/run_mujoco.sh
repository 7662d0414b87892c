#!/usr/bin/env bash
# The identification example on logs from MuJoCo (problems/identify/README.md, "MuJoCo plays the
# robot"): the same sit-down, hidden values and noise as run.sh, recorded by MuJoCo, whose contact the
# fit does not share; the fit tries three smoothings of simplan's law and keeps the one that explains
# the logs best (ident_mujoco.yaml).
#   problems/identify/run_mujoco.sh [OUT_DIR]      (default /tmp/simplan_identify_mujoco)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
bin=${SIMPLAN:-$root/build/simplan}
out=${1:-/tmp/simplan_identify_mujoco}
mkdir -p "$out"
start=$(date +%s)

for seed in 1 2; do
  "$bin" record "$root/problems/sit_down.yaml" --targets "$here/sit_down_targets.csv" \
    --true-params "$here/true_params.yaml" --noise "$here/noise.yaml" --noise-seed $seed \
    --duration 2.0 --engine mujoco --out "$out/sit_down_$seed.csv"
done

"$bin" identify "$out/sit_down_1.csv" "$out/sit_down_2.csv" --params "$here/ident_mujoco.yaml" --truth "$here/true_params.yaml" \
  --out "$out/identified.yaml" --robot-out "$out/humanoid32_fitted.yaml" --threads 2

echo "example wall time: $(( $(date +%s) - start )) s"
