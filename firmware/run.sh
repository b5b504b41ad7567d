#!/usr/bin/env bash
# Builds the glisten firmware for each machine, runs it under QEMU with exact
# instruction counting, checks every CRC against firmware/expected-crc.txt
# (the values the host test tests/firmware_crc.rs asserts) and prints the
# memory figures.
#
#   firmware/run.sh            the demo scene on the three machines (and the
#                              M3 as a thumbv7m build on mps2-an385), then the
#                              peer scene (../shared/meshes/teapot.obj beside
#                              the repository; skipped with a line saying so
#                              when absent) on the M4F, the M3 (thumbv7m) and
#                              the v6-M build, and the floor scene on the M4F
#                              and the v6-M build (what CI runs)
#   firmware/run.sh --bands    also the band-height tables: the demo scene
#                              at 1, 8, 16 and 240 rows, the peer scene at
#                              12, 24, 48, 120 and 240, on mps2-an386 and
#                              mps2-an385 (v6-M)
#
# Each scene is its own image (the peer scene with the `peer` feature, the
# floor scene with `floor`), so each build's RAM is that scene's alone.
#
# Installs what it needs when it is missing: the three rustup targets, rustup's
# llvm-tools (for llvm-size), and Debian's qemu-system-arm, unpacked with
# `apt-get download` + `dpkg -x` into .cache/qemu (git-ignored) rather than
# installed, because installing it removes the preinstalled qemu-utils.
#
# Exits non-zero if a build fails, QEMU fails or times out (QEMU_TIMEOUT
# seconds per run, default 300), or any CRC differs.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$here")
cache="$root/.cache/qemu"
QEMU_TIMEOUT=${QEMU_TIMEOUT:-300}
bands=false
for arg in "$@"; do
    case "$arg" in
    --bands) bands=true ;;
    *)
        echo "usage: $0 [--bands]" >&2
        exit 2
        ;;
    esac
done

# The Debian packages qemu-system-arm needs beyond what this machine image
# has (found with ldd on the unpacked binary).
QEMU_DEBS="qemu-system-arm libfdt1 libcapstone4 libpmem1 libndctl6 libdaxctl1
librdmacm1 libibverbs1 libnl-3-200 libnl-route-3-200 libslirp0 libvdeplug2"

ensure_rust() {
    local installed
    installed=$(rustup target list --installed)
    for t in thumbv6m-none-eabi thumbv7m-none-eabi thumbv7em-none-eabihf; do
        grep -qx "$t" <<<"$installed" || rustup target add "$t"
    done
    rustup component list --installed | grep -q '^llvm-tools' ||
        rustup component add llvm-tools
    local sysroot
    sysroot=$(rustc --print sysroot)
    LLVM_SIZE=$(find "$sysroot/lib/rustlib" -name llvm-size -type f | head -n 1)
    [ -x "$LLVM_SIZE" ] || {
        echo "llvm-size not found in $sysroot" >&2
        exit 1
    }
}

qemu_works() {
    LD_LIBRARY_PATH="$cache/root/usr/lib/x86_64-linux-gnu:$cache/root/lib/x86_64-linux-gnu" \
        "$cache/root/usr/bin/qemu-system-arm" --version >/dev/null 2>&1
}

