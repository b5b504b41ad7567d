#!/usr/bin/env bash
# Runs every fuzz target of glisten-fuzz for a bounded time and fails on any
# crash (a panic, an overflow, a pixel out of bounds or written twice, a
# counter that does not add up, a converted mesh that does not compile or
# renders differently). Targets are built in the dev profile, so overflow
# checks are on. A failing input is saved in fuzz/crashes/ with the command
# that replays it.
#
#   bash fuzz/run.sh                     # about 2 minutes: CI
#   FUZZ_SECONDS=600 bash fuzz/run.sh    # 10 minutes for each of obj and geometry
#   FUZZ_SEED=$RANDOM bash fuzz/run.sh   # other cases (the default seed is fixed)
#   cargo run -p glisten-fuzz -- obj --seconds 3600 --seed 42   # one target
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${FUZZ_SECONDS:-45}
seed=${FUZZ_SEED:-1}
start=$(date +%s)

cargo build --quiet -p glisten-fuzz -p glisten-fuzz-convert-check
fuzz=target/debug/glisten-fuzz

"$fuzz" obj --seconds "$seconds" --seed "$seed" --audit
"$fuzz" geometry --seconds "$seconds" --seed "$seed" --audit
# A sample of conversions, each compiled into fuzz/convert-check and
# rendered against the simulator: two rounds of four meshes.
"$fuzz" convert --seed "$seed"
"$fuzz" convert --seed "$((seed + 1))"

echo "fuzz: every target passed in $(($(date +%s) - start)) s"
