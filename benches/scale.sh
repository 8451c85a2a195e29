#!/usr/bin/env bash
# Time and peak memory of the release binary on the generated scaling inputs.
#
#   bash benches/scale.sh [DIR] [FILTER]
#
# Builds the release binary and the `scale` bench, has the bench write every input class at
# two or three sizes to DIR (default: a temporary directory), then runs `emtm check` on each
# (and `emtm compile` on the link chains) under `/usr/bin/time -v`, with the address space
# capped at 8 GiB and the time at 300 s so that a runaway case fails instead of taking the
# machine. Prints one line per run: exit status (1 where the input is meant to draw a
# diagnostic), wall seconds, peak resident memory in MiB, and the first error's code.
# FILTER keeps the files whose name contains it.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-$(mktemp -d)}
filter=${2:-}
cargo build --release --quiet --bin emtm --bench scale
bench=$(ls -t target/release/deps/scale-* | grep -v '\.d$' | head -1)
"$bench" --write "$dir"
run() {
    local what=$1 file=$2
    local log out
    log=$(mktemp)
    out=$(mktemp)
    local status=0
    (ulimit -v $((8 * 1024 * 1024)); timeout 300 /usr/bin/time -v target/release/emtm "$what" --color never "$file") \
        >/dev/null 2>"$log" || status=$?
    local wall rss code
    wall=$(grep 'Elapsed (wall clock)' "$log" | awk '{print $NF}')
    rss=$(grep 'Maximum resident set size' "$log" | awk '{printf "%.0f", $NF / 1024}')
    code=$(grep -o -m1 '^error\[[a-z-]*\]' "$log" || true)
    printf '%-8s %-24s exit %-3s %10s s %6s MiB  %s\n' "$what" "$(basename "$file")" "$status" "$wall" "$rss" "$code"
    rm -f "$log" "$out"
}
for file in $(ls "$dir"/*.emtm | sort -V); do
    [[ -n $filter && $(basename "$file") != *$filter* ]] && continue
    run check "$file"
    case $(basename "$file") in
        link_chain_*) run compile "$file" ;;
    esac
done
