#!/usr/bin/env bash
# Builds the Pico + ST7789 firmware, boots it in the rp2040js RP2040
# emulator under Node, and checks every frame it draws against the host.
#
#   bash boards/pico-st7789/run.sh        (what CI runs; about 10 s warm)
#   FRAMES=8 bash boards/pico-st7789/run.sh   (more frames; default 5)
#
# 1. Installs what it needs when missing: the thumbv6m-none-eabi target and
#    llvm-tools (rustup), Node and npm (apt, only if absent), and
#    rp2040js@1.4.1 into boards/pico-st7789/.cache/npm (git-ignored).
# 2. The host's CRCs: `cargo test --test integration board_crc::` in the
#    repository root renders the same turntable frames with the core and
#    asserts expected-crc.txt.
# 3. Builds the firmware twice: the board image (both cores), and the
#    `emulator` build (rp2040js has one core: core 1's bands run on core 0,
#    timed apart). The harness boots the board image up to its first
#    two-core frame (frames 0 and 1), then the emulator build for FRAMES
#    frames; after frame 2 that draws the clipping check (the mesh cut by
#    the near plane, on the two-core path) and then measures its stack.
# 4. harness/run.mjs boots it, rebuilds each frame from the SPI0 stream
#    (ST7789 CASET/RASET/RAMWR, pixel bytes; written by the CPU through
#    mipidsi for frame 0, by DMA after), checks each against expected-crc.txt
#    (the clipping check also for clipping something) and counts the
#    emulator's cycles; prints the firmware's per-core cycles beside them.
#
# Exits non-zero if a build fails, a frame is incomplete or differs from the
# host, the clipping check is missing or clips nothing, the firmware panics
# or stalls, it exceeds the RAM budget memory.x gives it (66 KB), or either
# core's deepest call chain, with or without point and spot lights, does
# not fit its stack (harness/stack.mjs).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
cache="$here/.cache/npm"
# Frames to check: frame 0 (mipidsi), then one core and two in turn. At most
# the number of frames expected-crc.txt has (turntable.rs: HOST_FRAMES).
FRAMES=${FRAMES:-5}
host_frames=$(grep -c '^[^#]* turntable[0-9]* ' "$here/expected-crc.txt")
if [ "$FRAMES" -gt "$host_frames" ]; then
    echo "FRAMES=$FRAMES: expected-crc.txt has CRCs for $host_frames frames" >&2
    exit 2
fi
RP2040JS=rp2040js@1.4.1
ELF="$here/target/thumbv6m-none-eabi/release/glisten-pico-st7789"

step() { printf '\n-- %s\n' "$*"; }

step "toolchain"
rustup target list --installed | grep -qx thumbv6m-none-eabi ||
    rustup target add thumbv6m-none-eabi
rustup component list --installed | grep -q '^llvm-tools' ||
    rustup component add llvm-tools
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    echo "installing Node and npm (apt)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq nodejs npm >/dev/null
fi
node_major=$(node -p 'process.versions.node.split(".")[0]')
if [ "$node_major" -lt 18 ]; then
    echo "rp2040js needs Node 18 or later; this is $(node --version)" >&2
    exit 1
fi
if [ ! -f "$cache/node_modules/rp2040js/package.json" ] ||
    [ "$(node -p "require('$cache/node_modules/rp2040js/package.json').version")" != "${RP2040JS#*@}" ]; then
    mkdir -p "$cache"
    (cd "$cache" && npm install --no-audit --no-fund --no-save --silent "$RP2040JS")
fi
# Node resolves `rp2040js` from the importing file's directory upwards.
cp "$here/harness/run.mjs" "$cache/run.mjs"
llvm_size=$(find "$(rustc --print sysroot)" -name llvm-size -type f | head -n 1)
# The firmware's RAM: memory.x's `RAM` (its LENGTH, in KB).
ram_kb=$(sed -n 's/^ *RAM *:.*LENGTH *= *\([0-9]*\)K.*/\1/p' "$here/memory.x")
if [ -z "$ram_kb" ]; then
    echo "memory.x: no RAM LENGTH in KB" >&2
    exit 1
fi
ram_budget=$((ram_kb * 1024))

