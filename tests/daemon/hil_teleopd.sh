#!/usr/bin/env bash
# HIL (1), inside user-mode Linux (teleop_add_hil_test): teleopd with the mock master and six
# `drivesim` processes (one per node, each at its start posture) on vcan0/vcan1 as separate
# processes, config/examples/hil.yaml.
#   run 1: configure + enable, `teleopctl engage`, follow (conical pendulum), `teleopctl status`
#          while following, one clutch stroke (disengage, engage), SIGTERM -> exit 0 with the
#          drives disabled; tracking within a functional bound;
#   run 2: drivesim of node 5 killed while following -> fault within heartbeat timeout + 1 cycle
#          (position TPDOs stop first, so the fault is "drive feedback lost" after
#          can.tpdo_miss_limit cycles, well inside the bound).
# Usage: hil_teleopd.sh TELEOPD DRIVESIM TELEOPCTL CONFIG
set -uo pipefail
teleopd=${1:?teleopd}; drivesim=${2:?drivesim}; teleopctl=${3:?teleopctl}; config=${4:?config}
out=${TELEOP_UML_OUT:-$(mktemp -d)}
socket=/tmp/teleopd-hil.sock
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT
fail() { echo "hil_teleopd: FAIL: $*"; for f in "$out"/teleopd*.log; do echo "--- $f"; tail -30 "$f"; done; exit 1; }
[[ -n "${TELEOP_IN_UML:-}" ]] || echo "hil_teleopd: warning: not inside UML (TELEOP_IN_UML unset)"
ip link show vcan0 > /dev/null 2>&1 || fail "vcan0 missing"

# Start posture [0, -0.7, -0.2, 0, 1.2, 0] rad at 20860.7567 counts/rad (config/examples/hil.yaml).
declare -A start=([1]=0 [2]=-14603 [3]=-4172 [4]=0 [5]=25033 [6]=0)
declare -A iface=([1]=vcan0 [2]=vcan0 [3]=vcan0 [4]=vcan1 [5]=vcan1 [6]=vcan1)
declare -A dpid=()
start_drive() {
  "$drivesim" --bus "${iface[$1]}:$1" --initial-position "${start[$1]}" --rt-priority 60 \
    --lag-ms 1 --delay-cycles 1 > "$out/drivesim-$1.log" 2>&1 &
  dpid[$1]=$!
  pids+=($!)
}
for n in 1 2 3 4 5 6; do start_drive "$n"; done
sleep 1

# ---- run 1 ----
ctl() { TELEOPD_SOCKET=$socket "$teleopctl" --timeout 10000 "$@"; }
wait_log() {  # wait_log FILE PATTERN SECONDS
  for _ in $(seq 1 $(($3 * 10))); do
    grep -q "$2" "$1" && return 0
    sleep 0.1
  done
  return 1
}
"$teleopd" -c "$config" > "$out/teleopd1.out" 2> "$out/teleopd1.log" &
tp=$!
pids+=($tp)
wait_log "$out/teleopd1.log" "enabling -> ready" 60 || fail "run 1 never reached ready"
ctl engage || fail "run 1: teleopctl engage"
wait_log "$out/teleopd1.log" "ready -> following" 10 || fail "run 1 never reached following"
sleep 2
TELEOPD_SOCKET=$socket "$teleopctl" status > "$out/status.txt" 2>&1 || fail "teleopctl status: $(cat "$out/status.txt")"
grep -qi "following" "$out/status.txt" || fail "status does not show following: $(cat "$out/status.txt")"
echo "hil_teleopd: status while following:"; sed 's/^/  /' "$out/status.txt" | head -20
ctl disengage || fail "run 1: teleopctl disengage"   # one clutch stroke
sleep 1
ctl engage || fail "run 1: teleopctl engage (after the stroke)"
sleep 2
kill -TERM "$tp"
wait "$tp"
rc=$?
[[ $rc -eq 0 ]] || fail "run 1: teleopd exit status $rc after SIGTERM"
cat "$out/teleopd1.out"
grep -q "engagements 2" "$out/teleopd1.out" || fail "run 1: expected 2 engagements (one clutch stroke)"
grep -q "faults 0" "$out/teleopd1.out" || fail "run 1: faults while following"
grep -q "following -> stopping\|ready -> stopping" "$out/teleopd1.log" || fail "run 1: no stopping state"
grep -q "drives disabled" "$out/teleopd1.log" || fail "run 1: drives not disabled after SIGTERM"
# Measured tracking: functional bound in the single-CPU guest (timing there is not representative).
max_mm=$(sed -n 's/.*(measured) rms [0-9.]* mm max \([0-9.]*\) mm.*/\1/p' "$out/teleopd1.out")
awk -v m="$max_mm" 'BEGIN { exit !(m != "" && m < 2.0) }' || fail "run 1: measured tracking max $max_mm mm >= 2 mm"

# ---- run 2: drivesim of node 5 dies while following ----
"$teleopd" -c "$config" --duration 30 > "$out/teleopd2.out" 2> "$out/teleopd2.log" &
tp=$!
pids+=($tp)
wait_log "$out/teleopd2.log" "enabling -> ready" 60 || fail "run 2 never reached ready"
ctl engage || fail "run 2: teleopctl engage"
wait_log "$out/teleopd2.log" "ready -> following" 10 || fail "run 2 never reached following"
sleep 1
t_kill=$(python3 -c 'import time; print(time.monotonic())')  # CLOCK_MONOTONIC, the loop's clock
kill -KILL "${dpid[5]}"
wait_log "$out/teleopd2.log" "following -> fault" 10
kill -TERM "$tp"
wait "$tp"
line=$(grep "following -> fault: \(drive feedback lost\|heartbeat lost\)" "$out/teleopd2.log" | head -1)
[[ -n "$line" ]] || fail "run 2: no fault after drivesim was killed"
t_fault=$(sed -n 's/.*\[t=\([0-9.]*\) s\].*/\1/p' <<< "$line")
# Bound: can.heartbeat_timeout_ms (60) + 1 cycle, plus 10 ms for the kill to take effect in the
# single-CPU guest.
awk -v a="$t_kill" -v b="$t_fault" 'BEGIN { d = (b - a) * 1000; printf "hil_teleopd: fault %.1f ms after the kill (bound 61 ms + 10 ms)\n", d; exit !(d <= 71) }' ||
  fail "run 2: fault too late: $line"
echo "hil_teleopd: PASS"
