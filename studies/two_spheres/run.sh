#!/usr/bin/env bash
# Two spheres from contact to rupture (paper Sec. III, Fig. 3, Eq. 5): every number of README.md.
# Builds study_two_spheres into $BUILD (default <repo>/build) if needed, writes CSVs into out/,
# then plots. JOBS sets the build parallelism (default 1). About 2 minutes on one core.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
BUILD="${BUILD:-$root/build}"
[[ "$BUILD" = /* ]] || BUILD="$root/$BUILD"
[ -f "$BUILD/CMakeCache.txt" ] || cmake -S "$root" -B "$BUILD" -DOEDO_BUILD_TESTS=OFF
cmake --build "$BUILD" -j"${JOBS:-1}" --target study_two_spheres
bin="$BUILD/studies/study_two_spheres"
scene="$here/two_spheres.toml"
out="$here/out"
mkdir -p "$out"
echo "block,seconds" > "$out/timings.csv"
printf 'name\tseconds\tcommand\n' > "$out/commands.tsv"

# Runs the study program with the shared scene, its summary into out/NAME.csv, and logs the
# command (as run from this folder) and its wall time in out/commands.tsv: study NAME ARGS...
study() {
  local name=$1
  shift
  local t0=$EPOCHREALTIME
  "$bin" "$scene" --summary "$out/$name.csv" "$@"
  local args="$*"
  awk -v n="$name" -v a="$t0" -v b="$EPOCHREALTIME" -v c="study_two_spheres two_spheres.toml ${args//"$out/"/out/}" \
    'BEGIN { printf "%s\t%.2f\t%s --summary out/%s.csv\n", n, b - a, c, n }' >> "$out/commands.tsv"
}

# Runs one block and records its wall time: timed NAME COMMAND...
timed() {
  local name=$1 t0=$EPOCHREALTIME
  shift
  "$@"
  awk -v n="$name" -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%s,%.1f\n", n, b - a }' >> "$out/timings.csv"
}

# Pins: theta_min = 0.2 sqrt(200 / n_t) keeps the paper's coverage (0.2 rad for 200 pins) at every
# n_t; 400 pins at 0.2 rad do not fit (random sequential addition jams near 218).
theta() { awk -v n="$1" 'BEGIN { printf "%.6f", 0.2 * sqrt(200 / n) }'; }

# 1. Fig. 3: E_d/E_o = 9 (l_max/2a = 2), n_t = 200, l_a = l_o = 1/2; 20 pin seeds per variant.
fig3() {
  study fig3_frozen_summary --variant frozen --seeds 20 --curve "$out/fig3_frozen.csv"
  study fig3_relaxed_summary --variant relaxed --seeds 20 --curve "$out/fig3_relaxed.csv" \
    --newton-check "$out/newton_check.csv"
  study fig3_rotations_summary --variant rotations --seeds 20 --curve "$out/fig3_rotations.csv"
  # The same relaxation with passes that never create: isolates the bonds made after the turn at contact.
  study fig3_relaxed_break_only_summary --variant relaxed --break-only --seeds 20 \
    --curve "$out/fig3_relaxed_break_only.csv"
}

# 2. Bonds at contact against n_t l_a / 4a; 50 seeds each.
bonds() {
  for nt in 100 200 400; do
    for la in 0.25 0.5; do
      study bonds_nt${nt}_la$la --contact-only --seeds 50 --set system.n_t=$nt \
        --set system.theta_min="$(theta $nt)" --set bonds.l_a=$la
    done
  done
}

# 3. F_max over the fragility, frozen (20 seeds) and relaxed (10 seeds); Eq. (5) also at n_t = 400.
fmax() {
  for f in 0.04 1 4 9 100 360; do
    study fmax_frozen_Ed$f --variant frozen --seeds 20 --set bonds.fragility=$f \
      --curve "$out/fmax_frozen_Ed${f}_curve.csv"
    study fmax_relaxed_Ed$f --variant relaxed --seeds 10 --set bonds.fragility=$f
  done
  for v in frozen relaxed; do
    study fmax_${v}_Ed1_nt400 --variant $v --seeds 10 --set bonds.fragility=1 --set system.n_t=400 \
      --set system.theta_min="$(theta 400)"
  done
}

timed fig3 fig3
timed bonds bonds
timed fmax fmax
timed plot /usr/bin/python3 "$here/plot.py"
cat "$out/timings.csv"
