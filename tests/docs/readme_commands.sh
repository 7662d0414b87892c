#!/usr/bin/env bash
# Runs every command of the README's ```sh blocks as written, in order, with the budgets made small
# (the rest of each line untouched), in a scratch folder that sees the repository's files and the
# build under their usual names. Fails on the first command that fails, naming it.
#   tests/docs/readme_commands.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$(cd "$1" && pwd) build=$(cd "$2" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for f in "$src"/*; do
  case $(basename "$f") in build*|runs) ;; *) ln -s "$f" "$work/$(basename "$f")" ;; esac
done
ln -s "$build" "$work/build"
cd "$work"

# set_opt LINE OPTION VALUE: LINE with OPTION's value replaced, or OPTION VALUE appended.
set_opt() {
  local line=$1 opt=$2 val=$3
  if [[ " $line " == *" $opt "* ]]; then
    sed -E "s#(^| )$opt [^ ]+#\\1$opt $val#" <<<"$line"
  else
    printf '%s %s %s\n' "$line" "$opt" "$val"
  fi
}

small() {
  local l=$1
  case "$l" in
    *sim_to_real/run.sh*) l="$l --quick" ;;
    *" plan "*)
      [[ "$l" == *--budget-rollouts* ]] || l=$(set_opt "$l" --budget-seconds 4)
      [[ "$l" == *--no-robustness* ]] || l=$(set_opt "$l" --robustness-scenarios 2) ;;
    *" bench search "*) l=$(set_opt "$(set_opt "$l" --budget-seconds 2)" --seeds 1) ;;
    *" bench refine "*) l=$(set_opt "$(set_opt "$l" --budget-seconds 4)" --seeds 1) ;;
    *" bench sim "*) l=$(set_opt "$(set_opt "$l" --steps 200)" --repeats 1) ;;
    *" bench rollouts "*) l=$(set_opt "$(set_opt "$l" --genes 4)" --repeats 1) ;;
    *" bench accuracy "*) l=$(set_opt "$l" --duration 0.1) ;;
    *" refine "*) l=$(set_opt "$l" --budget-seconds 3) ;;
    *" robustness "*) l=$(set_opt "$l" --scenarios 2) ;;
    *" record "*) l=$(set_opt "$l" --duration 0.2) ;;
    *" identify "*) l=$(set_opt "$l" --max-iterations 1) ;;
    *" settle "*) l=$(set_opt "$l" --seconds 0.5) ;;
  esac
  l=${l/bench\/run_all --quick/bench\/run_all --smoke}
  [[ "$l" == bench/run_all* && "$l" != *--smoke* ]] && l="${l/bench\/run_all/bench/run_all --smoke}"
  printf '%s\n' "$l"
}

n=0
in_sh=0
while IFS= read -r line; do
  if [[ $in_sh == 0 && "$line" =~ ^\`\`\`sh[[:space:]]*$ ]]; then in_sh=1; continue; fi
  if [[ $in_sh == 1 && "$line" =~ ^\`\`\` ]]; then in_sh=0; continue; fi
  [[ $in_sh == 1 ]] || continue
  cmd=${line%%#*}                       # a trailing comment
  cmd=$(sed -E 's/[[:space:]]+$//' <<<"$cmd")
  [[ -n "$cmd" ]] || continue
  case "$cmd" in scripts/test*|scripts/setup*|SANITIZE=*) echo "readme: not run here (CI runs it): $cmd"; continue ;; esac
  cmd=${cmd/#scripts\/run /build\/simplan }
  cmd=$(small "$cmd")
  if [[ "$cmd" == mpirun* && $(id -u) == 0 && "$cmd" != *--allow-run-as-root* ]]; then
    cmd=${cmd/mpirun /mpirun --allow-run-as-root }
  fi
  n=$((n + 1))
  echo "readme [$n]: $cmd"
  if ! SIMPLAN="$build/simplan" SIMPLAN_BENCH_DYNAMICS="$build/bench/bench_dynamics" bash -c "$cmd" >"$work/out.txt" 2>&1; then
    echo "FAILED: README command: $line" >&2
    tail -n 20 "$work/out.txt" >&2
    exit 1
  fi
done <"$src/README.md"
[[ $n -gt 0 ]] || { echo "FAILED: README.md has no \`\`\`sh command" >&2; exit 1; }
echo "readme: all $n commands ran"
