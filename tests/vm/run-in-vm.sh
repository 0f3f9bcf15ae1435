#!/usr/bin/env bash
# run-in-vm.sh BINARY [ARGS...]: run an x86_64 Linux binary (static, or
# dynamic with the libraries ldd lists) inside a tiny QEMU VM whose kernel
# has CAN, with vcan0..vcan5 up (one bus per leg).
#
# The payload's stdout comes back on this script's stdout; every harness
# message goes to stderr. Needs tests/vm/prepare.sh to have run.
#
# Env:
#   VM_CACHE       cache dir of prepare.sh (default <repo>/target/vm-cache)
#   VM_TIMEOUT     hard limit in seconds for the whole VM run (default 120)
#   VM_OUT_HOST    host dir shared (9p, virtio) into the guest; files the
#                  payload writes under VM_OUT_GUEST appear there
#   VM_OUT_GUEST   guest mount point of that share (default /out)
#   VM_SCRIPT      host sh script run in the guest instead of the binary
#                  (as `sh script ARGS...`; the binary is on PATH by its name)
#   VM_MEM         guest memory (default 256M)
#   VM_LOG         where to keep the console log (default in the run dir)
#   VM_SHOW_CONSOLE=1  copy the whole console log to stderr at the end
#   VM_TRACE=1     guest prints the uptime after each setup step
#   VM_NO_CAN=1    load no CAN modules, create no vcan interface
#   VM_SKIP_MODULES="a b"  leave modules out (fault injection for tests)
#   VM_KERNEL_ARGS extra kernel command line
#   VM_ACCEL       tcg (default) or kvm
#   VM_HOST_ROOT=1 also share this host's / read-only (9p tag hostroot, at
#                  /host in the guest) for a payload that chroots into it
#                  (tests/vm/chroot.sh, ./dev vm); VM_OUT_HOST is then
#                  mounted at VM_OUT_GUEST inside it, and the manifest lists
#                  only the files the payload wrote (newer than its start,
#                  outside any target/, .git/ and .venv/)
#
# Exit codes (distinct, see README.md):
#   0 payload exited 0         1 payload exited non-zero
#   2 usage / host-side error  3 guest setup failed (module, vcan, 9p)
#   4 no verdict line (kernel panic, crash, qemu died)
#   5 timeout (qemu killed)    6 returned files differ from the guest's
set -uo pipefail

E_OK=0 E_PAYLOAD=1 E_HOST=2 E_SETUP=3 E_NOVERDICT=4 E_TIMEOUT=5 E_FILES=6
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
# shellcheck source=lib.sh
. "$HERE/lib.sh"
CACHE=${VM_CACHE:-$REPO/target/vm-cache}
TIMEOUT=${VM_TIMEOUT:-120}
T0=$(date +%s.%N)

msg() { echo "run-in-vm: $*" >&2; }
fail() { # $1 = exit code, rest = message
    local code=$1; shift
    msg "FAIL: $*"
    exit "$code"
}
shq() { local a=$1; printf "'%s'" "${a//\'/\'\\\'\'}"; }

