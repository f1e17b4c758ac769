#!/usr/bin/env bash
# Compaction studies (issue 4, items 4-7): the paper's sediment compacted with Newton from P/P_o = 0.01
# to 10^4 (the default protocol), at several fragilities (Fig. 8-11), sizes and pin counts (Fig. 5),
# and with the paper's slab loading instead of the pistons (item 7). One oedo run per case, into out/.
#   studies/compaction/run.sh                 every case, in the order below
#   studies/compaction/run.sh fig8_Ed9_s1 ... only the named cases
# A case whose file is complete is skipped; one that was stopped is resumed (oedo run --resume), so
# the script can be interrupted and rerun. OEDO=/path/to/oedo selects the binary.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
OEDO="${OEDO:-$HERE/../../build/oedo}"
OUT="$HERE/out"
mkdir -p "$OUT"
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"   # one core per run: runs may go side by side

declare -A CASE
for s in 1 2; do
  for e in 0.04 4 9 360 10000; do CASE[fig8_Ed${e}_s$s]="--set seed=$s --set bonds.fragility=$e"; done
done
CASE[slab_Ed9_s1]="--set seed=1 --set bonds.fragility=9 --set loading.model=slab"
# Cases whose bond passes (0.04) or slab membership (slab) cycle without a fixed point from some
# pressure on: the pass count is capped at 40, so such a step ends unsettled (flagged in /steps) in
# the state of its 40th converged minimization instead of costing 500 passes (17-19 CPU minutes).
for s in 1 2; do
  CASE[fig8_Ed0.04_cap40_s$s]="--set seed=$s --set bonds.fragility=0.04 --set solver.max_passes=40"
done
# E_d/E_o = 10^4 at c_core = 1 (k_c = 5e3 k instead of 5e4 k): with the default c_core = 10 the first
# step's Newton passes each hit 20000 iterations (README). The paper finds no dependence on c_core
# within 1-30; fig8_Ed9_c1_s1 measures that at E_d/E_o = 9 against fig8_Ed9_s1.
for s in 1 2; do
  CASE[fig8_Ed10000_c1_s$s]="--set seed=$s --set bonds.fragility=10000 --set core.c_core=1"
done
CASE[fig8_Ed9_c1_s1]="--set seed=1 --set bonds.fragility=9 --set core.c_core=1"
# Its reference: fig8_Ed9_s1 again (c_core = 10, the default), with the build that ran fig8_Ed9_c1_s1.
CASE[fig8_Ed9_c10_s1]="--set seed=1 --set bonds.fragility=9 --set core.c_core=10"
CASE[slab_Ed9_cap40_s1]="--set seed=1 --set bonds.fragility=9 --set loading.model=slab --set solver.max_passes=40"
CASE[fig5_Ed1_N256_nt200]="--set bonds.fragility=1 --set system.N=256"
CASE[fig5_Ed1_N512_nt200]="--set bonds.fragility=1 --set system.N=512"
# theta_min scaled as 0.2 sqrt(200 / n_t): the same pin coverage as the default (n_t = 400 at 0.2 jams).
CASE[fig5_Ed1_N512_nt300]="--set bonds.fragility=1 --set system.N=512 --set system.n_t=300 --set system.theta_min=0.1633"
CASE[fig5_Ed1_N512_nt400]="--set bonds.fragility=1 --set system.N=512 --set system.n_t=400 --set system.theta_min=0.1414"
ORDER="fig8_Ed9_s1 fig8_Ed0.04_s1 fig8_Ed4_s1 fig8_Ed360_s1 fig8_Ed10000_s1 slab_Ed9_s1 fig5_Ed1_N512_nt200
fig5_Ed1_N256_nt200 fig5_Ed1_N512_nt300 fig5_Ed1_N512_nt400 fig8_Ed9_s2 fig8_Ed0.04_s2 fig8_Ed4_s2 fig8_Ed360_s2
fig8_Ed10000_s2 fig8_Ed0.04_cap40_s1 fig8_Ed0.04_cap40_s2 slab_Ed9_cap40_s1
fig8_Ed10000_c1_s1 fig8_Ed10000_c1_s2 fig8_Ed9_c1_s1 fig8_Ed9_c10_s1"

# shellcheck source=../lib/resumable_run.sh
source "$HERE/../lib/resumable_run.sh"

run_case() {
  [[ -v CASE[$1] ]] || { echo "run.sh: unknown case '$1'; known: $ORDER" >&2; exit 2; }
  # shellcheck disable=SC2086
  oedo_run "$1" "$OUT/$1.h5" ${CASE[$1]}
}

if [[ $# -gt 0 ]]; then cases="$*"; else cases="$ORDER"; fi
for c in $cases; do run_case "$c"; done
