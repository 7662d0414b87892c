#!/usr/bin/env bash
# The sim-to-real loop (README.md here): a hidden "real" robot on which the nominal plan fails, a
# short experiment on it, identification, a replan on the fitted model, and the replanned motion
# back on the hidden robot.
#   problems/sim_to_real/run.sh [--mujoco] [--quick] [--problems "stand_up rotate_on_knees"] [OUT_DIR]
# --mujoco: MuJoCo, with the hidden values applied, plays the real robot: it runs the experiment,
#           and its replay of each motion is the verdict (default: simplan's exact simulator).
# --quick:  tiny budgets, to check that every step feeds the next (tests/sim_to_real_test.sh).
# OUT_DIR defaults to /tmp/simplan_sim_to_real[_mujoco]. Set SIMPLAN=... to use another binary.
# A nominal plan already in OUT_DIR (its result.json written) is kept: it depends on the bundled
# problem alone, and the two engines' loops share it. Every other step runs again.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
bin=${SIMPLAN:-$root/build/simplan}
engine=simplan quick=0 problems="stand_up rotate_on_knees" out="" ident=ident.yaml
while [ $# -gt 0 ]; do
  case "$1" in
    --mujoco) engine=mujoco ident=ident_mujoco.yaml; shift ;;
    --quick) quick=1; shift ;;
    --problems) problems=$2; shift 2 ;;
    -*) echo "run.sh: unknown option $1" >&2; exit 2 ;;
    *) out=$1; shift ;;
  esac
done
[ -n "$out" ] || out=/tmp/simplan_sim_to_real$([ $engine = mujoco ] && echo _mujoco)
mkdir -p "$out"
start=$(date +%s)

# Budgets: the bundled problems' own (240 s each), or tiny ones.
plan_budget=() ident_budget=() expt_budget=() check=(--scenarios 50)
if [ $quick = 1 ]; then
  plan_budget=(--budget-rollouts 64 --population 16 --robustness-scenarios 2)
  ident_budget=(--max-iterations 1)
  expt_budget=(--candidates 6)
  check=(--scenarios 2)
fi
quiet=(--quiet --no-pictures)

# One line of what a check on the hidden robot found: world 0 of `robustness --robot` is the hidden
# robot itself, the other worlds are fresh perturbations around it, and MuJoCo replays it too.
verdict() {
  python3 - "$1/robustness.json" "$engine" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
w0 = r["worlds"][0]
m = r.get("mujoco")
sim = "reached" if w0["reached"] else ("fell at %.2f s" % w0["fall_time"] if w0["fall_time"] >= 0 else
       "missed the goal, %.3f m and %.2f rad from it" % (w0["root_distance"], w0["root_rotation"]))
fresh = "%d of %d fresh worlds around it" % (r["reached"], r["scenarios"])
if m is None:
    mj = "MuJoCo: not run"
elif m["reached"]:
    mj = "MuJoCo: reached"
else:
    mj = "MuJoCo: NOT reached" + (", fell at %.2f s" % m["fall_time"] if m.get("fell") else ", %.3f m from the goal" % m["root_distance"])
lead = mj + "; simplan: " + sim if sys.argv[2] == "mujoco" else "simplan: " + sim + "; " + mj
print(lead + "; " + fresh)
EOF
}

# The hidden robot as an overlay, for the checks. The loop itself only ever sees its logs.
"$bin" apply-params humanoid32 --params "$here/hidden_robot.yaml" --out "$out/hidden_robot.yaml" >/dev/null
echo "hidden robot: $out/hidden_robot.yaml ($(grep -c '^  [a-z_]*\.' "$here/hidden_robot.yaml") values beyond the model, $here/hidden_robot.yaml)"

# 1. The nominal plan of each problem, run on the hidden robot.
for p in $problems; do
  [ -f "$out/$p/nominal/result.json" ] ||
    "$bin" plan "$root/problems/$p.yaml" --out "$out/$p/nominal" "${plan_budget[@]}" "${quiet[@]}" --no-robustness >/dev/null
  rm -rf "$out/$p/nominal_on_hidden" && cp -r "$out/$p/nominal" "$out/$p/nominal_on_hidden"
  "$bin" robustness "$out/$p/nominal_on_hidden" --robot "$out/hidden_robot.yaml" "${check[@]}" --quiet --no-pictures >/dev/null
  echo "1. $p, nominal plan on the hidden robot: $(verdict "$out/$p/nominal_on_hidden")"
done

# 2. An identification experiment that keeps the robot standing (from sit_down's standing start).
"$bin" experiment "$root/problems/sit_down.yaml" --params "$here/$ident" --out "$out/experiment.csv" \
  "${expt_budget[@]}" | sed 's/^/2. /'

# 3. The experiment, twice, on the hidden robot, with realistic sensor noise.
for seed in 1 2; do
  "$bin" record "$root/problems/sit_down.yaml" --targets "$out/experiment.csv" --true-params "$here/hidden_robot.yaml" \
    --noise "$root/problems/identify/noise.yaml" --noise-seed $seed --sample-period 0.01 --engine $engine \
    --out "$out/experiment_$seed.csv" | { grep '^warning' || true; }
done
echo "3. recorded $out/experiment_1.csv and _2.csv on the hidden robot ($engine)"

# 4. The fit: identified.yaml (values and standard deviations) and the fitted overlay.
"$bin" identify "$out/experiment_1.csv" "$out/experiment_2.csv" --params "$here/$ident" \
  --truth "$here/hidden_robot.yaml" --out "$out/identified.yaml" --robot-out "$out/fitted_robot.yaml" \
  "${ident_budget[@]}" > "$out/identify.txt"
python3 - "$out/identified.yaml" <<'EOF'
import sys, re
# identified.yaml writes each parameter as one flow map: read without a YAML library.
rows = []
for line in open(sys.argv[1]):
    m = re.match(r"^  ([\w.]+): \{(.*)\}$", line.rstrip())
    if not m:
        continue
    name = m.group(1)
    v = dict(kv.split(": ", 1) for kv in m.group(2).split(", "))
    if "truth" in v:
        rows.append("%s %.4g (true %.4g, std %.2g)" % (name, float(v["value"]), float(v["truth"]), float(v["std"])))
print("4. identified: " + "; ".join(rows))
EOF

# 5. The replan on the fitted robot, its robustness ranges from the fit's standard deviations, and
#    the replanned motion on the hidden robot.
for p in $problems; do
  "$bin" plan "$root/problems/$p.yaml" --robot "$out/fitted_robot.yaml" --from-identification "$out/identified.yaml" \
    --out "$out/$p/replan" "${plan_budget[@]}" "${quiet[@]}" --no-robustness >/dev/null
  rm -rf "$out/$p/replan_on_hidden" && cp -r "$out/$p/replan" "$out/$p/replan_on_hidden"
  "$bin" robustness "$out/$p/replan_on_hidden" --robot "$out/hidden_robot.yaml" "${check[@]}" --quiet --no-pictures >/dev/null
  echo "5. $p, replanned on the fitted robot, on the hidden robot: $(verdict "$out/$p/replan_on_hidden")"
done
echo "sim-to-real loop ($engine as the real robot): $(( $(date +%s) - start )) s, in $out"
