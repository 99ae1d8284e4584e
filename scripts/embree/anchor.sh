#!/usr/bin/env bash
# The reference's speed against Embree at its best, measured in one run: for each scene, the
# hard and area rays `penumbra bench reference` traces are written once, then three
# alternating runs of penumbra's bench and of scripts/embree/run.sh on those rays (both build
# qualities, every occlusion call), and the medians printed as a table.
# Usage: scripts/embree/anchor.sh [SCENE ...]   (default: examples/models.toml examples/bunny.toml)
# Needs a release build (target/release/penumbra) and Debian's libembree-dev.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=target/release/penumbra
[ -x "$bin" ] || { echo "anchor: build first: cargo build --release" >&2; exit 1; }
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=(examples/models.toml examples/bunny.toml)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
printf '%-22s %8s %8s | %10s %10s | %10s %10s | %s\n' scene rays arays "pen hard" "pen area" "emb hard" "emb area" "fastest Embree call (hard; area)"
for s in "${scenes[@]}"; do
  "$bin" bench reference --scene "$s" --rays-out "$tmp/h.f32" --area-rays-out "$tmp/a.f32" > /dev/null
  : > "$tmp/ph"; : > "$tmp/pa"; : > "$tmp/eh"; : > "$tmp/ea"
  for run in 1 2 3; do
    "$bin" bench reference --scene "$s" --json "$tmp/p.json" > /dev/null
    python3 -c "import json,sys; r=json.load(open('$tmp/p.json'))['rows'][0]; print(r['hard_mrays_per_s']); print(r['area_mrays_per_s'], file=sys.stderr)" >> "$tmp/ph" 2>> "$tmp/pa"
    scripts/embree/run.sh "$tmp/h.f32" 10 | tail -1 > "$tmp/eh.json"
    scripts/embree/run.sh "$tmp/a.f32" 5 | tail -1 > "$tmp/ea.json"
    python3 -c "import json; print(json.load(open('$tmp/eh.json'))['fastest']['mrays_per_s'])" >> "$tmp/eh"
    python3 -c "import json; print(json.load(open('$tmp/ea.json'))['fastest']['mrays_per_s'])" >> "$tmp/ea"
  done
  fh=$(python3 -c "import json; f=json.load(open('$tmp/eh.json'))['fastest']; print(f['build'], f['call'])")
  fa=$(python3 -c "import json; f=json.load(open('$tmp/ea.json'))['fastest']; print(f['build'], f['call'])")
  nh=$(python3 -c "import json; print(json.load(open('$tmp/h.f32.json'))['rays'])")
  na=$(python3 -c "import json; print(json.load(open('$tmp/a.f32.json'))['rays'])")
  printf '%-22s %8s %8s | %10s %10s | %10s %10s | %s; %s\n' "$(basename "$s")" "$nh" "$na" \
    "$(median < "$tmp/ph")" "$(median < "$tmp/pa")" "$(median < "$tmp/eh")" "$(median < "$tmp/ea")" "$fh" "$fa"
  echo "  runs: penumbra hard $(tr '\n' ' ' < "$tmp/ph")| area $(tr '\n' ' ' < "$tmp/pa")| embree hard $(tr '\n' ' ' < "$tmp/eh")| area $(tr '\n' ' ' < "$tmp/ea")"
done
