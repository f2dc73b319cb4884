#!/usr/bin/env bash
# Builds the .deb with CPack in the build tree and checks that it holds the binaries, the unit,
# the sysusers.d snippet, the networkd examples and the default configuration.
set -euo pipefail
build=$1
fail() { echo "package_check: FAIL: $*" >&2; exit 1; }
command -v dpkg-deb >/dev/null || fail "dpkg-deb not found"
cd "$build"
rm -f teleopd_*.deb
out=$(cpack -G DEB 2>&1) || fail "cpack -G DEB failed: $out"
deb=$(ls teleopd_*.deb 2>/dev/null | head -1)
[[ -n $deb ]] || fail "no teleopd_*.deb produced: $out"
listing=$(dpkg-deb -c "$deb")
for f in sbin/teleopd bin/teleopctl lib/systemd/system/teleopd.service lib/sysusers.d/teleopd.conf \
         teleopd/teleopd.yaml networkd/80-teleop-can0.network networkd/60-teleop-vcan0.netdev; do
  grep -q "$f\$" <<<"$listing" || fail "$deb lacks */$f; contents:
$listing"
done
info=$(dpkg-deb -I "$deb")
grep -q 'Package: teleopd' <<<"$info" || fail "bad control data: $info"
echo "package_check: $deb OK ($(wc -l <<<"$listing") entries)"
