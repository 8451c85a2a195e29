#!/usr/bin/env bash
# Packages the VS Code extension as emtm-VERSION.vsix with @vscode/vsce (through npx), after
# installing its one dependency. The extension starts `emtm lsp` with the `emtm` found on
# PATH (or the `emtm.serverPath` setting), so the package holds no binary; this script says
# whether one is on PATH. Without npm, or without a reachable registry, it says so and exits
# 0: packaging is optional, the extension also runs from this folder.
# Usage: editors/vscode/package.sh [OUT_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out="${1:-$here}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

if ! command -v npm >/dev/null 2>&1 || ! command -v npx >/dev/null 2>&1; then
    echo "note: npm is not installed; not packaging the extension" >&2
    exit 0
fi
if ! timeout 30 npm ping >/dev/null 2>&1; then
    echo "note: the npm registry is unreachable; not packaging the extension" >&2
    exit 0
fi
if server="$(command -v emtm)"; then
    echo "the extension will start $server lsp" >&2
else
    echo "note: no emtm on PATH; install it (cargo install --path .) or set emtm.serverPath" >&2
fi

# Work on a copy, so that node_modules and the package never land in the source tree.
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp -r "$here"/. "$work"/
rm -f "$work"/package.sh "$work"/*.vsix
cd "$work"
npm install --omit=dev --no-audit --no-fund >/dev/null
version="$(node -p 'require("./package.json").version')"
npx --yes @vscode/vsce package --allow-missing-repository --skip-license \
    --out "$out/emtm-$version.vsix"
echo "wrote $out/emtm-$version.vsix" >&2
