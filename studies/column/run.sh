#!/usr/bin/env bash
# Column study (paper Fig. 4, issue 4 item 3): every oedo run of the study, into out/.
# Usage: studies/column/run.sh            (OEDO=/path/to/oedo to use another binary)
# Then:  /usr/bin/python3 analyse.py && /usr/bin/python3 plot.py
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
OEDO="${OEDO:-$HERE/../../build/oedo}"
OUT="$HERE/out"
mkdir -p "$OUT"
: > "$OUT/timings.txt"

run() {  # run NAME ARGS...: one oedo run into out/NAME.h5, its wall time logged
  local name="$1"; shift
  local t0=$(date +%s.%N)
  "$OEDO" run -q "$@" -o "$OUT/$name.h5" || [[ $? -eq 3 ]]  # 3: finished, some steps unsettled
  local t1=$(date +%s.%N)
  printf '%-26s %7.1f s   oedo run -q %s\n' "$name" "$(awk "BEGIN {print $t1 - $t0}")" "$*" | tee -a "$OUT/timings.txt"
}

# 6 layers of 3 spheres in contact (a prism), bonds made once at the start and never changed.
# Box 10 x 10 so that a leaning or fallen column does not reach its periodic image. The piston puts
# the whole P A on the column: P_eq = P A / (3 pi a^2) = 42.44 P is the paper's per-sphere load.
COL="--set initial.kind=column --set initial.column_layers=6 --set box.Lx=10 --set box.Ly=10 --set bonds.mode=permanent"
MISSING="--set initial.column_missing=7"   # layer 2 (of 0..5), corner 1: a central sphere
R="--set pressure.ratio=1.7782794100389228"   # 4 pressures per decade
EXPL_P="--set pressure.P_1=2.356194490192345e-6 --set pressure.P_max=1"   # P_eq 1e-4 .. 42
NEWT_P="--set pressure.P_1=1e-10 --set pressure.P_max=1"                  # P_eq 4e-9 .. 42

# Newton (default solver, tolerance 1e-10 relative to pi a^2 P)
run newton                 $COL $R $NEWT_P
run newton_missing         $COL $R $NEWT_P $MISSING
# Newton from scratch at one load each, P_eq = 1e-7 .. 1: does the relaxed column stand?
for e in -7 -6 -5 -4 -3 -2 -1 0; do
  P=$(awk "BEGIN {printf \"%.12e\", 10^($e) * 3 * 3.141592653589793 * 0.25 / 100}")   # P_eq / 42.44
  run single_newton_Peq1e$e $COL --set pressure.P_1=$P --set pressure.P_max=$P
done
# the paper's explicit stepper and its stop rule (moves < a/100 for 20 steps)
run explicit_paper         $COL $R $EXPL_P --solver explicit
run explicit_paper_missing $COL $R $EXPL_P --solver explicit $MISSING
# the paper's own loading: pi a^2 P on each sphere in an end slab (no walls), P = P_eq
run explicit_paper_slab    $COL $R --set loading.model=slab --set pressure.P_1=1e-4 --set pressure.P_max=42.5 --solver explicit
# control: the same stepper at one constant pressure (P_eq = 1e-3), 41 'pressure steps'
run explicit_constant      $COL --solver explicit --set pressure.protocol=linear \
                           --set pressure.P_1=2.356194490192345e-5 --set pressure.step=1e-12 \
                           --set pressure.P_max=2.3561985e-5
# the same stepper with a tight stop (moves < 1e-5 for 20 steps), one pressure per decade,
# capped at 20000 steps per pressure
run explicit_tight         $COL --solver explicit --set solver.explicit_stop_displacement=1e-5 \
                           --set solver.explicit_max_steps=20000 --set pressure.ratio=10 $EXPL_P
# the first measurements' commands, box 3.5 x 3.5 (P_eq = 5.2 P): the column can lean on its periodic image
BOX35="--set initial.kind=column --set initial.column_layers=6 --set box.Lx=3.5 --set box.Ly=3.5 --set bonds.mode=permanent"
run newton_box3.5          $BOX35 --set pressure.ratio=1.778 --set pressure.P_1=1e-10 --set pressure.P_max=1
run explicit_paper_box3.5  $BOX35 --set pressure.ratio=1.778 --set pressure.P_1=1e-4 --set pressure.P_max=10 --solver explicit

# two spheres bonded at contact, one pressure P/P_o = 1e-8 (the bundle of §III)
PAIR="--set initial.kind=two_spheres --set box.Lx=5 --set box.Ly=5 --set bonds.mode=permanent --set pressure.P_1=1e-8 --set pressure.P_max=1e-8"
run pair_newton            $PAIR
run pair_explicit_tight    $PAIR --solver explicit --set solver.explicit_stop_displacement=1e-7 --set solver.explicit_max_steps=2000000
run pair_explicit_paper    $PAIR --solver explicit

awk '{s += $2} END {printf "total oedo time %.1f s\n", s}' "$OUT/timings.txt" | tee -a "$OUT/timings.txt"
