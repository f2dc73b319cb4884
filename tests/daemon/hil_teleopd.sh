#!/usr/bin/env bash
# HIL (1), inside user-mode Linux (teleop_add_hil_test): teleopd with the mock master and one
# `drivesim` process per bus (vcan0: nodes 1-3, vcan1: nodes 4-6) as separate processes, with
# tests/daemon/hil-uml.yaml (config/examples/hil.yaml at a loop rate that fits the guest; why:
# the comment at its top).
#   run 1: start-up (boot-up, SDO configuration, enable) -> ready; the mock's button schedule
#          engages, makes one clutch stroke (release, press) and engages again; `teleopctl status`
#          while following; SIGTERM -> exit 0, "6 drives disabled" (every drive acknowledged
#          'switch on disabled' / 'ready to switch on'); measured tracking within the bound below;
#   run 2: `teleopctl engage` without the button does not engage (hold mode); engaged by the
#          button; the drivesim of bus vcan1 (nodes 4-6) is killed while
#          following -> fault "heartbeat lost" for a node of vcan1, after the kill and within
#          can.heartbeat_timeout_ms + 1 cycle of it; no heartbeat timeout of a live drive before.
# Heartbeat margins (can.drive_heartbeat_ms / heartbeat_timeout_ms in hil-uml.yaml): chosen from
# what the guest does, docs/testing.md "hil_teleopd: the guest's timing and the heartbeat margins".
# Each drivesim reports every time it did not run for more than 20 ms (--stall-report-ms), and at
# exit its longest heartbeat gap; a heartbeat fault of a live drive is shown with those reports.
# Usage: hil_teleopd.sh TELEOPD DRIVESIM TELEOPCTL CONFIG
set -uo pipefail
teleopd=${1:?teleopd}; drivesim=${2:?drivesim}; teleopctl=${3:?teleopctl}; config=${4:?config}
out=${TELEOP_UML_OUT:-$(mktemp -d)}
socket=/tmp/teleopd-hil.sock
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  sleep 1
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  wait 2>/dev/null
}
trap cleanup EXIT
fail() {
  echo "hil_teleopd: FAIL: $*"
  ps -eLo pid,lwp,cls,rtprio,pcpu,stat,comm 2>/dev/null | grep -v " \[\|kworker" | tail -25
  for f in "$out"/teleopd*.log "$out"/drivesim-*.log; do [[ -f $f ]] && { echo "--- $f"; tail -30 "$f"; }; done
  exit 1
}
[[ -n "${TELEOP_IN_UML:-}" ]] || echo "hil_teleopd: warning: not inside UML (TELEOP_IN_UML unset)"
ip link show vcan0 > /dev/null 2>&1 || fail "vcan0 missing"
ip link show vcan1 > /dev/null 2>&1 || fail "vcan1 missing"

# Figures from the config, so the bounds follow it.
cfgval() { sed -n "s/^ *$1: *\([0-9.]*\).*/\1/p" "$config" | head -1; }
rate_hz=$(cfgval rate_hz)
hb_timeout_ms=$(cfgval heartbeat_timeout_ms)
hb_period_ms=$(cfgval drive_heartbeat_ms)
[[ -n $rate_hz && -n $hb_timeout_ms && -n $hb_period_ms ]] ||
  fail "cannot read loop.rate_hz / can.heartbeat_timeout_ms / can.drive_heartbeat_ms from $config"
"$teleopd" --check-config --config "$config" > "$out/check-config.txt" 2>&1 ||
  fail "--check-config: $(cat "$out/check-config.txt")"

# One drivesim per bus (three drives each). Priority: SCHED_FIFO 70, below the loop's 80
# (docs/reference.md#linux-and-uml-for-hil-tests), so a cycle's frames reach drivesim after the loop
# has sent them all, and drivesim answers while the loop sleeps. (Before the CAN layer batched a
# cycle's frames into one system call per bus, teleopd's start-up polling kept the one CPU busy and
# drivesim had to run above the loop, FIFO 90; then it pre-empted the loop at every frame and the
# cycle took ~2 ms in the guest. Now: p50 ~0.43 ms.) Override with TELEOP_HIL_DRIVESIM_RT.
# All drives power on at count 0; the config's joint offsets make that the start posture.
# --period-us 5000: SYNC wakes it every cycle anyway; a shorter idle poll only costs system calls.
drivesim_rt=${TELEOP_HIL_DRIVESIM_RT:-70}
declare -A dpid=()
start_bus() {  # start_bus IFACE NODES
  "$drivesim" --bus "$1:$2" --initial-position 0 --rt-priority "$drivesim_rt" --lag-ms 1 --delay-cycles 1 \
    --period-us 5000 --stall-report-ms 20 > "$out/drivesim-$1.log" 2>&1 &
  dpid[$1]=$!
  pids+=($!)
}
start_bus vcan0 1,2,3
start_bus vcan1 4,5,6
sleep 1
for b in vcan0 vcan1; do kill -0 "${dpid[$b]}" 2>/dev/null || fail "drivesim on $b did not start"; done

