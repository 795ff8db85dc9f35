#!/usr/bin/env bash
# Builds the bare-metal proof, runs it under QEMU (Cortex-M4F, mps2-an386, semihosting), and checks that its
# biases equal the host's for the same seed, line by line, to the printed precision.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$here/../.."

target_out="$(mktemp)"
host_out="$(mktemp)"
trap 'rm -f "$target_out" "$host_out"' EXIT

(cd "$here" && cargo build --release)
elf="$here/target/thumbv7em-none-eabihf/release/azbias-cortex-m"

# The host's answer is built and computed while QEMU runs: QEMU emulates one core, and the host build takes the
# other.
(cd "$root" && cargo run --quiet --release -p azbias-cortex-m-host 1) >"$host_out" &
host_pid=$!
qemu_status=0
timeout 2700 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic \
    -semihosting-config enable=on,target=native -kernel "$elf" >"$target_out" || qemu_status=$?
# Waited for whatever QEMU did, so that no host build outlives the script.
wait "$host_pid"
if [ "$qemu_status" -ne 0 ]; then
    echo "FAIL: QEMU exited with status $qemu_status" >&2
    cat "$target_out"
    exit "$qemu_status"
fi

echo "--- Cortex-M4 (QEMU) ---"
cat "$target_out"
if ! diff <(grep -v '^memory ' "$target_out") "$host_out"; then
    echo "FAIL: Cortex-M results differ from the host's" >&2
    exit 1
fi
echo "Cortex-M results equal the host's (seed 1)"
