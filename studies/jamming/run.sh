#!/usr/bin/env bash
# Jamming study (issue 4, item 10): a fully periodic, frictionless packing of monodisperse harmonic
# spheres (no bonds, k_c = 1, no hard limit) in a cubic box with an isotropic box dof, brought to
# equilibrium (min of E + P V; L-BFGS approach to 1e-5, then Newton to 1e-10) at every pressure.
#
# Protocol of the main cases (N<N>_s<seed>), two oedo runs each:
#   1. quench: a random (overlapping) gas at phi = 0.3 brought to equilibrium at P/P_o = P_QUENCH = 1e-3
#      (one pressure step) -> out/<case>_quench.h5, its state written to out/<case>_start.txt;
#   2. cycle: from that state, P/P_o = 1e-6 ... 0.1 in steps of 10^0.25 (steps 0-20, the first one a
#      decompression from 1e-3 to 1e-6) and back down to 1e-6 (steps 21-40, pressure.unload)
#      -> out/<case>.h5.
# Why the quench: started from the gas directly at P/P_o = 1e-6, Newton does not converge at N = 1000
# (20000 iterations, 1178 s CPU, relative residual 5.3; L-BFGS alone: 200000 evaluations, residual
# 3.4); at P/P_o = 1e-3 it converges in 12 s. The direct protocol is kept as the cases *_direct
# (N256_s1_direct is run; N1000_s1_direct is not in the default list: it is the failure above).
#
#   studies/jamming/run.sh                  every case of ORDER, in that order
#   studies/jamming/run.sh N1000_s1 ...     only the named cases
# A case whose files are complete is skipped; a stopped run is resumed (oedo run --resume), so the
# script can be interrupted and rerun. OEDO=/path/to/oedo selects the binary, PYTHON the python with h5py.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
OEDO="${OEDO:-$HERE/../../build/oedo}"
PYTHON="${PYTHON:-/usr/bin/python3}"
OUT="$HERE/out"
mkdir -p "$OUT"
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"   # one core per run (the BLAS)
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"             # and CHOLMOD's OpenMP threads

PHI0=0.3          # random (overlapping) start
P_QUENCH=1e-3     # quench pressure of stage 1 [P_o]
MODEL="--set loading.model=bulk --set loading.box=iso --set bonds.mode=none --set core.hard_limit=false --set core.k_c=1
 --set solver.lbfgs_approach=1e-5 --set solver.lbfgs_approach_from=0 --set solver.lbfgs_approach_budget=1e6
 --set solver.lbfgs_approach_precondition_every=0"
# (approach_from = 0, budget 1e6: the approach at every minimization, without limit, as the study was
# run before session 6 made the approach conditional and budgeted by default; not preconditioned, as
# it was run before session 15 added the preconditioner, which costs more than it saves on dense
# packings: bench/README.md)
CYCLE="--set pressure.P_1=1e-6 --set pressure.P_max=0.1 --set pressure.ratio=1.7782794100389228 --set pressure.unload=true"
ORDER="N1000_s1 N256_s1 N256_s2 N256_s3 N1000_s2 N1000_s3 N256_s1_direct N1000_s4 N1000_s5 N256_s4 N256_s5 N256_s6 N256_s7 N256_s8"

box_of() {  # side of a cubic box at phi = PHI0 for N spheres of diameter 1
  awk -v n="$1" -v p=$PHI0 'BEGIN { printf "%.15g", (n * 3.141592653589793 / 6 / p)^(1/3) }'
}

# shellcheck source=../lib/resumable_run.sh
source "$HERE/../lib/resumable_run.sh"

run_case() {
  local name="$1" N seed L
  [[ "$name" =~ ^N([0-9]+)_s([0-9]+)(_direct)?$ ]] || { echo "run.sh: unknown case '$name'; known: $ORDER, N1000_s1_direct" >&2; exit 2; }
  N="${BASH_REMATCH[1]}" seed="${BASH_REMATCH[2]}"
  L=$(box_of "$N")
  local gas="--set seed=$seed --set system.N=$N --set initial.kind=random --set initial.phi=$PHI0
   --set box.Lx=$L --set box.Ly=$L --set box.Lz=$L $MODEL"
  if [[ -n "${BASH_REMATCH[3]}" ]]; then   # direct: the cycle from the gas
    oedo_run "$name" "$OUT/$name.h5" $gas $CYCLE
    return
  fi
  oedo_run "${name}_quench" "$OUT/${name}_quench.h5" $gas --set pressure.P_1=$P_QUENCH --set pressure.P_max=$P_QUENCH
  # the quenched state as a position file (folded into the box) and its box side
  L=$("$PYTHON" - "$OUT/${name}_quench.h5" "$OUT/${name}_start.txt" <<'EOF'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    g = f["snapshots/%d" % (f["snapshots"].attrs["count"] - 1)]
    box = np.array(g.attrs["box"])
    np.savetxt(sys.argv[2], np.mod(g["position"][...], box), fmt="%.17g")
print(repr(float(box[0])))
EOF
)
  oedo_run "$name" "$OUT/$name.h5" --set seed=$seed --set system.N=$N --set initial.kind=file \
    --set initial.file="$OUT/${name}_start.txt" --set box.Lx=$L --set box.Ly=$L --set box.Lz=$L $MODEL $CYCLE
}

if [[ $# -gt 0 ]]; then cases="$*"; else cases="$ORDER"; fi
for c in $cases; do run_case "$c"; done
