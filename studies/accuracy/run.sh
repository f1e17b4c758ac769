#!/usr/bin/env bash
# Accuracy against cost (issue 4 item 8): every oedo run of the study, into out/.
#
#   studies/accuracy/run.sh          (OEDO=/path/to/oedo to use another binary)
#   /usr/bin/python3 analyse.py && /usr/bin/python3 plot.py
#
# One small breakable sediment (SCENE below: 32 spheres = 2 RCCA aggregates of 16, 100 pins, box
# 5 x 5, E_d/E_o = 1, pistons, P/P_o = 0.01 .. 100 in 21 steps of 10^0.2), compacted with
#   newton   solver.tolerance 1e-2 1e-4 1e-6 1e-8 1e-10, and 1e-12 (the reference)
#   lbfgs    solver.tolerance 1e-2 1e-4 1e-6 1e-8 1e-10
#   explicit solver.explicit_stop_displacement 5e-3 (the paper's a/100) 1e-3 1e-4 1e-5,
#            20 quiet steps (the paper's), solver.explicit_max_steps = EXPLICIT_CAP per pressure
# plus the sample-to-sample yardstick (the newton reference for seeds 2 and 3), two perturbation
# tests (the whole protocol scaled by 1 + 1e-9 or 1 + 1e-6 through pressure.P_1: newton 1e-12 and
# lbfgs 1e-6), and one diagnostic of the explicit stop (the paper's rule with core.hard_limit = false).
#   ./run.sh              every setting (clears out/)
#   ./run.sh NAME ...     only the named settings (keeps out/, replaces their lines in out/runs.tsv)
# Every setting runs once; a setting whose first run took less than REPEAT_BELOW seconds of CPU
# runs REPEATS - 1 more times (timings: medians over the repeats; results are bit for bit the same).
# For each run: out/<name>_r<k>.h5, .log (stdout), .err; one line in out/runs.tsv.
# One oedo process at a time.
set -uo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
OEDO="${OEDO:-$HERE/../../build/oedo}"
OUT="$HERE/out"
REPEATS="${REPEATS:-3}"
REPEAT_BELOW="${REPEAT_BELOW:-30}"      # CPU seconds
EXPLICIT_CAP="${EXPLICIT_CAP:-20000}"   # explicit steps per pressure (oedo's default: 1e6)
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
mkdir -p "$OUT"
HEADER='name\tgroup\tsolver\tknob\tvalue\tseed\trepeat\texit\twall_s\tprocess_cpu_s\tcommand\n'
if [[ $# -eq 0 ]]; then
  rm -f "$OUT"/*.h5 "$OUT"/*.partial "$OUT"/*.checkpoint "$OUT"/*.log "$OUT"/*.err
  printf "$HEADER" > "$OUT/runs.tsv"
else
  [[ -f "$OUT/runs.tsv" ]] || printf "$HEADER" > "$OUT/runs.tsv"
  for n in "$@"; do awk -F'\t' -v n="$n" '$1 != n' "$OUT/runs.tsv" > "$OUT/runs.tsv.new" && mv "$OUT/runs.tsv.new" "$OUT/runs.tsv"; done
fi
T0=$(date +%s.%N)

SCENE="--set system.N=32 --set initial.N_a=16 --set system.n_t=100 --set box.Lx=5 --set box.Ly=5 \
--set bonds.fragility=1 --set pressure.P_1=0.01 --set pressure.ratio=1.5848931924611136 --set pressure.P_max=100"

declare -a NAMES
declare -A ARGS SOLVER KNOB VALUE SEED GROUP
G=sweep
add() {  # add NAME SOLVER KNOB VALUE SEED ARGS...   (group: $G)
  local n="$1"; NAMES+=("$n"); SOLVER[$n]="$2"; KNOB[$n]="$3"; VALUE[$n]="$4"; SEED[$n]="$5"; GROUP[$n]="$G"; shift 5
  ARGS[$n]="$SCENE --set seed=${SEED[$n]} $*"
}
add newton_1e-12 newton tolerance 1e-12 1 --solver newton --set solver.tolerance=1e-12
for t in 1e-2 1e-4 1e-6 1e-8 1e-10; do add "newton_$t" newton tolerance "$t" 1 --solver newton --set solver.tolerance=$t; done
for t in 1e-2 1e-4 1e-6 1e-8 1e-10; do add "lbfgs_$t" lbfgs tolerance "$t" 1 --solver lbfgs --set solver.tolerance=$t; done
for d in 5e-3 1e-3 1e-4 1e-5; do
  add "explicit_$d" explicit stop_displacement "$d" 1 --solver explicit --set solver.explicit_stop_displacement=$d \
      --set solver.explicit_max_steps=$EXPLICIT_CAP
done
G=sample
for s in 2 3; do add "newton_1e-12_seed$s" newton tolerance 1e-12 "$s" --solver newton --set solver.tolerance=1e-12; done
G=perturbed   # every pressure times 1 + 1e-9 (or 1e-6): P_1 = 0.01 (1 + eps), the same ratio, P_max raised
#             a little so that the last pressure, 100 (1 + eps), stays in the protocol
add newton_1e-12_dP1e-9 newton tolerance 1e-12 1 --solver newton --set solver.tolerance=1e-12 --set pressure.P_1=0.01000000001 --set pressure.P_max=100.001
add newton_1e-12_dP1e-6 newton tolerance 1e-12 1 --solver newton --set solver.tolerance=1e-12 --set pressure.P_1=0.01000001 --set pressure.P_max=100.001
add lbfgs_1e-6_dP1e-9 lbfgs tolerance 1e-6 1 --solver lbfgs --set solver.tolerance=1e-6 --set pressure.P_1=0.01000000001 --set pressure.P_max=100.001
G=diagnostic  # not the model of the sweep: no hard limit on the overlap (soft core only)
add explicit_5e-3_nohardlimit explicit stop_displacement 5e-3 1 --solver explicit --set core.hard_limit=false \
    --set solver.explicit_max_steps=$EXPLICIT_CAP

run() {  # run NAME REPEAT
  local n="$1" k="$2" base="$OUT/$1_r$2"
  # shellcheck disable=SC2086
  /usr/bin/time -f '%e %U %S' -o "$base.time" "$OEDO" run ${ARGS[$n]} -o "$base.h5" > "$base.log" 2> "$base.err"
  local rc=$?
  read -r wall user sys < <(tail -n 1 "$base.time"); rm -f "$base.time"
  CPU=$(awk "BEGIN {print $user + $sys}")
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\toedo run %s -o out/%s_r%s.h5\n' "$n" "${GROUP[$n]}" "${SOLVER[$n]}" "${KNOB[$n]}" \
      "${VALUE[$n]}" "${SEED[$n]}" "$k" "$rc" "$wall" "$CPU" "$(echo ${ARGS[$n]})" "$n" "$k" >> "$OUT/runs.tsv"
  printf '%-22s repeat %s  exit %s  %8.2f s CPU (process)\n' "$n" "$k" "$rc" "$CPU"
}

if [[ $# -gt 0 ]]; then
  for n in "$@"; do [[ -v "SOLVER[$n]" ]] || { echo "run.sh: unknown setting '$n'; known: ${NAMES[*]}" >&2; exit 2; }; done
  NAMES=("$@")
fi
declare -A FIRST
for n in "${NAMES[@]}"; do rm -f "$OUT/$n"_r*.*; run "$n" 1; FIRST[$n]=$CPU; done
for k in $(seq 2 "$REPEATS"); do
  for n in "${NAMES[@]}"; do
    [[ "${GROUP[$n]}" == sweep ]] || continue   # the other groups are results, not timings
    awk "BEGIN {exit !(${FIRST[$n]} < $REPEAT_BELOW)}" && run "$n" "$k"
  done
done

T1=$(date +%s.%N)
awk -F'\t' 'NR > 1 {c += $10; w += $9} END {printf "oedo runs in out/runs.tsv: %.1f s CPU, %.1f s wall\n", c, w}' \
    "$OUT/runs.tsv" | tee "$OUT/total.txt"
awk "BEGIN {printf \"this run.sh: %.1f s wall\n\", $T1 - $T0}" | tee -a "$OUT/total.txt"