ctl() { TELEOPD_SOCKET=$socket "$teleopctl" --timeout 10000 "$@"; }
wait_log() {  # wait_log FILE PATTERN SECONDS: stops early when teleopd ($tp) has exited
  for _ in $(seq 1 $(($3 * 10))); do
    grep -q "$2" "$1" && return 0
    kill -0 "$tp" 2>/dev/null || { grep -q "$2" "$1"; return; }
    sleep 0.1
  done
  return 1
}
log_t() { sed -n "/$2/{s/.*\[t=\([0-9.]*\) s\].*/\1/p;q}" "$1"; }  # first [t=...] of a line
# live_hb_fault LOG [T_KILL]: fails when LOG has a heartbeat timeout of a drive that was alive (any
# before T_KILL, or of a vcan0 node 1-3 at any time), naming what each drivesim reported about its
# own stalls in the second before it (an emulator that did not run sends no heartbeat: the guest
# stalled or the loop starved it; teleopd saw the gap correctly).
live_hb_fault() {
  local line t
  line=$(awk -v k="${2:-1e18}" '/heartbeat timeout/ {
      t = $0; sub(/.*\[t=/, "", t); sub(/ s\].*/, "", t); n = $0; sub(/.*drive /, "", n); sub(/:.*/, "", n)
      if (t + 0 < k + 0 || n + 0 <= 3) { print; exit } }' "$1")
  [[ -z $line ]] && return 0
  t=$(sed -n 's/.*\[t=\([0-9.]*\) s\].*/\1/p' <<< "$line")
  local stalls
  stalls=$(cat "$out"/drivesim-*.log 2>/dev/null | awk -v t="$t" '/did not run/ {
      u = $0; sub(/.*until t=/, "", u); sub(/ s.*/, "", u); if (u + 0 >= t - 1 && u + 0 <= t + 0.1) print }' |
    tr '\n' ';')
  fail "heartbeat timeout of a live drive: $line; drivesim in the second before: ${stalls:-no stall over 20 ms reported}"
}

# ---- run 1: clutch by the mock's button schedule ----
"$teleopd" -c "$config" > "$out/teleopd1.out" 2> "$out/teleopd1.log" &
tp=$!
pids+=($tp)
wait_log "$out/teleopd1.log" "enabling -> ready" 60 || fail "run 1 never reached ready"
t_start=$(log_t "$out/teleopd1.log" "init\|configuring")
t_ready=$(log_t "$out/teleopd1.log" "enabling -> ready")
echo "hil_teleopd: run 1 start-up ${t_start} -> ready ${t_ready} s"
wait_log "$out/teleopd1.log" "ready -> following" 20 ||
  fail "run 1 never reached following (first button press in the config's mock.buttons)"
wait_log "$out/teleopd1.log" "following -> ready" 10 || fail "run 1: no clutch release"
n_follow=0
for _ in $(seq 1 100); do
  n_follow=$(grep -c "ready -> following" "$out/teleopd1.log")
  [[ $n_follow -ge 2 ]] && break
  sleep 0.1
