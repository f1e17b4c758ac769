# Sourced by the study scripts: one oedo run per case, resumable. Needs OEDO (the binary) and OUT
# (the output folder). A case with OUT/NAME.done is skipped; one whose file exists was stopped and
# is resumed (oedo run --resume), so a study can be interrupted and rerun. Wall times go to
# OUT/timings.txt.

log_time() {  # name t0 args...
  local name="$1" t0="$2" t1
  shift 2
  t1=$(date +%s.%N)
  printf '%-22s %8.1f s wall   oedo run %s\n' "$name" "$(awk "BEGIN {print $t1 - $t0}")" "$(echo "$@")" \
    | tee -a "$OUT/timings.txt"
}

oedo_run() {  # name file args...: run (or resume) one oedo run, skip it when done
  local name="$1" file="$2" t0
  shift 2
  if [[ -e "$OUT/$name.done" ]]; then echo "# $name: done already"; return; fi
  t0=$(date +%s.%N)
  if [[ -e "$file" ]]; then
    "$OEDO" run -q --resume "$file" || [[ $? -eq 3 ]]  # 3: finished, some steps unsettled (/steps says which)
    log_time "$name" "$t0" --resume "$file"
  else
    # shellcheck disable=SC2068
    "$OEDO" run -q $@ -o "$file" || [[ $? -eq 3 ]]
    log_time "$name" "$t0" "$@"
  fi
  touch "$OUT/$name.done"
}
