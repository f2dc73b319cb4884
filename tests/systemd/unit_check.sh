#!/usr/bin/env bash
# Checks systemd/teleopd.service as configured in the build tree:
#   1. `systemd-analyze verify` is clean (ExecStart pointed at the build tree's teleopd, which
#      must exist at verify time);
#   2. `systemd-analyze security --offline=true` exposure <= 2.0;
#   3. the properties the deployment relies on are present.
# Usage: unit_check.sh <configured unit> <teleopd binary> <installed sbindir>
set -euo pipefail
unit=$1 teleopd=$2 sbindir=$3
fail() { echo "unit_check: FAIL: $*" >&2; exit 1; }
command -v systemd-analyze >/dev/null || fail "systemd-analyze not found (Debian package systemd)"
[[ -x $teleopd ]] || fail "teleopd binary $teleopd missing: build target teleopd first"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed "s|$sbindir/teleopd|$teleopd|g" "$unit" > "$work/teleopd.service"

out=$(systemd-analyze verify "$work/teleopd.service" 2>&1) || fail "verify failed: $out"
[[ -z $out ]] || fail "verify reported: $out"
echo "verify: clean"

sec=$(systemd-analyze security --offline=true "$work/teleopd.service" 2>&1) || true
score=$(sed -n 's/.*Overall exposure level for teleopd.service: \([0-9.]*\).*/\1/p' <<<"$sec")
[[ -n $score ]] || fail "no exposure score in: $sec"
echo "security: exposure $score (limit 2.0)"
awk -v s="$score" 'BEGIN { exit !(s <= 2.0) }' || fail "exposure $score > 2.0"

need=(
  "Type=notify" "WatchdogSec=" "Restart=on-failure" "User=teleopd"
  "AmbientCapabilities=CAP_SYS_NICE CAP_IPC_LOCK" "CapabilityBoundingSet=CAP_SYS_NICE CAP_IPC_LOCK"
  "LimitRTPRIO=" "LimitMEMLOCK=" "RuntimeDirectory=teleopd" "ConfigurationDirectory=teleopd"
  "RestrictAddressFamilies=AF_UNIX AF_CAN" "NoNewPrivileges=yes" "ProtectSystem=strict"
)
for key in "${need[@]}"; do
  grep -q "^$key" "$work/teleopd.service" || fail "unit lacks '$key'"
done
# RestrictRealtime=yes would forbid SCHED_FIFO, PrivateUsers would void CAP_SYS_NICE.
! grep -qE '^(RestrictRealtime=yes|PrivateUsers=yes|PrivateNetwork=yes)' "$work/teleopd.service" \
  || fail "unit has a setting that breaks real time or CAN"
echo "unit_check: OK"
