#!/bin/sh
# host-can.sh: can the running kernel do virtual CAN? Picks the test route.
#
# Prints what it found, then a last line `route: native` (vcan works here)
# or `route: vm` (use tests/vm/run-in-vm.sh). Exit 0 for native, 1 for vm.
# POSIX sh, so it runs on the host and inside the busybox guest alike.
#
# Checks, most decisive first:
#  1. CAN interfaces present: /sys/class/net/*/type == 280 (ARPHRD_CAN).
#  2. Try it: `ip link add dev vcanprobe<pid> type vcan` (root). "Unknown
#     device type" means no vcan in this kernel (the module loads on demand
#     where it exists); the probe interface is deleted again at once.
#  3. Without root, traces only: /sys/module/can, /sys/module/vcan,
#     /proc/net/can (present only once can.ko is loaded, so their absence
#     alone is no "no"), the vcan module file, and the kernel config.
set -u

ifaces=""
for t in /sys/class/net/*/type; do
    [ -r "$t" ] || continue
    if [ "$(cat "$t")" = 280 ]; then
        d=${t%/type}
        ifaces="$ifaces ${d##*/}"
    fi
done
ifaces=${ifaces# }
echo "can-interfaces: ${ifaces:-none}"

trace() { [ -e "$1" ] && echo "yes" || echo "no"; }
echo "proc-net-can: $(trace /proc/net/can)"
echo "sys-module-can: $(trace /sys/module/can)"
echo "sys-module-vcan: $(trace /sys/module/vcan)"
kver=$(uname -r)
modfile=no
for f in /lib/modules/"$kver"/kernel/drivers/net/can/vcan.ko*; do
    [ -e "$f" ] && modfile=yes
done
[ -f /lib/modules/"$kver"/modules.builtin ] && grep -q '/vcan\.ko$' /lib/modules/"$kver"/modules.builtin && modfile=builtin
echo "vcan-module-file: $modfile"
config=unknown
for c in /proc/config.gz /boot/config-"$kver"; do
    [ -r "$c" ] || continue
    case "$c" in *.gz) line=$(zcat "$c" 2>/dev/null | grep -E '^(# )?CONFIG_CAN_VCAN[= ]') ;;
        *) line=$(grep -E '^(# )?CONFIG_CAN_VCAN[= ]' "$c") ;; esac
    case "$line" in CONFIG_CAN_VCAN=[ym]) config=yes ;; *) config="no (${line:-CONFIG_CAN_VCAN absent} in $c)" ;; esac
    break
done
echo "kernel-config-vcan: $config"

vcan=unknown
if command -v ip >/dev/null 2>&1; then
    probe=vcanprobe$$
    if err=$(ip link add dev "$probe" type vcan 2>&1); then
        ip link del dev "$probe" 2>/dev/null
        vcan=yes
    else
        case "$err" in
            *"Unknown device type"* | *"not supported"*) vcan=no ;;
            *) vcan="unknown ($err)" ;;
        esac
    fi
fi
echo "vcan-create: $vcan"

if [ -n "$ifaces" ] || [ "$vcan" = yes ]; then
    echo "route: native"
    exit 0
fi
case "$vcan" in
    unknown*)
        if [ "$(trace /sys/module/vcan)" = yes ] || [ "$modfile" != no ] || [ "$config" = yes ]; then
            echo "note: vcan seems present but could not be tried (not root?): create vcan0 as root first"
        fi
        ;;
esac
echo "route: vm"
exit 1