ensure_qemu() {
    if ! qemu_works; then
        echo "== unpacking Debian's qemu-system-arm into .cache/qemu"
        rm -rf "$cache"
        mkdir -p "$cache/debs" "$cache/root"
        # shellcheck disable=SC2086 # a list of package names
        if ! (cd "$cache/debs" && apt-get download $QEMU_DEBS 2>/dev/null); then
            apt-get update -qq
            (cd "$cache/debs" && apt-get download $QEMU_DEBS 2>/dev/null)
        fi
        for deb in "$cache"/debs/*.deb; do
            dpkg -x "$deb" "$cache/root"
        done
        rm -rf "$cache/debs"
    fi
    export LD_LIBRARY_PATH="$cache/root/usr/lib/x86_64-linux-gnu:$cache/root/lib/x86_64-linux-gnu"
    QEMU="$cache/root/usr/bin/qemu-system-arm"
    local missing
    missing=$(ldd "$QEMU" | grep 'not found' || true)
    if [ -n "$missing" ]; then
        echo "qemu-system-arm lacks shared libraries (add their packages to QEMU_DEBS):" >&2
        echo "$missing" >&2
        exit 1
    fi
    "$QEMU" --version | head -n 1
}

# build TARGET FEATURES OUT [BAND_ROWS]: the firmware ELF for one machine
# (FEATURES: its machine feature, and `peer` or `floor` for those scenes).
build() {
    local target=$1 feature=$2 out=$3 rows=${4:-}
    (
        cd "$here"
        if [ -n "$rows" ]; then export GLISTEN_BAND_ROWS=$rows; else unset GLISTEN_BAND_ROWS; fi
        cargo build --quiet --release --target "$target" --features "$feature"
    )
    cp "$here/target/$target/release/glisten-firmware" "$out"
}

# run MACHINE ELF LOG: runs the firmware, instruction-counting; QEMU's exit
# status is the firmware's semihosting exit status.
run() {
    local machine=$1 elf=$2 log=$3
    timeout "$QEMU_TIMEOUT" "$QEMU" -M "$machine" -nographic \
        -semihosting-config enable=on,target=native \
        -icount shift=0,align=off,sleep=off -kernel "$elf" >"$log" 2>&1
}

# check LOG: the CRC of every mode line and of the clipping check against
# expected-crc.txt, and the firmware's own verdict. Prints what is wrong;
# returns non-zero if anything is.
check() {
    local log=$1 scene bad=0 lines=0 mode crc expected
    scene=$(sed -n 's/.*: scene \([^ ]*\) .*/\1/p' "$log" | head -n 1)
    while read -r mode crc; do
        lines=$((lines + 1))
        expected=$(awk -v s="$scene" -v m="$mode" '$1 == s && $2 == m { print $3 }' \
            "$here/expected-crc.txt")
        if [ "$crc" != "$expected" ]; then
            echo "  $scene $mode: firmware $crc, host ${expected:-none}"
            bad=1
        fi
    done < <(sed -n 's/^\(mode=\)\{0,1\}\([a-z]*\) crc=\(0x[0-9a-f]*\) .*/\2 \3/p' "$log")
    # Four modes, then the clipping check (`clipped crc=...`).
    if [ "$lines" -ne 5 ]; then
        echo "  expected 4 mode lines and the clipping check, got $lines lines"
        bad=1
    fi
    grep -q '^all CRCs match the host$' "$log" || bad=1
    return $bad
}

# memory ELF LOG: flash and RAM of one build.
memory() {
    local elf=$1 log=$2 stack
    stack=$(sed -n 's/.*stack used \([0-9]*\) B.*/\1/p' "$log")
    "$LLVM_SIZE" -A "$elf" | awk -v stack="${stack:-0}" '
        $1 == ".vector_table" || $1 == ".text" || $1 == ".rodata" { flash += $2 }
        $1 == ".data" { data = $2 } $1 == ".bss" { bss = $2 }
        END {
            printf "  flash %d B (.vector_table+.text+.rodata+.data), RAM %d B = .data %d + .bss %d + stack %d (measured)\n",
                flash + data, data + bss + stack, data, bss, stack
        }'
}

# figures NAME LOG: the summary line of one build: its name, its scene and
# the instructions per frame of each mode.
figures() {
    local name=$1 log=$2 scene
    scene=$(sed -n 's/.*: scene \([^ ]*\) .*/\1/p' "$log" | head -n 1)
    printf '  %-15s %-12s' "$name" "$scene"
    sed -n 's/^mode=\([a-z]*\) .* instructions=\([0-9]*\) .*/ \1=\2/p' "$log" | tr -d '\n'
}

ensure_rust
ensure_qemu
out="$here/target/qemu"
mkdir -p "$out"

# The builds: machine, target, features, name of the ELF and log.
builds=("mps2-an386 thumbv7em-none-eabihf an386 an386"
    "mps2-an385 thumbv6m-none-eabi an385 an385"
    "mps2-an385 thumbv7m-none-eabi an385 an385-v7m"
    "microbit thumbv6m-none-eabi microbit microbit"
    "mps2-an386 thumbv7em-none-eabihf an386,floor an386-floor"
    "mps2-an385 thumbv6m-none-eabi an385,floor an385-floor")