step "host CRCs: cargo test --test integration board_crc::"
(cd "$root" && cargo test --quiet --test integration board_crc::)

cd "$here"
step "board image (two cores): cargo build --release"
cargo build --release --quiet
read -r flash ram < <("$llvm_size" -A "$ELF" | awk '
    /^\.(vector_table|boot2|text|rodata)/ { flash += $2 }
    /^\.data/ { flash += $2; ram += $2 }
    /^\.(bss|uninit)/ { ram += $2 }
    END { print flash, ram }')
echo "board image: flash $flash B, static RAM $ram B (of the $ram_budget B the linker script allows; the rest is core 0's stack)"
board_flash=$flash board_ram=$ram
cp "$ELF" "$here/target/board.elf"

step "emulator build: cargo build --release --features emulator"
cargo build --release --quiet --features emulator
cp "$ELF" "$here/target/emulator.elf"
read -r flash ram < <("$llvm_size" -A "$ELF" | awk '
    /^\.(vector_table|boot2|text|rodata)/ { flash += $2 }
    /^\.data/ { flash += $2; ram += $2 }
    /^\.(bss|uninit)/ { ram += $2 }
    END { print flash, ram }')
echo "emulator build: flash $flash B, static RAM $ram B (no core 1 stack)"

# Core 1's stack, which rp2040js cannot run: the deepest call chain from
# the HAL's core-1 entry (with `core1_main` inlined) in the board image's
# disassembly (harness/stack.mjs), without panics and without
# `walk_listed` (bins with a drawable list, which the board's bins have no
# room for: `render.rs` asserts it). Twice: `scene`, also without
# `draw_local` (point and spot lights; the board's scene has a directional
# light only), and `point/spot`, with it. The scene's band path is
# measured painted on core 0 below. Both must fit in core 1's stack
# (`dual.rs`: `CORE1_STACK`, its words; its address from the image) less
# what the HAL takes of it: 8 B for core1_startup's arguments below its
# 8-byte-aligned top, and the 32 B MPU guard at the first 32-byte boundary
# from its bottom.
step "core 1's stack (board image, call graph): harness/stack.mjs"
llvm_objdump=$(find "$(rustc --print sysroot)" -name llvm-objdump -type f | head -n 1)
llvm_nm=$(find "$(rustc --print sysroot)" -name llvm-nm -type f | head -n 1)
# Each line of `chains` (`NAME BYTES B: chain`, from stack.mjs) with `extra`
# bytes on top must fit in `usable`: prints each and fails if one does not.
check_chains() {
    local core=$1 chains=$2 usable=$3 extra=$4 what=$5 name bytes
    while read -r name bytes _; do
        echo "$core, $name: $bytes$what of its $usable B ($((usable - bytes - extra)) B to spare)"
        if [ $((bytes + extra)) -gt "$usable" ]; then
            echo "FAILED: $core's stack is too small for its $name chain" >&2
            exit 1
        fi
    done <<<"$chains"
}
core1=$(node "$here/harness/stack.mjs" "$llvm_objdump" "$here/target/board.elf" core1_startup \
    "scene=walk_listed|draw_local" "point/spot=walk_listed")
echo "$core1"
core1_words=$(sed -n 's/^static CORE1_STACK: hal::multicore::Stack<\([0-9]*\)>.*/\1/p' "$here/src/dual.rs")
core1_addr=$("$llvm_nm" -C "$here/target/board.elf" | awk '$3 ~ /^glisten_pico_st7789::dual::CORE1_STACK(::h[0-9a-f]+)?$/ { print $1 }')
if [ -z "$core1_words" ] || [ -z "$core1_addr" ]; then
    echo "FAILED: no CORE1_STACK in src/dual.rs or in the board image" >&2
    exit 1
fi
core1_bottom=$((16#$core1_addr))
core1_top=$(((core1_bottom + 4 * core1_words) & ~7))
core1_usable=$((core1_top - 8 - ((core1_bottom + 31) & ~31) - 32))
echo "core 1's stack: $((4 * core1_words)) B, $core1_usable B of them usable"
check_chains "core 1" "$core1" "$core1_usable" 0 " B"

# Core 0's stack in the board image, the same two ways: from `main`
# (cortex-m-rt's `Reset` before it has no frame), plus `DMA_IRQ_0`, which
# can strike at the deepest point, and its 32 B exception frame with up to
# 4 B of alignment. The log's `core::fmt::write` calls its `dyn Write` and
# its arguments' formatters indirectly; those calls are not followed (the
# log is written from `main`'s own frame, not beneath the band path, and
# the painted figure below covers it). Both must fit in the stack
# cortex-m-rt leaves core 0: from the end of the statics to the end of
# memory.x's RAM. The emulator build's painted figure (below) is the
# scene's only: no frame here has a point or spot light.
step "core 0's stack (board image, call graph): harness/stack.mjs"
core0=$(node "$here/harness/stack.mjs" "$llvm_objdump" "$here/target/board.elf" main \
    "scene=walk_listed|draw_local" "point/spot=walk_listed" \
    --indirect '^core::fmt::write$')
echo "$core0"
irq=$(node "$here/harness/stack.mjs" "$llvm_objdump" "$here/target/board.elf" DMA_IRQ_0)
echo "$irq"
irq_bytes=$((${irq%% B:*} + 32 + 4))
read -r stack_top stack_bottom < <("$llvm_nm" "$here/target/board.elf" | awk '
    $3 == "_stack_start" { top = $1 } $3 == "_stack_end" { bottom = $1 }
    END { print top, bottom }')
core0_stack=$((16#$stack_top - 16#$stack_bottom))
echo "core 0's stack: $core0_stack B ($ram_budget B of RAM less the statics)"
check_chains "core 0" "$core0" "$core0_stack" "$irq_bytes" " + $irq_bytes B (DMA_IRQ_0)"

# The board image itself, up to its first two-core frame (which would start
# core 1, which rp2040js does not have): frame 0 through mipidsi, frame 1 on
# one core through DMA.
step "rp2040js: the board image, frames 0-1"
log="$here/target/emulator.log"
status=0
node "$cache/run.mjs" "$here/target/board.elf" "$here/expected-crc.txt" 2 board |
    tee "$log" || status=$?
if [ "$status" -ne 0 ]; then
    echo "FAILED: the board image in rp2040js (see above)" >&2
    exit "$status"
fi

step "rp2040js: the emulator build, $FRAMES frames"
node "$cache/run.mjs" "$here/target/emulator.elf" "$here/expected-crc.txt" "$FRAMES" emulator |
    tee -a "$log" || status=$?
if [ "$status" -ne 0 ]; then
    echo "FAILED: the emulator build in rp2040js (see above)" >&2
    exit "$status"
fi

step "summary (cycles per frame; fps at 133 MHz = 133e6 / cycles)"
stack_used=$(sed -n 's/.*memory: .* used \([0-9]*\) B.*/\1/p' "$log")
band_path=$(sed -n 's/.*memory: .*, \([0-9]*\) B of them beneath the band call.*/\1/p' "$log")
if ! grep -q '^RESULT emulator frame=clipped .*crc=ok' "$log"; then
    echo "FAILED: the emulator build drew no clipping check" >&2
    exit 1
fi
awk -v stack="${stack_used:-0}" -v band="${band_path:-0}" -v bflash="$board_flash" -v bram="$board_ram" -v budget="$ram_budget" '
    /^RESULT/ {
        for (i = 3; i <= NF; i++) { split($i, kv, "="); f[kv[1]] = kv[2] }
        c0 = f["firmware_core0"]; c1 = f["firmware_core1"]
        frame = (c1 == "-" || c1 + 0 < c0 + 0) ? c0 : c1
        printf "%-8s frame %-7s %-19s core0 %9d  core1 %9s  frame %9d cycles  %5.2f fps  (emulator, between log lines: %d)\n",
            $2, f["frame"], f["path"], c0, c1, frame, 133e6 / frame, f["emulator_between_lines"]
    }
    END {
        printf "RAM (board image): %d B static + %d B of core 0 stack used = %d B (goal: under %d, memory.x)\n", bram, stack, bram + stack, budget
        printf "band path, clipping included: %d B of that stack beneath the band call (core 1 needs it beneath its share; README.md)\n", band
        printf "flash (board image): %d B\n", bflash
        if (stack == 0 || bram + stack >= budget) exit 1
    }' "$log"
