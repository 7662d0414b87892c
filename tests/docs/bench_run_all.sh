#!/usr/bin/env bash
# bench/run_all at its smallest size (--smoke): every step runs, the report is written, and
# docs/benchmarks.md has a generated block for every table the script writes, with the same columns:
# the document's tables are the script's, so neither can drift from the other unnoticed.
#   tests/docs/bench_run_all.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$(cd "$1" && pwd) build=$(cd "$2" && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cd "$src"
# The MPI step under AddressSanitizer: LeakSanitizer cannot name Open MPI's unloaded plugins' memory
# (tests/mpi_test.cpp); other sanitizer reports still fail the run.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0}
SIMPLAN="$build/simplan" SIMPLAN_BENCH_DYNAMICS="$build/bench/bench_dynamics" bench/run_all --smoke --out "$out/run"

sections=$(grep -o '<!-- bench:[a-z_]* begin -->' "$out/run/benchmarks.md" | sed -E 's/<!-- bench:([a-z_]*) begin -->/\1/')
[[ $(wc -w <<<"$sections") -ge 10 ]] || { echo "FAILED: the report has only these tables: $sections" >&2; exit 1; }
cp docs/benchmarks.md "$out/doc.md"
"$build/simplan" bench report "$out/run" --update "$out/doc.md"   # fails on a table the document lacks

# header_of FILE NAME: the header rows of the tables in block NAME.
header_of() {
  sed -n "/<!-- bench:$2 begin -->/,/<!-- bench:$2 end -->/p" "$1" | grep -B1 -E '^\|---' | grep -vE '^(\|---|--)'
}
for s in $sections; do
  got=$(header_of "$out/doc.md" "$s") was=$(header_of docs/benchmarks.md "$s")
  [[ -n "$got" ]] || { echo "FAILED: block $s holds no table after the update" >&2; exit 1; }
  if [[ "$got" != "$was" ]]; then
    echo "FAILED: docs/benchmarks.md's table $s has other columns than bench/run_all writes:" >&2
    echo "  document: $was" >&2
    echo "  script:   $got" >&2
    exit 1
  fi
  # Every generated table has at least one row of figures.
  rows=$(sed -n "/<!-- bench:$s begin -->/,/<!-- bench:$s end -->/p" "$out/doc.md" | grep -cE '^\| .*[0-9]' || true)
  [[ $rows -ge 1 ]] || { echo "FAILED: table $s has no row with a figure" >&2; exit 1; }
done
echo "bench/run_all: $(wc -w <<<"$sections") tables regenerated and matching docs/benchmarks.md"
