#!/usr/bin/env bash
# Fuzz the compiler, the formatter and the language server, one target after the other, on the
# stable toolchain: `fuzz/run.sh [SECONDS] [TARGET...]` runs each TARGET (default: all) for
# SECONDS (default 600), starting from the corpus of earlier runs (fuzz/work/TARGET, where new
# inputs go) and the seeds made from the repository's models (seed.sh). A crash,
# a timeout or running out of memory stops the run with the input in fuzz/artifacts/TARGET and
# a non-zero exit. Installs cargo-fuzz (the pinned version) if it is missing.
#
# Environment: FUZZ_TIMEOUT (seconds one input may take, default 20), FUZZ_RSS_MB (memory
# limit, default 2048), FUZZ_MAX_LEN (longest input, default 4096), FUZZ_ARGS (more libFuzzer
# flags).
set -euo pipefail
cd "$(dirname "$0")/.."

CARGO_FUZZ_VERSION=0.13.2
seconds=${1:-600}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    targets=(parse_check fmt_roundtrip compile_eval lsp_messages)
fi

if ! cargo fuzz --version 2>/dev/null | grep -q "$CARGO_FUZZ_VERSION"; then
    echo "installing cargo-fuzz $CARGO_FUZZ_VERSION" >&2
    cargo install cargo-fuzz --locked --version "$CARGO_FUZZ_VERSION"
fi

bash fuzz/seed.sh

# `-s none`: no sanitizer, so that no -Z flag and no nightly toolchain is needed. Rust's own
# checks (bounds, overflow with the debug assertions cargo-fuzz turns on) find the bugs.
build=(-s none)
cargo fuzz build "${build[@]}"

for target in "${targets[@]}"; do
    mkdir -p "fuzz/work/$target"
    echo "=== fuzzing $target for ${seconds}s" >&2
    # shellcheck disable=SC2086 # FUZZ_ARGS is a list of flags
    cargo fuzz run "${build[@]}" "$target" \
        "fuzz/work/$target" "fuzz/seeds/$target" -- \
        -dict=fuzz/emtm.dict \
        -max_total_time="$seconds" \
        -timeout="${FUZZ_TIMEOUT:-20}" \
        -rss_limit_mb="${FUZZ_RSS_MB:-2048}" \
        -max_len="${FUZZ_MAX_LEN:-4096}" \
        -print_final_stats=1 \
        ${FUZZ_ARGS:-}
done
