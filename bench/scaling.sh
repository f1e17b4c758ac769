#!/usr/bin/env bash
# Scaling of the compaction protocol with N (issue 5, item 4): the default sediment with the lateral
# box grown as sqrt(N / 500) so the column keeps the paper's shape (11 x 11 at N = 500), Newton,
# the default protocol up to P/P_o = PMAX (all of it by default). One `oedo run` per N, one after
# another on one core, each file kept with its `/usr/bin/time -v` output beside it; then
# scaling_steps.py prints per N the first pressure, the later steps (median, sum, Newton iterations,
# CPU per iteration, loose and dense states), the worst residual, peak memory per particle, and the
# fitted exponent of each against N.
#   bench/scaling.sh [N ...]           default: 500 1000 2000 (the whole protocol: 2, 7 and 31 minutes
#                                      in session 21; 4000 takes hours, 32000 days)
#   PMAX=0.1 OEDO=build/oedo WORK=/tmp/scaling bench/scaling.sh 500 2000 8000
# Earlier sessions' tables (the first 11 pressures) came from a version of this script built on
# bench_compaction and scaling_table.py: see git history before session 21.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
OEDO="${OEDO:-$HERE/../build/oedo}"
PMAX="${PMAX:-1e4}"
WORK="${WORK:-$(mktemp -d /tmp/oedo-scaling.XXXXXX)}"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
sizes=("$@")
[[ ${#sizes[@]} -gt 0 ]] || sizes=(500 1000 2000)
mkdir -p "$WORK"
files=()
for n in "${sizes[@]}"; do
  L=$(awk "BEGIN {printf \"%.6f\", 11 * sqrt($n / 500)}")
  out="$WORK/N$n.h5"
  echo "# N = $n (box $L x $L, up to P/P_o = $PMAX): $out" >&2
  /usr/bin/time -v -o "$out.time" "$OEDO" run -q --set system.N="$n" --set box.Lx="$L" --set box.Ly="$L" \
    --set pressure.P_max="$PMAX" -o "$out"
  files+=("$out")
done
/usr/bin/python3 "$HERE/scaling_steps.py" "${files[@]}"
