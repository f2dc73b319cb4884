#!/bin/bash
# Runs inside user-mode Linux under a real systemd (tests/systemd/uml-systemd-run):
#   1. teleopd.service (Type=notify) becomes active only after READY=1 and shows its STATUS=;
#   2. a frozen process (SIGSTOP) stops the watchdog petting and systemd restarts it;
#   3. `systemctl stop` leaves the drives disabled (the daemon logs "6 drives disabled").
# teleopd runs tests/systemd/teleopd-uml.yaml (200 Hz: UML syscalls cost ~42 us each).
set -u
fail() {
  echo "systemd_hil_test: FAIL: $*"
  systemctl status --no-pager -l teleopd 2>&1 | head -30
  journalctl -u teleopd --no-pager -n 60 -o short-monotonic 2>&1
  exit 1
}
prop() { systemctl show -p "$1" --value teleopd; }

# uml-systemd-init boots systemd with --log-target=console: its own unit messages ("Watchdog
# timeout", "Scheduled restart job") would not reach the journal that step 2 checks.
systemd-analyze log-target journal-or-kmsg 2>/dev/null ||
  systemd-analyze set-log-target journal-or-kmsg || fail "cannot set systemd's log target"

# 1. start: activating until READY, then active with a status text.
systemctl start --no-block teleopd || fail "systemctl start failed"
seen_activating=0 state=""
deadline=$(( $(date +%s) + 60 ))
while (( $(date +%s) < deadline )); do
  state=$(systemctl is-active teleopd)
  [[ $state == activating ]] && seen_activating=1
  [[ $state == active || $state == failed ]] && break
  sleep 0.05
done
[[ $state == active ]] || fail "teleopd not active after 60 s (state '$state')"
start_us=$(prop ExecMainStartTimestampMonotonic)
active_us=$(prop ActiveEnterTimestampMonotonic)
status_text=$(prop StatusText)
echo "start: activating seen=$seen_activating, active $(( (active_us - start_us) / 1000 )) ms after exec, STATUS='$status_text'"
[[ $status_text =~ ^(ready|following) ]] || fail "StatusText '$status_text' does not show the state (READY=1 carries STATUS=ready...)"
(( active_us > start_us )) || fail "active before the main process started?"
journalctl -u teleopd --no-pager | grep -q 'drives enabled' ||
  fail "active, but the journal has no 'drives enabled' before READY"
systemctl status --no-pager teleopd | grep -q "Status: \"$status_text" ||
  fail "systemctl status does not show Status: \"$status_text\""
wd=$(prop WatchdogUSec)
echo "watchdog: WatchdogUSec=$wd"

# 2. freeze the process: the watchdog must fire and Restart=on-failure bring it back.
pid=$(prop MainPID)
restarts0=$(prop NRestarts)
kill -STOP "$pid" || fail "cannot SIGSTOP $pid"
t0=$(date +%s)
new_pid=$pid seen_watchdog_result=0
deadline=$(( t0 + 60 ))
while (( $(date +%s) < deadline )); do
  new_pid=$(prop MainPID)
  [[ $(prop Result) == watchdog ]] && seen_watchdog_result=1
  if [[ $new_pid != "$pid" && $new_pid != 0 && $(systemctl is-active teleopd) == active ]]; then
    break
  fi
  sleep 0.1
done
restarts1=$(prop NRestarts)
echo "watchdog: pid $pid frozen; new pid $new_pid after $(( $(date +%s) - t0 )) s, NRestarts $restarts0 -> $restarts1, Result=watchdog seen: $seen_watchdog_result"
[[ $new_pid != "$pid" && $new_pid != 0 ]] || fail "frozen teleopd (pid $pid) was not restarted within 60 s"
(( restarts1 > restarts0 )) || fail "NRestarts did not increase"
journalctl -u teleopd --no-pager | grep -i -m1 'watchdog timeout' ||
  fail "no 'Watchdog timeout' in the journal: restarted for another reason?"

# 3. stop: drives disabled, clean exit.
echo "before stop: StatusText='$(prop StatusText)'"
since=$(date '+%Y-%m-%d %H:%M:%S')
sleep 1
systemctl stop teleopd || fail "systemctl stop failed"
result=$(prop Result)
echo "stop: Result=$result, ExecMainStatus=$(prop ExecMainStatus)"
[[ $result == success ]] || fail "stop result '$result' (expected success: exit 0 on SIGTERM)"
# teleopd-uml.yaml (installed as /etc/teleopd/teleopd.yaml) has 6 drives: all of them disabled.
stop_log=$(journalctl -u teleopd --no-pager --since "$since")
grep -m1 'drives disabled' <<< "$stop_log"
grep -m1 'summary:' <<< "$stop_log"
grep -qw '6 drives disabled' <<< "$stop_log" ||
  fail "no '6 drives disabled' logged by the stopping teleopd"
echo "systemd_hil_test: OK"
