#!/usr/bin/env bash
# The seed corpora, made from the repository's own models: every .emtm file of examples/,
# stdlib/ and tests/, and every ```emtm block of the spec and the READMEs, into
# fuzz/seeds/<target>/ (generated, not committed; run again after the models change).
#
# The text targets take the models as they are. lsp_messages reads the bytes up to the first
# 0xFF as the document it opens and decodes the rest into editor messages, so each of its
# seeds is a model, 0xFF, and 64 bytes derived from the model (its SHA-256 twice over), which
# decode into a few requests at positions inside it.
set -euo pipefail
cd "$(dirname "$0")/.."

out=fuzz/seeds
rm -rf "$out"
models="$out/models"
mkdir -p "$models"

# Files named by their content's hash, as libFuzzer names corpus entries.
add() {
    local file=$1
    local name
    name=$(sha1sum "$file" | cut -c1-40)
    cp "$file" "$models/$name"
}

while IFS= read -r -d '' file; do
    add "$file"
done < <(find examples stdlib tests -name '*.emtm' -size -64k -print0)

# The examples of the documentation, one file per ```emtm block.
blocks=$(mktemp -d)
trap 'rm -rf "$blocks"' EXIT
for doc in spec/*.md README.md editors/README.md; do
    [ -f "$doc" ] || continue
    awk -v dir="$blocks" -v base="$(basename "$doc" .md)" '
        /^```emtm[[:space:]]*$/ { n++; file = sprintf("%s/%s-%03d", dir, base, n); inside = 1; next }
        /^```/ { inside = 0; next }
        inside { print > file }
    ' "$doc"
done
for file in "$blocks"/*; do
    [ -f "$file" ] && add "$file"
done

for target in parse_check fmt_roundtrip compile_eval; do
    mkdir -p "$out/$target"
    cp "$models"/* "$out/$target/"
done

# The bytes a hex string spells.
bytes() {
    # shellcheck disable=SC2059 # the format is the point: \xNN escapes
    printf "$(printf '%s' "$1" | sed 's/../\\x&/g')"
}

mkdir -p "$out/lsp_messages"
for file in "$models"/*; do
    name=$(basename "$file")
    {
        cat "$file"
        printf '\xff'
        bytes "$(sha256sum "$file" | cut -c1-64)"
        bytes "$(sha256sum "$file" | cut -c1-64 | sha256sum | cut -c1-64)"
    } > "$out/lsp_messages/$name"
done
rm -rf "$models"

echo "seeds: $(ls "$out/parse_check" | wc -l) models in $out/<target>/"
