#!/usr/bin/env bash
# build-canprobe.sh: build the static proof payload; prints its path on stdout.
# Adds the x86_64-unknown-linux-musl target with rustup when it is missing.
# Env: CARGO_TARGET_DIR (default <repo>/target/vm-canprobe).
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
TARGET=x86_64-unknown-linux-musl
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$REPO/target/vm-canprobe}
if ! rustup target list --installed | grep -qx "$TARGET"; then
    rustup target add "$TARGET" >&2
fi
cargo build --release --locked --quiet --target "$TARGET" \
    --manifest-path "$HERE/canprobe/Cargo.toml" >&2
echo "$CARGO_TARGET_DIR/$TARGET/release/canprobe"
