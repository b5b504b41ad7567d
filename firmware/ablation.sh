#!/usr/bin/env bash
# The ablation table: instructions per frame of each core commit given on
# the command line, all measured with the firmware of the current checkout
# (so only the core differs between rows), on the M4F (mps2-an386), the M3
# (thumbv7m on mps2-an385) and the v6-M build (thumbv6m on mps2-an385), for
# the demo scene and the peer scene (mean of frames 8..39; needs
# ../shared/meshes/teapot.obj beside the repository).
#
#   firmware/ablation.sh COMMIT...      e.g. firmware/ablation.sh 83f482b HEAD
#   ABLATION_PATHS=3 firmware/ablation.sh COMMIT...
#
# With ABLATION_PATHS=N each commit is built at N paths, one row each: the
# M4F build's code depends on the path (README.md, "Counting
# instructions"), and the rows show how far.
#
# Each commit's tree is exported with `git archive` into a scratch folder,
# with this checkout's firmware/ in place of its own, built and run under QEMU with exact
# instruction counting. A commit whose core no longer builds with this
# firmware is reported as such. run.sh must have run once (QEMU, targets).
# Prints one Markdown row per commit: adaptive (cutoff) per build and scene.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$here")
cache="$root/.cache/qemu"
export LD_LIBRARY_PATH="$cache/root/usr/lib/x86_64-linux-gnu:$cache/root/lib/x86_64-linux-gnu"
QEMU="$cache/root/usr/bin/qemu-system-arm"
[ -x "$QEMU" ] || {
    echo "run firmware/run.sh once first (it unpacks QEMU into .cache/qemu)" >&2
    exit 1
}
[ $# -gt 0 ] || {
    echo "usage: $0 COMMIT..." >&2
    exit 2
}
scratch="$root/.cache/ablation"
mkdir -p "$scratch"
# The peer scene reads ../shared/meshes beside the tree it is built in.
[ -e "$scratch/shared" ] || ln -s "$(cd "$root/.." && pwd)/shared" "$scratch/shared"
export CARGO_TARGET_DIR="$scratch/target"

# figures LOG: "adaptive (cutoff)" in millions, from the mode lines.
figures() {
    awk '/^mode=/ {
            for (i = 1; i <= NF; i++) if ($i ~ /^instructions=/) { split($i, kv, "="); n = kv[2] }
            split($1, m, "="); v[m[2]] = n
        }
        END { printf "%.2f M (%.2f)", v["adaptive"] / 1e6, v["cutoff"] / 1e6 }' "$1"
}

echo "| core commit | demo M4F | demo v6-M | peer M4F | peer M3 | peer v6-M |"
echo "|---|--:|--:|--:|--:|--:|"
paths=${ABLATION_PATHS:-1}
for commit in "$@"; do
    sha=$(git -C "$root" rev-parse --short "$commit")
    for ((k = 0; k < paths; k++)); do
        # One folder for every commit: cargo derives the crates' metadata
        # hashes (and so their symbol names) from their path, and the M4F
        # build's code changes with them (up to 1.6% of a frame), so rows
        # built at different paths would differ by more than their cores
        # do. The k-th extra path's name is k characters longer. (`tar -m`:
        # the files get the time of extraction, so cargo rebuilds what the
        # last commit left in the shared target folder.)
        suffix=$(printf '%*s' "$k" '' | tr ' ' x)
        tree="$scratch/tree$suffix"
        rm -rf "$tree"
        mkdir -p "$tree"
        # The commit's whole tree (its core inherits the root workspace's
        # fields and lints, and the firmware's build script needs
        # glisten-mesh from sim/mesh), with this checkout's firmware in
        # place of its own.
        git -C "$root" archive "$sha" | tar -x -m -C "$tree"
        rm -rf "$tree/firmware"
        git -C "$root" archive HEAD firmware | tar -x -m -C "$tree"
        row="| $sha${suffix:+ (path $k)}"
        for spec in "mps2-an386 thumbv7em-none-eabihf an386" "mps2-an385 thumbv6m-none-eabi an385" \
            "mps2-an386 thumbv7em-none-eabihf an386,peer" "mps2-an385 thumbv7m-none-eabi an385,peer" \
            "mps2-an385 thumbv6m-none-eabi an385,peer"; do
            read -r machine target features <<<"$spec"
            log="$tree/${target}-${features/,/-}.log"
            if ! (cd "$tree/firmware" && cargo build --quiet --release --target "$target" \
                --features "$features") 2>"$log.build"; then
                row="$row | does not build"
                continue
            fi
            # A CRC mismatch (an older core's pixels) makes the firmware exit 1.
            timeout 300 "$QEMU" -M "$machine" -nographic -semihosting-config enable=on,target=native \
                -icount shift=0,align=off,sleep=off \
                -kernel "$CARGO_TARGET_DIR/$target/release/glisten-firmware" >"$log" 2>&1 || true
            row="$row | $(figures "$log")"
        done
        echo "$row |"
    done
done
