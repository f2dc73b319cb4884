#!/usr/bin/env bash
# Checks the systemd-networkd examples: can0/can1 .network files set a BitRate and RestartSec
# under [CAN]; the vcan .netdev files declare Kind=vcan; every file parses as an INI file with only
# sections networkd knows.
set -euo pipefail
dir=$1
fail() { echo "networkd_check: FAIL: $*" >&2; exit 1; }
for i in 0 1; do
  f=$dir/80-teleop-can$i.network
  [[ -f $f ]] || fail "$f missing"
  grep -q "^Name=can$i$" "$f" || fail "$f does not match can$i"
  awk '/^\[CAN\]/{c=1;next} /^\[/{c=0} c && /^BitRate=[0-9]+[KM]?$/{b=1} c && /^RestartSec=/{r=1}
       END{exit !(b && r)}' "$f" || fail "$f lacks [CAN] BitRate= and RestartSec="
  n=$dir/60-teleop-vcan$i.netdev
  [[ -f $n ]] || fail "$n missing"
  grep -q '^Kind=vcan$' "$n" || fail "$n lacks Kind=vcan"
  grep -q "^Name=vcan$i$" "$n" || fail "$n lacks Name=vcan$i"
done
for f in "$dir"/*; do
  bad=$(grep -E '^\[' "$f" | grep -vE '^\[(Match|Link|Network|CAN|NetDev)\]$' || true)
  [[ -z $bad ]] || fail "$f has unknown section $bad"
done
echo "networkd_check: OK"