[ $# -ge 1 ] || fail $E_HOST "usage: run-in-vm.sh BINARY [ARGS...]"
BIN=$1
shift
if [ ! -f "$BIN" ] || [ ! -x "$BIN" ]; then
    fail $E_HOST "payload $BIN is not an executable file"
fi
# A dynamically linked payload takes its loader and libraries along (ldd's
# list, at the same paths): the guest has no libc of its own.
LIBS=()
if ! elf_is_static "$BIN"; then
    command -v ldd >/dev/null || fail $E_HOST "$BIN is dynamically linked and ldd is missing to list its libraries"
    ldd_out=$(ldd "$BIN" 2>&1) || fail $E_HOST "ldd $BIN failed: $ldd_out"
    while read -r lib; do
        [ -f "$lib" ] || fail $E_HOST "$BIN needs $lib, which is not a file (ldd: $ldd_out)"
        LIBS+=("$lib")
    done < <(printf '%s\n' "$ldd_out" | grep -oE '(^|[[:space:]])/[^[:space:]]+' | tr -d '[:blank:]' | LC_ALL=C sort -u)
    [ ${#LIBS[@]} -gt 0 ] || fail $E_HOST "$BIN is dynamically linked but ldd lists no library: $ldd_out"
fi
[ -f "$CACHE/vm.env" ] || fail $E_HOST "no VM prepared in $CACHE: run tests/vm/prepare.sh first"
# shellcheck source=/dev/null
. "$CACHE/vm.env"
[ -f "$VM_KERNEL" ] || fail $E_HOST "kernel $VM_KERNEL missing: run tests/vm/prepare.sh"
command -v qemu-system-x86_64 >/dev/null || fail $E_HOST "qemu-system-x86_64 not installed: run tests/vm/prepare.sh"
case "$TIMEOUT" in '' | *[!0-9]*) fail $E_HOST "VM_TIMEOUT must be whole seconds, got '$TIMEOUT'" ;; esac
if [ -n "${VM_SCRIPT:-}" ]; then
    [ -f "$VM_SCRIPT" ] || fail $E_HOST "VM_SCRIPT $VM_SCRIPT is not a file"
fi

mkdir -p "$CACHE/runs"
# Keep the 20 newest run dirs (console logs) for diagnosis.
# shellcheck disable=SC2012 # our own run.XXXXXX names
ls -1dt "$CACHE"/runs/run.* 2>/dev/null | tail -n +20 | while read -r old; do rm -rf "$old"; done
RUN=$(mktemp -d "$CACHE/runs/run.XXXXXX")
SERIAL=$RUN/serial.raw
LOG=${VM_LOG:-$RUN/console.log}
ROOT=$RUN/root
trap 'rm -rf "$ROOT" "$RUN/initramfs.cpio" "$SERIAL"' EXIT

# ---- initramfs ---------------------------------------------------------------
mkdir -p "$ROOT/bin" "$ROOT/lib/modules" "$ROOT/usr/local/bin"
cp "$VM_BUSYBOX" "$ROOT/bin/busybox"
cp "$HERE/guest-init.sh" "$ROOT/init"
chmod 755 "$ROOT/init"
cp "$BIN" "$ROOT/bin/payload"
for lib in "${LIBS[@]}"; do
    mkdir -p "$ROOT$(dirname "$lib")"
    cp -L "$lib" "$ROOT$lib" || fail $E_HOST "copying $lib into the initramfs failed"
done
[ ${#LIBS[@]} -eq 0 ] || msg "payload is dynamically linked: ${#LIBS[@]} file(s) from ldd copied (${LIBS[*]})"
chmod 755 "$ROOT/bin/payload"
ln -s /bin/payload "$ROOT/usr/local/bin/$(basename "$BIN")"

mods=""
[ "${VM_NO_CAN:-0}" = 1 ] || mods="$VM_MODS_CAN"
GUEST_OUT=""
if [ -n "${VM_OUT_HOST:-}" ]; then
    mkdir -p "$VM_OUT_HOST" || fail $E_HOST "cannot create VM_OUT_HOST $VM_OUT_HOST"
    VM_OUT_HOST=$(cd "$VM_OUT_HOST" && pwd)
    GUEST_OUT=${VM_OUT_GUEST:-/out}
    mods="$VM_MODS_9P $mods"
fi
HOST_ROOT=0
if [ "${VM_HOST_ROOT:-0}" = 1 ]; then
    [ -n "$GUEST_OUT" ] || fail $E_HOST "VM_HOST_ROOT=1 needs VM_OUT_HOST (the folder the payload writes in)"
    HOST_ROOT=1
fi
load=""
for m in $mods; do
    case " ${VM_SKIP_MODULES:-} " in *" $m "*) continue ;; esac
    cp "$VM_KDIR/modules/$m.ko" "$ROOT/lib/modules/" || fail $E_HOST "module $m missing from $VM_KDIR"
    load="$load $m"
done
vcan=1
[ "${VM_NO_CAN:-0}" = 1 ] && vcan=0
{
    echo "VM_MODULES='${load# }'"
    echo "VM_VCAN=$vcan"
    echo "VM_TRACE=${VM_TRACE:-0}"
    echo "VM_GUEST_OUT=$(shq "$GUEST_OUT")"
    echo "VM_HOST_ROOT=$HOST_ROOT"
} >"$ROOT/vm.conf"

{
    # The binary is on the payload's PATH by its own name (not on /init's:
    # a payload called `ip` must not replace busybox's for the setup).
    echo "export PATH=/usr/local/bin:/bin:/sbin:/usr/bin:/usr/sbin"
    if [ -n "${VM_SCRIPT:-}" ]; then
        cp "$VM_SCRIPT" "$ROOT/user-script.sh"
        printf 'exec sh /user-script.sh'
    else
        # Through the symlink, so argv[0] is the binary's own name.
        printf 'exec %s' "$(shq "/usr/local/bin/$(basename "$BIN")")"
    fi
    for a in "$@"; do printf ' %s' "$(shq "$a")"; done
    echo
} >"$ROOT/payload.sh"

(cd "$ROOT" && find . | LC_ALL=C sort | cpio -o -H newc -R 0:0 --quiet) >"$RUN/initramfs.cpio" ||
    fail $E_HOST "building the initramfs failed"

# ---- qemu ----------------------------------------------------------------------
# TCG by default: a /dev/kvm that opens is no proof KVM works (on this
# project's CI machines it aborts qemu on the first vCPU MSR write).
case "${VM_ACCEL:-tcg}" in
    tcg) accel=(-accel tcg) ;;
    kvm) accel=(-accel kvm) ;;
    *) fail $E_HOST "VM_ACCEL must be tcg or kvm, got '${VM_ACCEL}'" ;;