done
[[ $n_follow -ge 2 ]] || fail "run 1: not engaged again after the clutch stroke"
sleep 2
TELEOPD_SOCKET=$socket "$teleopctl" status > "$out/status.txt" 2>&1 || fail "teleopctl status: $(cat "$out/status.txt")"
grep -qi "following" "$out/status.txt" || fail "status does not show following: $(cat "$out/status.txt")"
echo "hil_teleopd: status while following:"; sed 's/^/  /' "$out/status.txt" | head -30
kill -TERM "$tp"
wait "$tp"
rc=$?
[[ $rc -eq 0 ]] || fail "run 1: teleopd exit status $rc after SIGTERM"
cat "$out/teleopd1.out"
live_hb_fault "$out/teleopd1.log"
grep -q "engagements 2," "$out/teleopd1.out" || fail "run 1: expected 2 engagements (one clutch stroke)"
grep -q "faults 0," "$out/teleopd1.out" || fail "run 1: faults while following"
grep -q "following -> stopping" "$out/teleopd1.log" || fail "run 1: SIGTERM while following did not stop"
grep -q "6 drives disabled" "$out/teleopd1.log" || fail "run 1: drives not disabled after SIGTERM"
grep -q "disabling the drives on shutdown" "$out/teleopd1.log" && fail "run 1: disabling failed"
for b in vcan0 vcan1; do kill -0 "${dpid[$b]}" 2>/dev/null || fail "drivesim on $b died in run 1"; done
# Tracking bound (measured tip vs reference, teleopd's summary). The error is the tip speed times
# the feedback latency: 0.094 m/s (mock: 0.03 m at 0.5 Hz) x (1 cycle transport delay + 1 cycle
# SYNC-sampled feedback + 1 ms lag) = 0.094 m/s x 9 ms = 0.85 mm at 250 Hz (0.3 mm at 1 kHz).
# Bound: 3 x that for the RMS (measured at 250 Hz: rms 0.76 mm, max 1.24 mm).
# (the summary's second line: measured slave vs the filtered master, the controller's reference)
acc='vs the filtered master (control accuracy): measured rms'
max_mm=$(sed -n "s/.*$acc [0-9.]* mm max \([0-9.]*\) mm.*/\1/p" "$out/teleopd1.out")
rms_mm=$(sed -n "s/.*$acc \([0-9.]*\) mm.*/\1/p" "$out/teleopd1.out")
bound_mm=$(awk -v r="$rate_hz" 'BEGIN { printf "%.2f", 3 * 0.0942 * (2000 / r + 1) }')
awk -v m="$rms_mm" -v b="$bound_mm" 'BEGIN { exit !(m != "" && m + 0 > 0 && m < b) }' ||
  fail "run 1: measured tracking rms '$rms_mm' mm not in (0, $bound_mm) mm"
# The maximum also sees the guest's worst stall: the whole UML guest is sometimes descheduled by
# its host for tens of ms (seen: 56 ms), while the master moves on at up to 0.094 m/s and the
# slave waits. So the maximum may exceed the bound by that speed times the longest stall of the
# run (the larger of teleopd's wake-up and compute maxima, from its summary).
stall_ms=$(sed -n 's/.*wake-up latency p50 [0-9.]* us p99 [0-9.]* us max \([0-9.]*\) us; compute p50 [0-9.]* us p99 [0-9.]* us max \([0-9.]*\) us.*/\1 \2/p' "$out/teleopd1.out" |
  awk '{ m = ($1 > $2 ? $1 : $2) / 1000; printf "%.1f", m }')
[[ -n $stall_ms ]] || fail "run 1: no loop timing in teleopd's summary"
# The measured tip is drivesim's feedback, so a drivesim kept off the guest's CPU while teleopd ran
# on (seen: 73 ms, teleopd's own maxima 18 ms) holds the slave back as well: its longest stall
# while run 1 followed counts too (drivesim reports those over 20 ms; below, teleopd's cover it).
t_f1=$(log_t "$out/teleopd1.log" "ready -> following")
t_s1=$(log_t "$out/teleopd1.log" "following -> stopping")
ds_stall_ms=$(cat "$out"/drivesim-*.log | awk -v a="$t_f1" -v b="$t_s1" '/did not run/ {
    u = $0; sub(/.*until t=/, "", u); sub(/ s.*/, "", u); d = $0; sub(/.*for /, "", d); sub(/ ms.*/, "", d)
    if (u + 0 >= a && u + 0 <= b + 0.1 && d + 0 > m) m = d + 0 } END { printf "%.1f", m }')
stall_ms=$(awk -v s="$stall_ms" -v d="$ds_stall_ms" 'BEGIN { printf "%.1f", (d > s ? d : s) }')
max_bound_mm=$(awk -v b="$bound_mm" -v s="$stall_ms" 'BEGIN { printf "%.2f", 2 * b + 0.0942 * s }')
awk -v m="$max_mm" -v b="$max_bound_mm" 'BEGIN { exit !(m != "" && m + 0 > 0 && m < b) }' ||
  fail "run 1: measured tracking max '$max_mm' mm not in (0, $max_bound_mm) mm (longest stall $stall_ms ms)"
echo "hil_teleopd: run 1 tracking (measured) rms $rms_mm mm (bound $bound_mm) max $max_mm mm (bound $max_bound_mm, longest stall $stall_ms ms)"
# The servo latency identified over the bus (mapping.latency_compensation.mode: identified): the
# position a drivesim reports for a SYNC follows the target it received one SYNC earlier, through
# its interpolation and servo lag, and the loop pairs the previous cycle's command with this
# cycle's reading: about 2 cycles + 1 ms = 9 ms at 250 Hz. Bound: 1.5 to 4 cycles + 1 ms.
lat_ms=$(sed -n 's/.*servo latency identified \([0-9.]*\) ms.*/\1/p' "$out/teleopd1.out")
[[ -n $lat_ms ]] || fail "run 1: no identified servo latency in teleopd's summary"
grep -q "servo latency identified $lat_ms ms (not valid)" "$out/teleopd1.out" &&
  fail "run 1: the identified servo latency $lat_ms ms is not valid"
