#!/usr/bin/env bash
# Regenerates the friction study of doc/friction.md: the first impact of the driveline's gearbox lash against
# the clutch damper's friction T_f, 0 to 250 N m in steps of 5 (clunk study friction), and its figure.
# Usage: scripts/friction-figures.sh [CLUNK_BINARY]   (default ./build/tools/clunk; run from the repository root)
set -euo pipefail
clunk=${1:-./build/tools/clunk}
out=doc/figures/friction
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$clunk" study friction --scene doc/scenes/driveline.toml --element damper --friction 0:250:51 --threads 2 --out "$tmp/study"
cp "$tmp/study/friction.png" "$tmp/study/friction.svg" "$tmp/study/friction.csv" "$out/"
echo "figure and table in $out"
