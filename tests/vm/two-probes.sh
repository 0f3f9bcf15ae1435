# two-probes.sh: guest script for selftest.sh (VM_SCRIPT): two canprobe
# processes on vcan0 at once, the way plant and controller will share it.
set -e
canprobe "$@" &
first=$!
canprobe "$@" &
second=$!
wait $first
wait $second
echo "two-probes: both matched"
