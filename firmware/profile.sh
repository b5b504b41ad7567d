#!/usr/bin/env bash
# Where the firmware's instructions go, exactly: runs one machine's build
# under QEMU with its execution trace streamed into profile.py, which counts
# every instruction address and charges it to a pipeline stage by the DWARF
# inline chain (see profile.py). A development tool (needs python3 and GNU
# binutils' addr2line and nm); run.sh must have run once (QEMU, targets).
#
#   firmware/profile.sh [an385|an386|microbit] [peer]   (default an385: v6-M)
#
# With `peer`, the peer scene, one frame (frame 8) instead of the mean of
# 32 (GLISTEN_FRAME_COUNT overrides).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cache="$(dirname "$here")/.cache/qemu"
feature=${1:-an385}
case "$feature" in
an385) machine=mps2-an385 target=thumbv6m-none-eabi ;;
an386) machine=mps2-an386 target=thumbv7em-none-eabihf ;;
microbit) machine=microbit target=thumbv6m-none-eabi ;;
*)
    echo "usage: $0 [an385|an386|microbit] [peer]" >&2
    exit 2
    ;;
esac
export LD_LIBRARY_PATH="$cache/root/usr/lib/x86_64-linux-gnu:$cache/root/lib/x86_64-linux-gnu"
features=$feature
if [ "${2:-}" = peer ]; then
    features="$feature,peer"
    export GLISTEN_FRAME_COUNT=${GLISTEN_FRAME_COUNT:-1}
fi
(cd "$here" && cargo build --quiet --release --target "$target" --features "$features")
elf="$here/target/$target/release/glisten-firmware"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 -B -c "import ast, sys; ast.parse(open(sys.argv[1]).read())" "$here/profile.py"
mkfifo "$tmp/trace"
python3 "$here/profile.py" "$elf" "$tmp/trace" &
profiler=$!
timeout 1800 "$cache/root/usr/bin/qemu-system-arm" -M "$machine" -nographic \
    -semihosting-config enable=on,target=native -icount shift=0,align=off,sleep=off \
    -d in_asm,exec,nochain -D "$tmp/trace" -kernel "$elf" | grep '^mode=' | cut -d' ' -f1-4
wait "$profiler"