lat_lo=$(awk -v r="$rate_hz" 'BEGIN { printf "%.2f", 1500 / r + 1 }')
lat_hi=$(awk -v r="$rate_hz" 'BEGIN { printf "%.2f", 4000 / r + 1 }')
awk -v m="$lat_ms" -v lo="$lat_lo" -v hi="$lat_hi" 'BEGIN { exit !(m > lo && m < hi) }' ||
  fail "run 1: identified servo latency $lat_ms ms not in ($lat_lo, $lat_hi) ms"
grep -q "compensated $lat_ms ms (mode identified" "$out/teleopd1.out" ||
  fail "run 1: the identified latency is not the compensated one: $(grep 'servo latency' "$out/teleopd1.out")"
echo "hil_teleopd: run 1 servo latency identified $lat_ms ms (bound $lat_lo..$lat_hi ms)"

# ---- run 2: engaged by teleopctl; the drivesim of vcan1 dies while following ----
"$teleopd" -c "$config" --duration 60 > "$out/teleopd2.out" 2> "$out/teleopd2.log" &
tp=$!
pids+=($tp)
wait_log "$out/teleopd2.log" "enabling -> ready" 60 || fail "run 2 never reached ready"
# The clutch is the operator's: in hold mode a socket engage without the button held does not make
# the slave follow (refused, docs/safety.md); the mock's button engages at its first press.
ctl engage > "$out/engage2.txt" 2>&1
sleep 0.5
grep -q "ready -> following" "$out/teleopd2.log" &&
  fail "run 2: teleopctl engage made the slave follow in hold mode without the button: $(cat "$out/engage2.txt")"
wait_log "$out/teleopd2.log" "ready -> following" 30 || fail "run 2 never reached following (button)"
sleep 1
# The time is read immediately before the kill, in the same process (CLOCK_MONOTONIC, the clock
# of teleopd's log timestamps).
t_kill=$(python3 -c 'import os, signal, sys, time
t = time.monotonic(); os.kill(int(sys.argv[1]), signal.SIGKILL); print(f"{t:.6f}")' "${dpid[vcan1]}") ||
  fail "run 2: could not kill drivesim"
wait_log "$out/teleopd2.log" "following -> fault" 10
TELEOPD_SOCKET=$socket "$teleopctl" status > "$out/status2.txt" 2>&1
kill -TERM "$tp"
wait "$tp"
live_hb_fault "$out/teleopd2.log" "$t_kill"
line=$(grep "following -> fault" "$out/teleopd2.log" | head -1)
[[ -n "$line" ]] || fail "run 2: no fault after drivesim was killed"
grep -q "following -> fault: heartbeat lost" <<< "$line" || fail "run 2: fault reason is not heartbeat lost: $line"
grep -qi "heartbeat" "$out/status2.txt" || fail "run 2: teleopctl status does not show the heartbeat fault: $(cat "$out/status2.txt")"
echo "hil_teleopd: status after the kill:"; sed 's/^/  /' "$out/status2.txt" | head -12
grep "since its last heartbeat" "$out/teleopd2.log" | head -3
hb_node=$(sed -n 's/.*\] drive \([0-9]*\): heartbeat timeout.*/\1/p' "$out/teleopd2.log" | head -1)
[[ $hb_node =~ ^[456]$ ]] ||
  fail "run 2: the first heartbeat timeout is of node '${hb_node}', not of a killed drive (vcan1: 4-6)"
t_fault=$(sed -n 's/.*\[t=\([0-9.]*\) s\].*/\1/p' <<< "$line")
# Bound: can.heartbeat_timeout_ms + 1 cycle after the kill (the last heartbeat came before it),
# plus 50 ms for the guest's own scheduling: the loop that judges the timeout is itself late by
# up to tens of ms in a loaded guest (docs/testing.md: FIFO 75 p99.9 14-20 ms; seen: the fault
# 507.6 ms after the kill, bound 504 ms, during a host build). A missed fault, or one a whole
# heartbeat period late, still fails.
awk -v a="$t_kill" -v b="$t_fault" -v h="$hb_timeout_ms" -v r="$rate_hz" 'BEGIN {
  d = (b - a) * 1000; bound = h + 1000 / r + 50
  printf "hil_teleopd: fault %.1f ms after the kill (bound %.0f ms + 1 cycle + 50 ms = %.1f ms)\n", d, h, bound
  exit !(d > 0 && d <= bound) }' || fail "run 2: fault too late (or before the kill): $line"
echo "hil_teleopd: PASS"
