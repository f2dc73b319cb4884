# shellcheck shell=bash
# Functions for init scripts running as PID 1 inside user-mode Linux (sourced by tests/hil/uml-init
# and by variants such as a systemd-in-UML init). The host's file system is the read-only root
# (hostfs); the host result directory $TELEOP_UML_OUT and the directories in $TELEOP_UML_RW are
# mounted read-write over their own paths.
#
# Every function returns non-zero on failure after recording why with uml_harness_error.

export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin

# uml_harness_error MESSAGE: records a harness failure for the host (file harness-error) and the
# console.
uml_harness_error() {
  echo "uml-init: $*" >&2
  if [[ -n "${TELEOP_UML_OUT:-}" && -w "$TELEOP_UML_OUT" ]]; then
    echo "$*" >> "$TELEOP_UML_OUT/harness-error"
  fi
}

# uml_mount_basics: /proc, /sys, /dev (+pts, shm), /tmp, /run (tmpfs), and the rw host directories.
uml_mount_basics() {
  mount -t proc proc /proc || { echo "uml-init: cannot mount /proc" >&2; return 1; }
  mount -t sysfs sysfs /sys || { echo "uml-init: cannot mount /sys" >&2; return 1; }
  mountpoint -q /dev || mount -t devtmpfs devtmpfs /dev || return 1
  mkdir -p /dev/pts /dev/shm 2>/dev/null
  mount -t devpts devpts /dev/pts 2>/dev/null
  mount -t tmpfs -o mode=1777 tmpfs /dev/shm || return 1
  mount -t tmpfs -o mode=0755 tmpfs /run || return 1
  # /tmp: the host's /tmp stays visible (a build or source tree may live there) with a private
  # writable layer on top (overlay, upper on tmpfs); a plain tmpfs if overlay cannot be used.
  mkdir -p /run/.tmp-upper /run/.tmp-work
  chmod 1777 /run/.tmp-upper
  if ! { uml_insmod fs/overlayfs/overlay.ko &&
         mount -t overlay overlay -o lowerdir=/tmp,upperdir=/run/.tmp-upper,workdir=/run/.tmp-work /tmp; }; then
    echo "uml-init: overlay on /tmp failed; using a plain tmpfs (host /tmp is hidden)" >&2
    mount -t tmpfs -o mode=1777 tmpfs /tmp || return 1
  fi
  if [[ -z "${TELEOP_UML_OUT:-}" ]]; then
    echo "uml-init: TELEOP_UML_OUT is not set on the kernel command line" >&2
    return 1
  fi
  # Host directories the guest may write: the working directory and any --rw ones (TELEOP_UML_RW,
  # comma-separated), then the result directory. Each is mounted read-write over its own path
  # (under /tmp the mount point is created in the overlay's upper layer if need be).
  local dir
  for dir in ${TELEOP_UML_RW//,/ } "$TELEOP_UML_OUT"; do
    mkdir -p "$dir" 2>/dev/null
    mount -t hostfs none "$dir" -o "$dir" || {
      echo "uml-init: cannot mount host directory $dir read-write (hostfs)" >&2
      return 1
    }
  done
  ip link set lo up || uml_harness_error "cannot bring up lo"
  hostname teleop-uml 2>/dev/null || true
}

# uml_modprobe NAME...: loads modules (with dependencies) from the UML kernel's module tree
# /usr/lib/uml/modules/$(uname -r), through a modprobe root on /tmp.
uml_modprobe() {
  local release modroot
  release=$(uname -r)
  if [[ ! -d /usr/lib/uml/modules/$release ]]; then
    uml_harness_error "no modules for kernel $release in /usr/lib/uml/modules (package user-mode-linux mismatch?)"
    return 1
  fi
  modroot=/tmp/.uml-modroot
  if [[ ! -e $modroot/lib/modules ]]; then
    mkdir -p "$modroot/lib" && ln -s /usr/lib/uml/modules "$modroot/lib/modules" || return 1
  fi
  local m
  for m in "$@"; do
    modprobe -d "$modroot" "$m" || { uml_harness_error "modprobe $m failed"; return 1; }
  done
}

# uml_add_vcan NAME: creates a CAN FD capable (mtu 72) vcan interface and brings it up.
uml_add_vcan() {
  ip link add dev "$1" type vcan || { uml_harness_error "ip link add dev $1 type vcan failed"; return 1; }
  ip link set dev "$1" mtu 72 || { uml_harness_error "cannot set mtu 72 on $1"; return 1; }
  ip link set up "$1" || { uml_harness_error "ip link set up $1 failed"; return 1; }
}

# uml_insmod PATH...: loads modules given relative to the UML kernel's module tree (fast: no
# dependency resolution, so list them in dependency order).
uml_insmod() {
  local base m
  base=/usr/lib/uml/modules/$(uname -r)/kernel
  for m in "$@"; do
    insmod "$base/$m" || { uml_harness_error "insmod $base/$m failed"; return 1; }
  done
}

# uml_setup_can: the CAN stack, vcan0 and vcan1, plus vxcan and overlay for other tests.
uml_setup_can() {
  uml_insmod net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko \
    drivers/net/can/vcan.ko drivers/net/can/vxcan.ko || return 1
  [[ -d /sys/module/overlay ]] || uml_insmod fs/overlayfs/overlay.ko || return 1
  uml_add_vcan vcan0 && uml_add_vcan vcan1
}

# uml_run_command: runs $TELEOP_UML_OUT/command.sh (written by the host), its output to
# $TELEOP_UML_OUT/output, then its exit status to $TELEOP_UML_OUT/status (written last, atomically).
uml_run_command() {
  local status
  if [[ ! -r "$TELEOP_UML_OUT/command.sh" ]]; then
    uml_harness_error "no command file $TELEOP_UML_OUT/command.sh"
    return 1
  fi
  bash "$TELEOP_UML_OUT/command.sh" > "$TELEOP_UML_OUT/output" 2>&1 < /dev/null
  status=$?
  echo "$status" > "$TELEOP_UML_OUT/status.tmp" && mv "$TELEOP_UML_OUT/status.tmp" "$TELEOP_UML_OUT/status"
}

# uml_power_off: flushes the result directory and powers the UML machine off (never returns).
uml_power_off() {
  sync
  umount "$TELEOP_UML_OUT" 2>/dev/null
  echo o > /proc/sysrq-trigger
  sleep 5
  poweroff -f
}
