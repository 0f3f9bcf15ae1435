#!/bin/busybox sh
# guest-init.sh: /init of the CAN test VM (busybox ash, runs as PID 1).
#
# Reads /vm.conf (written by run-in-vm.sh), loads the kernel modules in the
# given order, creates vcan0..vcan5 (one bus per leg), optionally mounts the host's 9p share, runs
# /payload.sh, prints its output and every protocol line with a "VM-" prefix
# on the serial console, and powers off. It never returns: PID 1
# exiting would panic the kernel.
/bin/busybox mkdir -p /proc /sys /dev /tmp /sbin /usr/bin /usr/sbin
/bin/busybox --install -s
export PATH=/bin:/sbin:/usr/bin:/usr/sbin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev 2>/dev/null
mount -t tmpfs tmp /tmp
# shellcheck source=/dev/null
. /vm.conf

finish() { # $1 = verdict text
    sync
    [ -n "$VM_GUEST_OUT" ] && umount "$VM_GUEST_OUT" "/host$VM_GUEST_OUT" 2>/dev/null
    echo "VM-VERDICT: $1"
    poweroff -f
    sleep 10 # poweroff -f does not return; never let PID 1 exit
}
setup_failed() {
    echo "VM-SETUP-FAILED: $*"
    finish "setup-failed"
}
uptime_s() { cut -d' ' -f1 /proc/uptime; }
trace() { [ "$VM_TRACE" = 1 ] && echo "VM-TRACE $* uptime=$(uptime_s)"; }

echo "VM-BOOTED uptime=$(uptime_s)"
for m in $VM_MODULES; do
    out=$(insmod "/lib/modules/$m.ko" 2>&1) || setup_failed "insmod $m: $out"
    trace "insmod $m"
done
if [ "$VM_VCAN" = 1 ]; then
    for i in 0 1 2 3 4 5; do
        out=$(ip link add dev "vcan$i" type vcan 2>&1) || setup_failed "ip link add dev vcan$i type vcan: $out"
        out=$(ip link set up "vcan$i" 2>&1) || setup_failed "ip link set up vcan$i: $out"
    done
    trace "vcan0..vcan5 up"
fi
ip link set up lo 2>/dev/null
if [ "$VM_HOST_ROOT" = 1 ]; then
    # The host's files, read-only, with what a program in a chroot needs
    # over them; the share the payload writes in at its host path.
    mkdir -p /host
    out=$(mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144,cache=loose,ro hostroot /host 2>&1) ||
        setup_failed "mount the host's / (9p, read-only) at /host: $out"
    mount -t proc proc /host/proc && mount -t sysfs sys /host/sys &&
        mount -t devtmpfs dev /host/dev && mount -t tmpfs tmp /host/tmp ||
        setup_failed "mount proc, sys, dev and tmp in /host"
    mkdir -p "/host$VM_GUEST_OUT" 2>/dev/null
    out=$(mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144,cache=none vmout "/host$VM_GUEST_OUT" 2>&1) ||
        setup_failed "mount 9p share at /host$VM_GUEST_OUT: $out"
    # On the share, so that host-set times compare with host-set times;
    # named for this run, as other VMs may share the same folder.
    STAMP=".vm-payload-start-$(cat /proc/sys/kernel/random/uuid)"
    touch "/host$VM_GUEST_OUT/$STAMP"
    trace "mount the host's root"
elif [ -n "$VM_GUEST_OUT" ]; then
    mkdir -p "$VM_GUEST_OUT"
    out=$(mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144,cache=none vmout "$VM_GUEST_OUT" 2>&1) ||
        setup_failed "mount 9p share at $VM_GUEST_OUT: $out"
    trace "mount 9p"
fi

echo "VM-PAYLOAD-START uptime=$(uptime_s)"
# Stream the payload's stdout and stderr to the console as they come, each
# line with a prefix, so kernel messages never mix into them and a payload
# that hangs or crashes the kernel still leaves its output behind.
# (A shell loop, not sed: busybox sed holds a line back until the next one.)
prefix() { # $1 = prefix; copies stdin to stdout line by line
    while IFS= read -r line; do printf '%s%s\n' "$1" "$line"; done
    if [ -n "$line" ]; then # last line without a newline
        printf '%s%s\n' "$1" "$line"
        [ "$1" = "VM-STDOUT| " ] && echo "VM-STDOUT-NO-EOL"
    fi
}
mkfifo /tmp/stdout.fifo /tmp/stderr.fifo
prefix "VM-STDOUT| " </tmp/stdout.fifo &
out_pid=$!
prefix "VM-STDERR| " </tmp/stderr.fifo &
err_pid=$!
cd /
sh /payload.sh </dev/null >/tmp/stdout.fifo 2>/tmp/stderr.fifo
rc=$?
wait $out_pid $err_pid
echo "VM-PAYLOAD-END uptime=$(uptime_s)"
if [ "$VM_HOST_ROOT" = 1 ]; then
    sync
    (cd "/host$VM_GUEST_OUT" && find . \( -name target -o -name .git -o -name .venv \) -prune -o -type f -newer "$STAMP" ! -name '.vm-payload-start-*' -print | sort | while read -r f; do
        echo "VM-FILE| $(sha256sum "$f" | cut -d' ' -f1) $(stat -c %s "$f") $f"
    done; rm -f "$STAMP")
elif [ -n "$VM_GUEST_OUT" ]; then
    sync
    (cd "$VM_GUEST_OUT" && find . -type f | sort | while read -r f; do
        echo "VM-FILE| $(sha256sum "$f" | cut -d' ' -f1) $(stat -c %s "$f") $f"
    done)
fi
finish "exit=$rc"
