#!/usr/bin/env bash
# shellcheck disable=SC2012 # ls only on our own cache and unpack paths
# prepare.sh: fetch and cache everything the CAN test VM needs (idempotent).
#
# Installs qemu-system-x86, busybox-static and cpio with apt-get, resolves the
# Debian kernel package behind `linux-image-amd64`, downloads and unpacks it,
# extracts the uncompressed vmlinux (PVH boot with qboot), collects the CAN and
# 9p kernel modules in dependency order, and smoke-boots the VM once per kernel
# to choose the boot mode (PVH vmlinux, else the compressed bzImage).
#
# Env: VM_CACHE (default <repo>/target/vm-cache), VM_OFFLINE=1 (use the cached
# kernel, never ask apt), VM_FORCE_BZIMAGE=1 (skip PVH), VM_QUIET=1.
# Writes $VM_CACHE/vm.env, which run-in-vm.sh reads. Exit 0 on success.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=lib.sh
. "$HERE/lib.sh"
REPO=$(cd "$HERE/../.." && pwd)
CACHE=${VM_CACHE:-$REPO/target/vm-cache}
QBOOT=/usr/share/qemu/qboot.rom
export DEBIAN_FRONTEND=noninteractive

T0=$(date +%s.%N)
STEP_T=$T0
say() { [ "${VM_QUIET:-0}" = 1 ] || echo "[prepare] $*" >&2; }
die() { echo "[prepare] ERROR: $*" >&2; exit 1; }
step_done() { say "$1 ($(elapsed "$STEP_T") s)"; STEP_T=$(date +%s.%N); }

mkdir -p "$CACHE"
# One prepare at a time per cache (cargo tests may start several).
exec 9>"$CACHE/.lock"
flock 9

# ---- 1. host tools ---------------------------------------------------------
APT_UPDATED=0
apt_update_once() {
    if [ "$APT_UPDATED" = 0 ]; then
        say "apt-get update"
        apt-get update -qq >>"$CACHE/apt.log" 2>&1 || { tail -n 20 "$CACHE/apt.log" >&2; die "apt-get update failed"; }
        APT_UPDATED=1
    fi
}
apt_install() { # output goes to $CACHE/apt.log; its tail is shown on failure
    if ! apt-get install -y -q --no-install-recommends "$@" >>"$CACHE/apt.log" 2>&1; then
        apt_update_once
        apt-get install -y -q --no-install-recommends "$@" >>"$CACHE/apt.log" 2>&1 ||
            { tail -n 20 "$CACHE/apt.log" >&2; die "apt-get install $* failed"; }
    fi
}
is_static_busybox() { [ -x /bin/busybox ] && elf_is_static /bin/busybox; }

