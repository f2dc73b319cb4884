#!/bin/sh
# teleopd --check-config refuses every bad input file with exit 1 and a message naming the file,
# the line where there is one, and what is allowed; never a hang (each run is bounded by timeout).
# Usage: check_config_bad_inputs.sh TELEOPD SOURCE_DIR
set -u
teleopd=$1
src=$2
dir=$(mktemp -d "${TMPDIR:-/tmp}/teleop_checkcfg.XXXXXX") || exit 1
trap 'rm -rf "$dir"' EXIT
good=$src/config/teleopd.yaml
failures=0

# expect NAME FILE SUBSTRING: exit status 1 within 10 s and SUBSTRING in the output.
expect() {
  out=$(timeout 10 "$teleopd" --check-config --config "$2" 2>&1)
  rc=$?
  if [ "$rc" -ne 1 ]; then
    echo "FAIL $1: exit $rc (expected 1; 124 = hung):"
    echo "$out" | head -5
    failures=$((failures + 1))
  elif ! printf '%s' "$out" | grep -qF -- "$3"; then
    echo "FAIL $1: no '$3' in:"
    echo "$out" | head -5
    failures=$((failures + 1))
  else
    echo "ok   $1: $(echo "$out" | head -1)"
  fi
}

# The good file passes (so a failure below is the input, not the set-up).
if ! timeout 10 "$teleopd" --check-config --config "$good" >/dev/null 2>&1; then
  echo "FAIL set-up: $good does not pass --check-config"
  exit 1
fi
# A copy that finds the robot files next to it.
mkdir -p "$dir/cfg" && cp -r "$src/config/robots" "$dir/cfg/" && cp "$good" "$dir/cfg/good.yaml"
base=$dir/cfg/good.yaml
limit="allowed: a regular file of at most 1048576 bytes (1 MiB)"

expect "character device" /dev/zero "/dev/zero: not a regular file (a character device); $limit"
mkfifo "$dir/fifo.yaml"
expect "FIFO" "$dir/fifo.yaml" "not a regular file (a FIFO); $limit"
expect "directory" "$dir" "not a regular file (a directory); $limit"
cp "$base" "$dir/big.yaml" && truncate -s 1048577 "$dir/big.yaml"
expect "oversize" "$dir/big.yaml" "big.yaml: 1048577 bytes; $limit"

{ cat "$base"; printf 'safety:\n  max_joint_error_rad: 0.5\n'; } > "$dir/cfg/dup.yaml"
expect "duplicate section" "$dir/cfg/dup.yaml" "safety: duplicate key 'safety': first at line"
{ cat "$base"; printf -- '---\nloop:\n  rate_hz: 500\n'; } > "$dir/cfg/two.yaml"
expect "second document" "$dir/cfg/two.yaml" "a second YAML document starts here"
sed 's/^  rate_hz: 1000/\trate_hz: 1000/' "$base" > "$dir/cfg/tab.yaml"
expect "tab" "$dir/cfg/tab.yaml" "a tab in the indentation"
sed 's/^  level: info/  level: "info/' "$base" > "$dir/cfg/quote.yaml"
expect "unclosed quote" "$dir/cfg/quote.yaml" "unclosed quote"
{ cat "$base"; printf 'extra: %s%s\n' "$(printf '%0.s[' $(seq 30))" "$(printf '%0.s]' $(seq 30))"; } \
  > "$dir/cfg/deep.yaml"
expect "deep nesting" "$dir/cfg/deep.yaml" "nesting deeper than 20 levels"
sed "s|robot_file: robots/puma560_like.yaml|robot_file: /dev/zero|" "$base" > "$dir/cfg/robot.yaml"
expect "robot file /dev/zero" "$dir/cfg/robot.yaml" "robot file '/dev/zero' is not usable"

if [ "$failures" -ne 0 ]; then
  echo "$failures case(s) failed"
  exit 1
fi
echo "all bad inputs refused with exit 1"