esac
qemu=(qemu-system-x86_64 -M pc "${accel[@]}" -cpu max -smp 1 -m "${VM_MEM:-256M}"
    -nodefaults -no-user-config -display none -no-reboot
    -serial "file:$SERIAL"
    -kernel "$VM_KERNEL" -initrd "$RUN/initramfs.cpio"
    -append "console=ttyS0 panic=-1 loglevel=3 rdinit=/init ${VM_KERNEL_ARGS:-}")
[ -n "$VM_BIOS" ] && qemu+=(-bios "$VM_BIOS")
if [ -n "$GUEST_OUT" ]; then
    qemu+=(-fsdev "local,id=vmout,path=$VM_OUT_HOST,security_model=none"
        -device "virtio-9p-pci,fsdev=vmout,mount_tag=vmout")
fi
if [ "$HOST_ROOT" = 1 ]; then
    qemu+=(-fsdev "local,id=hostroot,path=/,security_model=none,readonly=on"
        -device "virtio-9p-pci,fsdev=hostroot,mount_tag=hostroot")
fi
printf '%q ' "${qemu[@]}" >"$RUN/qemu.cmd"

T_QEMU=$(date +%s.%N)
timeout --kill-after=5 "$TIMEOUT" "${qemu[@]}" </dev/null >"$RUN/qemu.out" 2>&1
qrc=$?
WALL=$(elapsed "$T0")
VM_WALL=$(elapsed "$T_QEMU")

# ---- verdict -------------------------------------------------------------------
CON=$LOG
tr -d '\r' <"$SERIAL" >"$CON" 2>/dev/null || : >"$CON"
tail_console() {
    msg "last console lines ($LOG):"
    tail -n "${1:-25}" "$CON" | sed 's/^/  | /' >&2
}
[ "${VM_SHOW_CONSOLE:-0}" = 1 ] && sed 's/^/  | /' "$CON" >&2

# The payload's stdout, as it came (also on failure: it helps the diagnosis).
if grep -q '^VM-STDOUT-NO-EOL$' "$CON"; then
    sed -n 's/^VM-STDOUT| //p' "$CON" | head -c -1
else
    sed -n 's/^VM-STDOUT| //p' "$CON"
fi

# The payload's stderr, after the run, to ours.
sed -n 's/^VM-STDERR| /payload stderr: /p' "$CON" >&2

up() { local t; t=$(sed -n "s/^$1 uptime=//p" "$CON" | head -n1); echo "${t:-(none)}"; }
timing="boot mode $VM_BOOT_MODE; guest uptime at payload start $(up VM-PAYLOAD-START) s, at end $(up VM-PAYLOAD-END) s; qemu wall $VM_WALL s, total $WALL s"

if [ $qrc -eq 124 ] || [ $qrc -eq 137 ]; then
    tail_console
    fail $E_TIMEOUT "TIMEOUT: the VM did not finish within VM_TIMEOUT=$TIMEOUT s; qemu was killed ($timing)"
fi
verdict=$(sed -n 's/^VM-VERDICT: //p' "$CON" | tail -n1)
if [ -z "$verdict" ]; then
    tail_console 40
    panic=$(grep -m1 'Kernel panic' "$CON" || true)
    [ -n "$panic" ] && fail $E_NOVERDICT "NO VERDICT: the guest kernel panicked: $panic"
    [ -s "$RUN/qemu.out" ] && sed 's/^/  qemu: /' "$RUN/qemu.out" >&2
    fail $E_NOVERDICT "NO VERDICT: the VM ended (qemu exit $qrc) without a VM-VERDICT line (crash, or the guest never reached /init)"
fi
if [ "$verdict" = setup-failed ]; then
    tail_console
    fail $E_SETUP "SETUP FAILED in the guest: $(sed -n 's/^VM-SETUP-FAILED: //p' "$CON" | head -n1)"
fi
code=${verdict#exit=}
case "$code" in '' | *[!0-9]*) fail $E_NOVERDICT "NO VERDICT: malformed verdict line '$verdict'" ;; esac

# Files written to the share: compare with the guest's own sha256 manifest.
if [ -n "$GUEST_OUT" ]; then
    nfiles=0
    while read -r sum size path; do
        [ -n "$path" ] || continue
        host=$VM_OUT_HOST/${path#./}
        [ -f "$host" ] || fail $E_FILES "FILES: guest wrote $path but it is missing in $VM_OUT_HOST"
        got=$(sha256sum "$host" | cut -d' ' -f1)
        [ "$got" = "$sum" ] || fail $E_FILES "FILES: $path differs between guest ($sum, $size B) and host ($got)"
        nfiles=$((nfiles + 1))
    done < <(sed -n 's/^VM-FILE| //p' "$CON")
    msg "returned $nfiles file(s) in $VM_OUT_HOST (sha256 checked)"
fi

if [ "$code" != 0 ]; then
    tail_console
    fail $E_PAYLOAD "PAYLOAD exited with code $code ($timing)"
fi
msg "OK: payload exited 0 ($timing); console log $LOG"
exit $E_OK
