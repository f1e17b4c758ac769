#!/usr/bin/env bash
# Peer benchmark oedo vs LAMMPS (issue 5, item 3): see README.md beside this script.
#
# Usage: bench/peer/run_peer.sh [N ...] [-- peer.py options]
#   N defaults to 1000 4000; phi = 0.645 0.70, seed 1 (peer.py --phi/--seeds to change; with
#   --seeds 1 2 3 4 5 the summary compares medians over five random starts, as it should: one
#   start is one draw of a chaotic path).
#   OEDO=path/to/oedo (default build/oedo), LMP=lmp, PEER_TIMEOUT=600 (seconds per run),
#   PEER_LAMMPS=fire-verlet,fire-verlet-dt0.03,fire-verlet-dt0.06,fire,cg,cg-forcezero,fire-verlet-table
#   (the LAMMPS settings run, see peer.py), PEER_OEDO=newton,lbfgs,lbfgs-newton.
# Prints one table and writes bench/peer/results.md; work files go to a new /tmp/oedo-peer.*.
# Runs one serial process at a time (OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
export OEDO=${OEDO:-$repo/build/oedo}
case "$OEDO" in /*) ;; *) OEDO=$(pwd)/$OEDO ;; esac
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 PYTHONDONTWRITEBYTECODE=1
PY=${PYTHON:-/usr/bin/python3}
ns=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do ns+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
[ ${#ns[@]} -eq 0 ] && ns=(1000 4000)
command -v "${LMP:-lmp}" > /dev/null || { echo "run_peer: no LAMMPS binary '${LMP:-lmp}' (apt-get install lammps)"; exit 2; }
"$here/check_law.sh" > /tmp/oedo-peer-check_law.txt || { cat /tmp/oedo-peer-check_law.txt; exit 1; }
tail -2 /tmp/oedo-peer-check_law.txt
exec "$PY" "$here/peer.py" --n "${ns[@]}" "$@"
