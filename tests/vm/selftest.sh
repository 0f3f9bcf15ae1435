#!/usr/bin/env bash
# selftest.sh: prove tests/vm end to end, including each failure mode.
#
# Builds canprobe (static, musl), runs prepare.sh, then runs the VM once per
# case and checks run-in-vm.sh's exit code, its FAIL message and the returned
# stdout/files. Prints one line per case and a closing "N passed, N failed".
# Env: CARGO_TARGET_DIR (default <repo>/target/vm-canprobe), VM_CACHE.
set -uo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
# shellcheck source=lib.sh
. "$HERE/lib.sh"
T0=$(date +%s.%N)

PROBE=$("$HERE/build-canprobe.sh") || { echo "selftest: building canprobe failed" >&2; exit 1; }
"$HERE/prepare.sh" || { echo "selftest: prepare.sh failed" >&2; exit 1; }

RUN=$HERE/run-in-vm.sh
# shellcheck source=/dev/null
BB=$(. "${VM_CACHE:-$REPO/target/vm-cache}/vm.env" && echo "$VM_BUSYBOX")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
passed=0
failed=0

# check NAME WANT_CODE WANT_STDERR_REGEX WANT_STDOUT_REGEX -- COMMAND...
# (an empty WANT_STDOUT_REGEX means stdout is not checked)
check() {
    local name=$1 want_code=$2 want_err=$3 want_out=$4 t code
    shift 5
    t=$(date +%s.%N)
    "$@" >"$TMP/out" 2>"$TMP/err"
    code=$?
    local why=""
    [ "$code" = "$want_code" ] || why="exit $code, wanted $want_code"
    [ -z "$why" ] && ! grep -Eq -- "$want_err" "$TMP/err" && why="stderr lacks /$want_err/"
    [ -z "$why" ] && [ -n "$want_out" ] && ! grep -Eq -- "$want_out" "$TMP/out" && why="stdout lacks /$want_out/"
    if [ -z "$why" ]; then
        passed=$((passed + 1))
        echo "ok   $name ($(elapsed "$t") s): $(grep -E 'run-in-vm: (OK|FAIL)' "$TMP/err" | tail -n1 | cut -c1-150)"
    else
        failed=$((failed + 1))
        echo "FAIL $name ($(elapsed "$t") s): $why"
        sed 's/^/     err| /' "$TMP/err" | tail -n 15
        sed 's/^/     out| /' "$TMP/out" | tail -n 5
    fi
}

check "canprobe round trip on vcan0" 0 'run-in-vm: OK' '^canprobe: MATCH$' -- \
    "$RUN" "$PROBE"
check "two processes on vcan0 (VM_SCRIPT)" 0 'run-in-vm: OK' '^two-probes: both matched$' -- \
    env VM_SCRIPT="$HERE/two-probes.sh" "$RUN" "$PROBE" vcan0
check "payload exits 3" 1 'FAIL: PAYLOAD exited with code 3' 'exiting with code 3' -- \
    "$RUN" "$PROBE" --exit 3
check "payload sleeps past VM_TIMEOUT=8" 5 'FAIL: TIMEOUT' 'sleeping 60 s' -- \
    env VM_TIMEOUT=8 "$RUN" "$PROBE" --sleep 60
check "kernel panic (sysrq crash)" 4 'FAIL: NO VERDICT: the guest kernel panicked' 'about to crash' -- \
    "$RUN" "$BB" sh -c 'echo about to crash; sleep 1; echo c >/proc/sysrq-trigger'
check "insmod failure (can_dev left out)" 3 'FAIL: SETUP FAILED in the guest: insmod vcan' '' -- \
    env VM_SKIP_MODULES=can_dev "$RUN" "$PROBE"
check "no CAN modules: probe fails" 1 'FAIL: PAYLOAD exited with code 1' 'cannot open CAN socket' -- \
    env VM_NO_CAN=1 "$RUN" "$PROBE"
check "qemu cannot start (no verdict)" 4 'FAIL: NO VERDICT: the VM ended' '' -- \
    env VM_MEM=1T "$RUN" "$PROBE"
check "CAN core detected in the guest" 0 'run-in-vm: OK' 'CAN core present' -- \
    "$RUN" "$PROBE" --can-core
check "no CAN core without the modules" 1 'FAIL: PAYLOAD exited with code 1' 'os error 97' -- \
    env VM_NO_CAN=1 "$RUN" "$PROBE" --can-core
check "not prepared" 2 'FAIL: no VM prepared' '' -- \
    env VM_CACHE="$TMP/nothing" "$RUN" "$PROBE"

# Arguments with spaces and quotes, and stdout without a final newline.
# shellcheck disable=SC2016 # the guest shell expands "$@"; $HOME stays literal
"$RUN" "$BB" sh -c 'printf "%s|" "$@"' sh "a b" "it's" '$HOME' >"$TMP/args" 2>"$TMP/args.err"
if [ "$(cat "$TMP/args")" = "a b|it's|\$HOME|" ] && [ "$(tail -c 1 "$TMP/args")" = "|" ]; then
    passed=$((passed + 1))
    echo "ok   arguments quoted, stdout byte-exact without final newline"
else
    failed=$((failed + 1))
    echo "FAIL arguments/stdout: got '$(cat "$TMP/args")'"
    tail -n 5 "$TMP/args.err"
fi

# A 5 MB file back through the 9p share, checked against the guest's sha256.
mkdir -p "$TMP/share"
check "5 MB file back over 9p" 0 'returned 1 file\(s\)' 'wrote 5000000 bytes' -- \
    env VM_OUT_HOST="$TMP/share" "$RUN" "$PROBE" --write /out/log.csv 5000000
"$PROBE" --write "$TMP/expected.csv" 5000000 >/dev/null
if cmp -s "$TMP/expected.csv" "$TMP/share/log.csv"; then
    passed=$((passed + 1))
    echo "ok   9p file equals the same file written on the host"
else
    failed=$((failed + 1))
    echo "FAIL 9p file differs from the host-written one"
fi

echo "selftest: total $(elapsed "$T0") s"
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
