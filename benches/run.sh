#!/usr/bin/env bash
# Regenerates BENCHMARKS.md: op counts, instruction counts (callgrind through
# gungraun) and times (criterion, with the euc peer renderer). One command,
# from anywhere in the repository:
#
#     bash benches/run.sh
#
# Installs what it needs when missing: valgrind (apt) and gungraun-runner at
# exactly the version of the gungraun library in Cargo.lock (cargo install;
# a mismatched runner refuses to run). Takes a few minutes on 2 cores, plus
# the one-time build of the runner. Exits non-zero if the op-count check
# fails (BENCHMARKS.md is still written, listing the failures). Also
# rewrites README.md's benchmark section (between its markers), which quotes
# the headline.
#
# The benchmarks and their crates (criterion, gungraun, euc, serde_json) sit
# behind the root package's `bench` feature, so `cargo test --workspace`
# never builds them; every cargo command here passes `--features bench`.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never
BENCH_STARTED=$(date +%s)
BENCH_LOAD=$(cut -d' ' -f1-3 /proc/loadavg)
export BENCH_STARTED BENCH_LOAD
target=${CARGO_TARGET_DIR:-$PWD/target}

step() { printf '\n== %s\n' "$*"; }

if ! command -v valgrind >/dev/null; then
    step "installing valgrind"
    apt-get update -q && apt-get install -y -q valgrind
fi

version=$(sed -n '/^name = "gungraun"$/{n;s/^version = "\(.*\)"$/\1/p;}' Cargo.lock)
if [ -z "$version" ]; then
    echo "gungraun is not in Cargo.lock" >&2
    exit 1
fi
if [ "$(gungraun-runner --version 2>/dev/null || true)" != "gungraun-runner $version" ]; then
    step "installing gungraun-runner $version"
    cargo install gungraun-runner --version "$version" --locked
fi

step "build"
cargo bench --features bench --no-run

# Old results must not stand in for a benchmark that failed to run.
rm -rf "$target/gungraun/glisten-tests/instructions" "$target/criterion/teapot"

step "instruction counts (callgrind)"
cargo bench --features bench --bench instructions -- --save-summary=json

# Five short passes over all the time benchmarks, saved as criterion
# baselines pass1..5: the report takes each benchmark's fastest pass, so a
# burst of load from other work spoils one pass of a benchmark, not its row.
for pass in 1 2 3 4 5; do
    step "time (criterion), pass $pass of 5"
    cargo bench --features bench --bench time -- --save-baseline "pass$pass" --warm-up-time 1 --measurement-time 2
done

step "op counts, check, and BENCHMARKS.md"
status=0
cargo bench --features bench --bench ops -- --report "$PWD/BENCHMARKS.md" \
    --readme "$PWD/README.md" || status=$?

elapsed=$(($(date +%s) - BENCH_STARTED))
step "done in $((elapsed / 60)) min $((elapsed % 60)) s"
exit "$status"
