#!/usr/bin/env bash
# The identification example (problems/identify/README.md): record the sit-down twice on a robot
# with hidden parameters and realistic sensor noise, fit the model to both logs, and print each
# parameter's error and the residual RMS (trajectory RMSE) before and after.
#   problems/identify/run.sh [--mujoco] [OUT_DIR]      (default /tmp/simplan_identify[_mujoco])
# --mujoco: MuJoCo plays the robot, on a squat instead of the sit-down (ident_mujoco.yaml; README,
# "MuJoCo plays the robot").
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
bin=${SIMPLAN:-$root/build/simplan}
engine=simplan params=ident.yaml out=/tmp/simplan_identify targets=sit_down_targets.csv duration=2.0
if [ "${1:-}" = --mujoco ]; then
  engine=mujoco params=ident_mujoco.yaml out=/tmp/simplan_identify_mujoco targets=squat_targets.csv duration=3.0
  shift
fi
out=${1:-$out}
mkdir -p "$out"
start=$(date +%s)

# The sit-down: the first 2 s of a short stage-1 search's best motion of ../sit_down.yaml, kept
# as sit_down_targets.csv (q_d every 10 ms) so that the example does not change with the planner.
# The robot bends its knees and comes down onto its knee pads; feet and knees slide. Two
# repetitions, each with its own sensor noise. The "real" robot runs the exact contact law, as a
# planned motion does; the fit uses the law smoothed over 0.5 mm and then 0.2 mm (ident.yaml), so
# that its rollouts are smooth in the parameters while staying close to the exact law. With
# --mujoco, the squat of squat_targets.csv (make_squat_targets.py) instead.
name=${targets%_targets.csv}
for seed in 1 2; do
  "$bin" record "$root/problems/sit_down.yaml" --targets "$here/$targets" \
    --true-params "$here/true_params.yaml" --noise "$here/noise.yaml" --noise-seed $seed \
    --duration $duration --engine "$engine" --out "$out/${name}_$seed.csv"
done

"$bin" identify "$out/${name}_1.csv" "$out/${name}_2.csv" --params "$here/$params" --truth "$here/true_params.yaml" \
  --out "$out/identified.yaml" --robot-out "$out/humanoid32_fitted.yaml" --threads 2

echo "example wall time: $(( $(date +%s) - start )) s"
