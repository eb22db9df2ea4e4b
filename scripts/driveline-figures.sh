#!/usr/bin/env bash
# Regenerates the driveline scene's figures and the numbers doc/driveline.md quotes.
# Usage: scripts/driveline-figures.sh [CLUNK_BINARY]   (default ./build/tools/clunk; run from the repository root)
set -euo pipefail
clunk=${1:-./build/tools/clunk}
scene=doc/scenes/driveline.toml
out=doc/figures/driveline
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$clunk" modes --scene "$scene" --at-start --slip damper
"$clunk" modes --scene "$scene" --at-start | sed -n "1,14p"
"$clunk" simulate --scene "$scene" --json >"$tmp/sim.json"
python3 - "$tmp/sim.json" <<'PY'
import json, sys, collections
j = json.load(open(sys.argv[1]))
ev = j["events"]
kind = lambda e: e["element"] + (" friction" if e.get("friction") else "")
print(f"{len(ev)} events; per element:", dict(collections.Counter(kind(e) for e in ev)))
first = {}
for e in ev:
    first.setdefault(kind(e), e)
for name, e in first.items():
    print(f"  first {name}: t = {e['t_s']:.6f} s  {e['from']} -> {e['to']}")
print("damper friction events:", [(round(e["t_s"], 4), e["from"], e["to"]) for e in ev if e.get("friction")][:12])
PY
"$clunk" simulate --scene "$scene" --set excitation.0.Tm=-20 --set excitation.0.dTm=170 --json >"$tmp/tipin.json"
python3 -c "import json,sys; ev=json.load(open(sys.argv[1]))['events']; print('tip-in:', len(ev), 'events, first', ev[0]['element'], ev[0]['t_s'])" "$tmp/tipin.json"
for e in gearbox final_drive diff; do "$clunk" map --scene "$scene" --element "$e" --threads 2 | sed -n '1,8p'; done
for e in gearbox final_drive; do
  "$clunk" phase --scene "$scene" --element "$e" --t0 0.15 --t1 0.45 --out "$tmp/phase_$e" >/dev/null
  cp "$tmp/phase_$e/phase.png" "$out/phase_$e.png"
  cp "$tmp/phase_$e/phase.svg" "$out/phase_$e.svg"
done
echo "figures in $out"