need=()
command -v qemu-system-x86_64 >/dev/null && [ -f "$QBOOT" ] || need+=(qemu-system-x86)
is_static_busybox || need+=(busybox-static)
command -v cpio >/dev/null || need+=(cpio)
command -v xz >/dev/null || need+=(xz-utils)
command -v zstd >/dev/null || need+=(zstd)
if [ ${#need[@]} -gt 0 ]; then
    say "installing: ${need[*]}"
    apt_install "${need[@]}"
fi
is_static_busybox || die "/bin/busybox is not a static binary (install busybox-static)"
command -v qemu-system-x86_64 >/dev/null || die "qemu-system-x86_64 not found after install"
step_done "host tools ready"

# ---- 2. resolve the kernel package ------------------------------------------
resolve_kernel_pkg() {
    apt-cache depends linux-image-amd64 2>/dev/null |
        sed -n 's/^ *Depends: *\(linux-image-[0-9][^ ]*\).*/\1/p' | head -n1
}
KPKG=""
KVERSION=""
if [ "${VM_OFFLINE:-0}" != 1 ]; then
    KPKG=$(resolve_kernel_pkg)
    if [ -z "$KPKG" ]; then
        apt_update_once
        KPKG=$(resolve_kernel_pkg)
    fi
    if [ -n "$KPKG" ]; then
        KVERSION=$(apt-cache policy "$KPKG" | sed -n 's/^ *Candidate: *//p')
    fi
fi
if [ -z "$KPKG" ] || [ -z "$KVERSION" ] || [ "$KVERSION" = "(none)" ]; then
    # Offline or apt broken: fall back to the newest kernel already cached.
    last=$(ls -1d "$CACHE"/kernel/*/ 2>/dev/null | sort -V | tail -n1 || true)
    if [ -z "$last" ] || [ ! -f "$last/ready" ]; then die "cannot resolve linux-image-amd64's kernel and nothing is cached"; fi
    KDIR=${last%/}
    say "apt could not resolve the kernel; using cached $(basename "$KDIR")"
else
    case "$KPKG" in
        linux-image-6.1.*) ;;
        *) say "warning: $KPKG is not a 6.1 (bookworm) kernel; trying it anyway" ;;
    esac
    KDIR="$CACHE/kernel/${KPKG}_${KVERSION}"
fi
step_done "kernel package: $(basename "$KDIR")"

# ---- 3..6. download, unpack, vmlinux, modules (skipped when cached) --------
# The modules asked for; a cache made for another list is made again.
WANT_CAN="can can_raw can_dev vcan vxcan"
WANT_9P="virtio_pci 9pnet_virtio 9p"
WANT="CAN [$WANT_CAN] 9p [$WANT_9P]"
if [ -f "$KDIR/ready" ] && [ "$(cat "$KDIR/ready")" = "$WANT" ]; then
    say "cached: $KDIR"
else
    rm -rf "$KDIR"
    mkdir -p "$KDIR/modules" "$CACHE/debs"
    WORK=$(mktemp -d "$CACHE/unpack.XXXXXX")
    trap 'rm -rf "$WORK"' EXIT

    # 3. download
    deb=$(ls -1 "$CACHE/debs/${KPKG}_"*"${KVERSION//:/%3a}"*_amd64.deb 2>/dev/null | head -n1 || true)
    if [ -z "$deb" ]; then
        if ! (cd "$CACHE/debs" && apt-get download -q "$KPKG=$KVERSION" >>"$CACHE/apt.log" 2>&1); then
            tail -n 5 "$CACHE/apt.log" >&2
            [ "${VM_PREPARE_UPDATED:-0}" = 1 ] && die "apt-get download $KPKG=$KVERSION failed"
            # Stale package lists name a version the mirror no longer has:
            # update them and start over (once), resolving the kernel anew.
            say "download failed; apt-get update and start over"
            apt-get update -qq >>"$CACHE/apt.log" 2>&1 || die "apt-get update failed"
            rm -rf "$WORK" "$KDIR"
            flock -u 9
            VM_PREPARE_UPDATED=1 exec "$0" "$@"
        fi
        deb=$(ls -1t "$CACHE/debs/${KPKG}_"*_amd64.deb | head -n1)
    fi
    step_done "downloaded $(basename "$deb") ($(du -m "$deb" | cut -f1) MiB)"

    # 4. unpack
    dpkg-deb -x "$deb" "$WORK/root"
    vmlinuz=$(ls -1 "$WORK"/root/boot/vmlinuz-* | head -n1)
    moddir=$(ls -1d "$WORK"/root/lib/modules/*/ | head -n1)
    KVER=$(basename "$moddir")
    step_done "unpacked kernel $KVER"

    # 5. uncompressed vmlinux: try each compressed stream found in vmlinuz
    # (the logic of the kernel's scripts/extract-vmlinux, written anew).
    cp "$vmlinuz" "$KDIR/bzImage"
    try_stream() { # $1 = grep -P magic, $2 = decompress command
        local off
        while read -r off; do
            tail -c "+$((off + 1))" "$vmlinuz" | $2 >"$WORK/vmlinux" 2>/dev/null || true
            if [ "$(head -c 4 "$WORK/vmlinux" | od -An -c | tr -d ' ')" = '177ELF' ]; then
                echo "$off"
                return 0
            fi
        done < <(LC_ALL=C grep -obUaP "$1" "$vmlinuz" | cut -d: -f1)
        return 1
    }
    VMLINUX_FROM=""
    if off=$(try_stream '\xfd7zXZ\x00' 'xz -dc --single-stream'); then
        VMLINUX_FROM="xz@$off"
    elif off=$(try_stream '\x28\xb5\x2f\xfd' 'zstd -dc'); then
        VMLINUX_FROM="zstd@$off"
    elif off=$(try_stream '\x1f\x8b\x08' 'gzip -dc'); then
        VMLINUX_FROM="gzip@$off"
    fi
    if [ -n "$VMLINUX_FROM" ]; then
        mv "$WORK/vmlinux" "$KDIR/vmlinux"
        step_done "extracted vmlinux from $VMLINUX_FROM ($(du -m "$KDIR/vmlinux" | cut -f1) MiB)"
    else
        step_done "no ELF stream found in vmlinuz; will boot the bzImage"
    fi

    # 6. modules and their dependencies, in load order
    builtin="$moddir/modules.builtin"
    declare -A KO_PATH=()
    while IFS= read -r f; do
        n=${f##*/}; n=${n%%.ko*}; n=${n//-/_}
        KO_PATH[$n]=$f
    done < <(find "$moddir/kernel" -name '*.ko*')
    is_builtin() { [ -f "$builtin" ] && grep -q "/${1}\.ko\$" <(tr '-' '_' <"$builtin"); }
    ko_plain() { # copy module $1 uncompressed into $KDIR/modules, echo file name
        local src=${KO_PATH[$1]} dst="$KDIR/modules/$1.ko"
        case "$src" in
            *.ko) cp "$src" "$dst" ;;
            *.ko.xz) xz -dc "$src" >"$dst" ;;
            *.ko.zst) zstd -qdc "$src" >"$dst" ;;
            *.ko.gz) gzip -dc "$src" >"$dst" ;;
        esac
    }
    ko_deps() { tr '\0' '\n' <"$KDIR/modules/$1.ko" | sed -n 's/^depends=//p' | tr ',' ' '; }
    declare -A SEEN=()
    ORDER=()
    visit() { # depth-first, dependencies first
        local n=${1//-/_} d
        [ -n "${SEEN[$n]:-}" ] && return 0
        SEEN[$n]=1
        if [ -z "${KO_PATH[$n]:-}" ]; then
            is_builtin "$n" && return 0
            die "module $n not found in $KPKG"
        fi
        ko_plain "$n"
        for d in $(ko_deps "$n"); do visit "$d"; done
        ORDER+=("$n")
    }
    ORDER=(); for m in $WANT_CAN; do visit "$m"; done
    MODS_CAN="${ORDER[*]}"
    ORDER=(); for m in $WANT_9P; do visit "$m"; done
    MODS_9P="${ORDER[*]}"
    step_done "modules: CAN [$MODS_CAN] 9p [$MODS_9P]"

    cat >"$KDIR/kernel.env" <<EOF
KPKG=$KPKG
KVERSION=$KVERSION
KVER=$KVER
VMLINUX_FROM=$VMLINUX_FROM
MODS_CAN="$MODS_CAN"
MODS_9P="$MODS_9P"
EOF
    rm -rf "$WORK" "$deb"
    trap - EXIT
    echo "$WANT" >"$KDIR/ready"
    # A newer kernel replaces the older ones in the cache.
    for old in "$CACHE"/kernel/*/; do
        [ "${old%/}" = "$KDIR" ] || { say "removing old cached kernel $(basename "$old")"; rm -rf "$old"; }
    done
fi
# shellcheck source=/dev/null
. "$KDIR/kernel.env"

# ---- 7. busybox, frozen into the cache -------------------------------------
cmp -s /bin/busybox "$CACHE/busybox" 2>/dev/null || cp /bin/busybox "$CACHE/busybox"

# ---- 8. boot mode: smoke-boot once per kernel ------------------------------
write_env() { # $1 = mode
    local kernel bios
    if [ "$1" = pvh ]; then kernel="$KDIR/vmlinux"; bios="$QBOOT"; else kernel="$KDIR/bzImage"; bios=""; fi
    cat >"$CACHE/vm.env.tmp" <<EOF
# written by tests/vm/prepare.sh; read by tests/vm/run-in-vm.sh
VM_KDIR="$KDIR"
VM_KPKG="$KPKG"
VM_KVER="$KVER"
VM_BOOT_MODE="$1"
VM_KERNEL="$kernel"
VM_BIOS="$bios"
VM_BUSYBOX="$CACHE/busybox"
VM_MODS_CAN="$MODS_CAN"
VM_MODS_9P="$MODS_9P"
EOF
    mv "$CACHE/vm.env.tmp" "$CACHE/vm.env"
}
smoke_boot() { # $1 = timeout, $2 = mode; boots with CAN and the 9p share
    local out="$CACHE/smoke-out"
    rm -rf "$out" "$CACHE/smoke-$2.log" "$CACHE/smoke-$2.stdout"
    VM_CACHE="$CACHE" VM_TIMEOUT=$1 VM_OUT_HOST="$out" \
        "$HERE/run-in-vm.sh" "$CACHE/busybox" sh -c 'ip link show vcan0 >/out/vcan0 && echo smoke-ok' \
        >"$CACHE/smoke-$2.stdout" 2>"$CACHE/smoke-$2.log" &&
        grep -qx smoke-ok "$CACHE/smoke-$2.stdout" && grep -q vcan0 "$out/vcan0"
}
if [ -f "$KDIR/boot-mode" ] && [ "${VM_FORCE_BZIMAGE:-0}" != 1 ]; then
    MODE=$(cat "$KDIR/boot-mode")
    write_env "$MODE"
    say "boot mode (cached): $MODE"
else
    MODE=bzimage
    if [ -f "$KDIR/vmlinux" ] && [ -f "$QBOOT" ] && [ "${VM_FORCE_BZIMAGE:-0}" != 1 ]; then
        write_env pvh
        if smoke_boot 60 pvh; then
            MODE=pvh
        else
            say "PVH boot of vmlinux failed (see $CACHE/smoke-pvh.log); falling back to bzImage"
        fi
    fi
    write_env "$MODE"
    if [ "$MODE" = bzimage ]; then
        smoke_boot 90 bzimage ||
            die "bzImage smoke boot failed too; see $CACHE/smoke-bzimage.log"
    fi
    [ "${VM_FORCE_BZIMAGE:-0}" = 1 ] || echo "$MODE" >"$KDIR/boot-mode"
    step_done "smoke boot ok, boot mode: $MODE"
fi

say "ready: $KPKG ($KVER), boot mode $MODE, cache $CACHE, total $(elapsed "$T0") s"
