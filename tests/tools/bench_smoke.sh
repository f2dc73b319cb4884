#!/usr/bin/env bash
# scripts/bench runs end to end (2 s per real-time run) and every figure of its table and JSON is a
# number: it fails when a tool's output format changes under the script's parsing. The figures
# themselves are not judged here (a shared machine's timing is not a test); the one exact rule,
# no recording row dropped under simulated time, is.
set -euo pipefail
source_dir=$1
build_dir=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$source_dir/scripts/bench" --seconds 2 --build-dir "$build_dir" --json "$out/bench.json" \
  > "$out/table.md" 2> "$out/log.txt" || { cat "$out/log.txt" "$out/table.md"; exit 1; }
cat "$out/table.md"
fail=0
if grep -nE '(:|\[) *(,|\}|\])|: *$|nan|""' "$out/bench.json"; then
  echo "bench_smoke: a JSON value is empty or not a number (lines above)"; fail=1
fi
# The value column: never empty, no missing number between slashes or before a unit.
if awk -F'|' '/^\| / && !/^\| figure/ {
      v = $3; gsub(/^ +| +$/, "", v)
      if (v == "" || v ~ /(^|\/) *\/|\/ *$|^ *[(x%]|: *\*\*x/) { print NR": "$0; bad = 1 } }
    END { exit bad ? 0 : 1 }' "$out/table.md"; then
  echo "bench_smoke: a figure of the table is missing (lines above)"; fail=1
fi
for key in cyclictest_us teleopd_wake_us wake_p99_ratio sample_age_us kdl_over_step compute_us \
           drive_layer_us sim_speed; do
  grep -q "\"$key\"" "$out/bench.json" || { echo "bench_smoke: '$key' missing"; fail=1; }
done
grep -q '"rows_dropped": 0' "$out/bench.json" ||
  { echo "bench_smoke: recording rows were dropped under --sim-time"; fail=1; }
exit $fail
