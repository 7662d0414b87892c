#!/usr/bin/env bash
# The sim-to-real loop (problems/sim_to_real/run.sh) at tiny budgets: fails when a step's output
# stops feeding the next one, naming the link that broke.
#   tests/docs/sim_to_real_loop.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$(cd "$1" && pwd) build=$(cd "$2" && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
SIMPLAN="$build/simplan" "$src/problems/sim_to_real/run.sh" --quick --problems stand_up "$out" > "$out/loop.txt"
cat "$out/loop.txt"

fail() { echo "sim_to_real_loop: $*" >&2; exit 1; }
p="$out/stand_up"

# The hidden robot is what the checks ran on, and the nominal plan is the bundled problem's.
grep -q "\"robot\": \"$out/hidden_robot.yaml\"" "$p/nominal_on_hidden/result.json" ||
  fail "the nominal plan's check did not run on the hidden robot"
grep -q "\"robot\": \"$out/hidden_robot.yaml\"" "$p/replan_on_hidden/result.json" ||
  fail "the replan's check did not run on the hidden robot"
# The experiment's targets are what the robot was recorded under (its first and last rows).
python3 - "$out/experiment.csv" "$out/experiment_1.csv" <<'EOF' || fail "the recorded logs do not play experiment.csv"
import csv, sys
design = list(csv.DictReader(open(sys.argv[1])))
log = list(csv.DictReader(open(sys.argv[2])))
names = [c for c in design[0] if c.startswith("qd_")]
assert len(log) >= len(design) - 1, (len(log), len(design))
for i in (0, len(log) // 2, len(log) - 1):
    for n in names:
        assert abs(float(design[i][n]) - float(log[i][n])) < 1e-6, (i, n, design[i][n], log[i][n])
EOF
# The fit covers every parameter of ident.yaml, and the fitted overlay carries its values.
for name in $(sed -n 's/^  \([a-z_]*\.[a-z_.]*\): {lower.*/\1/p' "$src/problems/sim_to_real/ident.yaml"); do
  grep -q "^  $name: {value:" "$out/identified.yaml" || fail "identified.yaml lacks $name"
  grep -q "^  $name: " <(sed -n '/^fitted:/,$p' "$out/fitted_robot.yaml") || fail "the fitted overlay does not record $name"
done
grep -q "encoder_offset:" "$out/fitted_robot.yaml" || fail "the fitted overlay lost the knee encoder offsets"
# The replan is the bundled problem on the fitted robot, with the fit's ranges.
grep -q "^robot: $out/fitted_robot.yaml" "$p/replan/problem.yaml" || fail "the replan did not plan on the fitted robot"
grep -q "from_identification: $out/identified.yaml" "$p/replan/problem.yaml" ||
  fail "the replan's ranges do not come from identified.yaml"
grep -q "\"problem\": \"$p/replan/problem.yaml\"" "$p/replan/result.json" || fail "the replan's run folder names another problem"
n=$(grep -c '^[15]\. ' "$out/loop.txt")
[ "$n" = 2 ] || fail "expected a verdict line for the nominal plan and for the replan, got $n"
echo "sim_to_real_loop: every step fed the next"
