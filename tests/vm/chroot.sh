# chroot.sh DIR HIL COMMAND [ARGS...]: the guest side of `./dev vm`
# (busybox sh, run by /payload.sh). Runs COMMAND in the host's files
# (mounted read-only at /host by guest-init.sh, VM_HOST_ROOT=1), in DIR (the
# checkout, mounted read-write at its host path), with HIL (a host path) as
# `hil` first on PATH and DIR/.venv active; HOME and /tmp are a tmpfs. Its
# exit status is COMMAND's.
#
# Beside vcan0..vcan5 it makes a vxcan pair, vxcan0 <-> vxcan1 (with the
# host's iproute2): a frame sent on one end arrives on the other whatever
# the sending socket's CAN_RAW_LOOPBACK. A client that turns loopback off
# (the MIT client motor_driver.canmotorlib does) is heard by nobody on a
# vcan, which only echoes looped-back frames; across a vxcan pair it is.
dir=$1
bin=$2
shift 2
{ chroot /host ip link add vxcan0 type vxcan peer name vxcan1 &&
    chroot /host ip link set up vxcan0 && chroot /host ip link set up vxcan1; } ||
    echo "chroot.sh: making the vxcan pair vxcan0 <-> vxcan1 failed (the host's iproute2 ip, the vxcan module)" >&2
mkdir -p /host/tmp/vm-bin
ln -sf "$bin" /host/tmp/vm-bin/hil
exec chroot /host /usr/bin/env -i \
    HOME=/tmp PATH="/tmp/vm-bin:$dir/.venv/bin:/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin" \
    VIRTUAL_ENV="$dir/.venv" HIL_PYTHON="$dir/.venv/bin/python" LANG=C.UTF-8 \
    /bin/sh -c 'cd "$0" && exec "$@"' "$dir" "$@"
