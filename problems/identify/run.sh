#!/usr/bin/env bash
# The identification example (problems/identify/README.md): record the sit-down twice on a robot
# with hidden parameters and realistic sensor noise, fit the model to both logs, and print each
# parameter's error and the residual RMS (trajectory RMSE) before and after.
#   problems/identify/run.sh [--mujoco] [OUT_DIR]      (default /tmp/simplan_identify[_mujoco])
# --mujoco: MuJoCo plays the robot, and the fit tries three smoothings of simplan's contact law
# (ident_mujoco.yaml; README, "MuJoCo plays the robot").
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
bin=${SIMPLAN:-$root/build/simplan}
engine=simplan params=ident.yaml out=/tmp/simplan_identify
if [ "${1:-}" = --mujoco ]; then
  engine=mujoco params=ident_mujoco.yaml out=/tmp/simplan_identify_mujoco
  shift
fi
out=${1:-$out}
mkdir -p "$out"
start=$(date +%s)

# The sit-down: the first 2 s of a short stage-1 search's best motion of ../sit_down.yaml, kept
# as sit_down_targets.csv (q_d every 10 ms) so that the example does not change with the planner.
# The robot bends its knees and comes down onto its knee pads; feet and knees slide. Two
# repetitions, each with its own sensor noise. The "real" robot runs the exact contact law, as a
# planned motion does; the fit uses the law smoothed over 0.2 mm (ident.yaml), so that its rollouts
# are smooth in the parameters while staying close to the exact law.
for seed in 1 2; do
  "$bin" record "$root/problems/sit_down.yaml" --targets "$here/sit_down_targets.csv" \
    --true-params "$here/true_params.yaml" --noise "$here/noise.yaml" --noise-seed $seed \
    --duration 2.0 --engine "$engine" --out "$out/sit_down_$seed.csv"
done

"$bin" identify "$out/sit_down_1.csv" "$out/sit_down_2.csv" --params "$here/$params" --truth "$here/true_params.yaml" \
  --out "$out/identified.yaml" --robot-out "$out/humanoid32_fitted.yaml" --threads 2

echo "example wall time: $(( $(date +%s) - start )) s"