peer_mesh="$root/../shared/meshes/teapot.obj"
if [ -f "$peer_mesh" ]; then
    builds+=("mps2-an386 thumbv7em-none-eabihf an386,peer an386-peer"
        "mps2-an385 thumbv7m-none-eabi an385,peer an385-v7m-peer"
        "mps2-an385 thumbv6m-none-eabi an385,peer an385-peer")
else
    echo "== skipping the peer scene: ../shared/meshes/teapot.obj is absent beside the repository"
fi

passed=0
failed=0
summary=()
start=$SECONDS
# Each QEMU run goes to the background while the next image builds (a build
# and a run each keep one core busy; one run at a time, so the 300 s limit
# stays far away); the results are read in build order.
pids=()
for spec in "${builds[@]}"; do
    read -r machine target feature name <<<"$spec"
    echo "== building for $machine ($target, features $feature)"
    build "$target" "$feature" "$out/glisten-$name.elf"
    rm -f "$out/glisten-$name.status"
    [ "${#pids[@]}" -eq 0 ] || wait "${pids[-1]}" || true
    (
        status=0
        run "$machine" "$out/glisten-$name.elf" "$out/glisten-$name.log" || status=$?
        echo "$status" >"$out/glisten-$name.status"
    ) &
    pids+=($!)
done
for i in "${!builds[@]}"; do
    read -r machine target feature name <<<"${builds[$i]}"
    elf="$out/glisten-$name.elf"
    log="$out/glisten-$name.log"
    wait "${pids[$i]}" || true
    status=$(cat "$out/glisten-$name.status" 2>/dev/null || echo 1)
    echo "== $machine ($target, features $feature)"
    cat "$log"
    memory "$elf" "$log"
    if [ "$status" -ne 0 ]; then
        if [ "$status" -eq 124 ]; then
            echo "  FAILED: timed out after ${QEMU_TIMEOUT}s"
        else
            echo "  FAILED: the firmware exited with status $status"
        fi
        failed=$((failed + 1))
    elif ! check "$log"; then
        echo "  FAILED: CRCs differ from expected-crc.txt"
        failed=$((failed + 1))
    else
        passed=$((passed + 1))
    fi
    summary+=("$(figures "$name" "$log")")
done

echo "== instructions per frame (vertex pass + bands, without output; peer-teapot: mean of frames 8..39; floor: mean of frames 0..7)"
printf '%s\n' "${summary[@]}"

if $bands; then
    echo "== band heights: RAM and instructions per frame (vertex pass + bands, without output)"
    tables=("mps2-an386 thumbv7em-none-eabihf an386 1,8,16,240"
        "mps2-an385 thumbv6m-none-eabi an385 1,8,16,240")
    if [ -f "$peer_mesh" ]; then
        tables+=("mps2-an386 thumbv7em-none-eabihf an386,peer 12,24,48,120,240"
            "mps2-an385 thumbv6m-none-eabi an385,peer 12,24,48,120,240")
    fi
    for spec in "${tables[@]}"; do
        read -r machine target feature heights <<<"$spec"
        for rows in ${heights//,/ }; do
            elf="$out/glisten-${feature/,/-}-$rows.elf"
            log="$out/glisten-${feature/,/-}-$rows.log"
            build "$target" "$feature" "$elf" "$rows"
            status=0
            run "$machine" "$elf" "$log" || status=$?
            if [ "$status" -ne 0 ] || ! check "$log"; then
                echo "  $machine $rows rows: FAILED"
                failed=$((failed + 1))
                continue
            fi
            printf "  %-10s %-11s %3d rows:" "$machine" "$feature" "$rows"
            sed -n 's/^mode=\([a-z]*\) .* instructions=\([0-9]*\) .*/\1=\2/p' "$log" | tr '\n' ' '
            echo
            memory "$elf" "$log"
        done
    done
fi

echo "firmware runs took $((SECONDS - start)) s"
echo "firmware: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
