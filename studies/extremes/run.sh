#!/usr/bin/env bash
# Stability at the extremes (issue 4 item 9): every oedo run of the study, into out/.
#
#   studies/extremes/run.sh              (OEDO=/path/to/oedo to use another binary)
#   /usr/bin/python3 analyse.py && /usr/bin/python3 plot.py
#
# Each case runs with newton, lbfgs, the explicit stepper with the paper's stop rule (explicit)
# and the explicit stepper with a tight stop rule (explicit_tight). Every case is small (N <= 64,
# one pressure per decade) so that the whole study takes a few minutes on one core. The caps that
# keep it short are the same for every case (COMMON below) and are not oedo's defaults:
#   solver.max_evaluations = 20000 (L-BFGS; default 200000), solver.max_passes = 50 (default 500),
#   solver.explicit_max_steps = 200000 (explicit) or 10000 (explicit_tight; default 1000000).
# Newton keeps its default solver.max_iterations = 20000 per minimization.
# For each run: out/<case>__<solver>.h5 (the output), .log (stdout: the table with its messages),
# .err (stderr); one line in out/runs.tsv (exit code, wall and CPU seconds, the command).
# Then the bad inputs: each must be refused with exit code 2, one line on stderr naming the key,
# its value and the allowed range, and no output file: out/bad_inputs.tsv.
# One oedo process at a time.
set -uo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
OEDO="${OEDO:-$HERE/../../build/oedo}"
OUT="$HERE/out"
LIMIT="${LIMIT:-300}"   # wall seconds per run before it counts as a hang (SIGTERM, then SIGKILL 5 s later)
mkdir -p "$OUT" "$OUT/bad"
rm -f "$OUT"/*.h5 "$OUT"/*.h5.partial "$OUT"/*.h5.checkpoint "$OUT"/*.log "$OUT"/*.err "$OUT"/bad/*
printf 'case\tsolver\texit\twall_s\tcpu_s\tcommand\n' > "$OUT/runs.tsv"
T0=$(date +%s.%N)

COMMON="--set pressure.ratio=10 --set solver.max_evaluations=20000 --set solver.max_passes=50"
declare -A SOLVER=(
  [newton]="--solver newton"
  [lbfgs]="--solver lbfgs"
  [explicit]="--solver explicit --set solver.explicit_max_steps=200000"
  [explicit_tight]="--solver explicit --set solver.explicit_stop_displacement=1e-6 --set solver.explicit_max_steps=10000"
)
SOLVERS="newton lbfgs explicit explicit_tight"

run() {  # run CASE SOLVER ARGS...: one oedo run, its exit code and times in runs.tsv
  local case="$1" solver="$2"; shift 2
  local base="$OUT/${case}__${solver}"
  local args="$COMMON ${SOLVER[$solver]} $*"
  # shellcheck disable=SC2086
  /usr/bin/time -f '%e %U %S' -o "$base.time" timeout -k 5 "$LIMIT" "$OEDO" run $args -o "$base.h5" \
      > "$base.log" 2> "$base.err"
  local rc=$?
  read -r wall user sys < <(tail -n 1 "$base.time")
  rm -f "$base.time"
  local cpu; cpu=$(awk "BEGIN {print $user + $sys}")
  printf '%s\t%s\t%s\t%s\t%s\toedo run %s -o %s\n' "$case" "$solver" "$rc" "$wall" "$cpu" "$args" "out/${case}__${solver}.h5" >> "$OUT/runs.tsv"
  printf '%-18s %-15s exit %-3s %7.2f s CPU\n' "$case" "$solver" "$rc" "$cpu"
}

case_all() {  # case_all CASE ARGS...: the case with every solver
  local case="$1"; shift
  for s in $SOLVERS; do run "$case" "$s" "$@"; done
}

# A small aggregate sediment: 16 spheres in two aggregates of 8 in a 4 x 4 box (a few layers);
# bonds breakable, E_d/E_o = 9 and c_core = 10 unless the case says otherwise.
SED="--set system.N=16 --set initial.N_a=8 --set box.Lx=4 --set box.Ly=4"
SED8="--set system.N=8 --set initial.N_a=8 --set box.Lx=4 --set box.Ly=4"
FRICTIONLESS="--set bonds.mode=none --set initial.kind=random"
P() { echo "--set pressure.P_1=$1 --set pressure.P_max=$2"; }

case_all reference        $SED $(P 0.01 100)
case_all fragility_0.01   $SED --set bonds.fragility=0.01 $(P 0.01 1)
case_all fragility_1e5    $SED --set bonds.fragility=1e5 $(P 0.01 100)
case_all pressure_1e-4    $SED $(P 1e-4 1e-2)
case_all pressure_1e5     $SED $(P 1e3 1e5)
case_all c_core_1         $SED --set core.c_core=1 $(P 0.01 100)
case_all c_core_30        $SED --set core.c_core=30 $(P 0.01 100)
# the two corners of the core stiffness k_c = c_core E_d / a^2: 0.005 k and 1.5e6 k
case_all soft_corner      $SED8 --set bonds.fragility=0.01 --set core.c_core=1 $(P 0.01 1)
case_all stiff_corner     $SED8 --set bonds.fragility=1e5 --set core.c_core=30 $(P 0.01 1)
# frictionless spheres in a periodic box that shrinks isotropically: the approach to random close packing
case_all rcp_bulk         $FRICTIONLESS --set loading.model=bulk --set loading.box=iso --set system.N=64 \
                          --set initial.phi=0.3 --set box.Lx=6 --set box.Ly=6 $(P 1e-4 10)
# all rattlers: a dilute frictionless gas in a fixed periodic box (no contact, nothing carries the load) ...
case_all rattlers_bulk    $FRICTIONLESS --set loading.model=bulk --set loading.box=fixed --set system.N=64 \
                          --set initial.phi=0.1 --set box.Lx=6 --set box.Ly=6 $(P 1e-4 1e5)
# ... and the same gas between pistons, which start far from every sphere
case_all rattlers_piston  $FRICTIONLESS --set loading.model=piston --set system.N=64 \
                          --set initial.phi=0.1 --set box.Lx=4 --set box.Ly=4 $(P 1e-4 1e-2)
# one sphere between pistons, and in a periodic box (it would touch its own images)
case_all single_piston    --set initial.kind=random --set system.N=1 --set initial.phi=0.01 \
                          --set box.Lx=3.2 --set box.Ly=3.2 $(P 1e-4 1e5)
case_all single_bulk      $FRICTIONLESS --set loading.model=bulk --set loading.box=iso --set system.N=1 \
                          --set box.Lx=3.2 --set box.Ly=3.2 --set box.Lz=3.2 $(P 1e-4 1e5)
# two spheres bonded at contact, stacked along z between pistons
case_all two_spheres      --set initial.kind=two_spheres --set box.Lx=4 --set box.Ly=4 $(P 1e-4 1e5)
# bonded spheres in a periodic box that shrinks isotropically below 2 (1 + l_a)
case_all bulk_bonded_iso  --set initial.kind=random --set loading.model=bulk --set loading.box=iso --set system.N=32 \
                          --set initial.phi=0.1 --set box.Lx=4 --set box.Ly=4 $(P 0.01 1)

# ---------------------------------------------------------------- bad inputs at the extremes
printf 'name\tkey\tvalue\targs\texit\tstderr_lines\tfiles_left\tstderr\n' > "$OUT/bad_inputs.tsv"
bad() {  # bad NAME KEY VALUE ARGS...: must exit 2 with one line naming KEY and VALUE, and leave no file
  local name="$1" key="$2" value="$3"; shift 3
  local f="$OUT/bad/$name.h5"
  # shellcheck disable=SC2068
  timeout -k 5 60 "$OEDO" run -q $@ -o "$f" > "$OUT/bad/$name.out" 2> "$OUT/bad/$name.err"
  local rc=$?
  local left; left=$(cd "$OUT/bad" && ls -1 "$name".h5* 2>/dev/null | tr '\n' ' ')
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$key" "$value" "$*" "$rc" "$(wc -l < "$OUT/bad/$name.err")" "$left" \
      "$(tr '\n' ' ' < "$OUT/bad/$name.err")" >> "$OUT/bad_inputs.tsv"
  printf '%-22s exit %s  %s\n' "$name" "$rc" "$(head -c 150 "$OUT/bad/$name.err")"
}
bad fragility_0          bonds.fragility 0       --set bonds.fragility=0
bad fragility_negative   bonds.fragility -1      --set bonds.fragility=-1
bad fragility_nan        bonds.fragility nan     --set bonds.fragility=nan
bad fragility_1e9        bonds.fragility 1e9     --set bonds.fragility=1e9
bad P_1_negative         pressure.P_1    -1      --set pressure.P_1=-1
bad P_max_negative       pressure.P_max  -1e5    --set pressure.P_max=-1e5
bad P_1_inf              pressure.P_1    inf     --set pressure.P_1=inf
bad P_max_below_P_1      pressure.P_max  1       --set pressure.P_1=10 --set pressure.P_max=1
bad c_core_0             core.c_core     0       --set core.c_core=0
bad c_core_1e7           core.c_core     1e7     --set core.c_core=1e7
bad N_0                  system.N        0       --set system.N=0
bad N_0_random           system.N        0       --set system.N=0 --set initial.kind=random
bad ratio_1              pressure.ratio  1       --set pressure.ratio=1
bad tolerance_0          solver.tolerance 0      --set solver.tolerance=0
bad explicit_max_steps_0 solver.explicit_max_steps 0 --set solver.explicit_max_steps=0 --solver explicit
# one sphere, random start between pistons: the default initial.phi = 0.3 in the default 11 x 11 box
# makes a column lower than one diameter; the key to change is initial.phi (or the box)
bad random_column_thin   initial.phi     0.3     --set system.N=1 --set initial.kind=random
printf '[bonds]\nfragility = 0\n' > "$OUT/bad/fragility_0.toml"
bad fragility_0_in_file  bonds.fragility 0       "$OUT/bad/fragility_0.toml"

T1=$(date +%s.%N)
awk -F'\t' 'NR > 1 {c += $5; w += $4} END {printf "oedo runs: %.1f s CPU, %.1f s wall\n", c, w}' "$OUT/runs.tsv" | tee "$OUT/total.txt"
awk "BEGIN {printf \"run.sh wall time: %.1f s\n\", $T1 - $T0}" | tee -a "$OUT/total.txt"
