#!/usr/bin/env bash
# three.js on penumbra's scoreboard: each scene exported as glTF (`penumbra export`), rendered
# by three.js (peers/threejs: WebGLRenderer in Debian's chromium through puppeteer-core, WebGL
# on SwiftShader) with every shadow-map type it has at 512² (as shipped) and 2048² (penumbra's
# map size), one light at a time; then scored with `penumbra score` beside penumbra's own
# techniques of the same family (shadow-map, cube-shadow-map, pcf, vsm at 512² and at their
# defaults, and at 2048²), all on the pixels where three.js's surface aligns with penumbra's. Writes
# docs/peers/threejs-<scene>.json and the heat maps under docs/peers/<scene>/.
#
#   scripts/peers.sh [SCENE ...]     default: default room examples/models.toml
#                                    examples/lone-spot.toml pillars
#   OUT=docs/peers scripts/peers.sh   where the JSON and heat maps go
#
# Needs node, npm and chromium (`apt-get install -y chromium nodejs npm`); installs the pinned
# npm packages (peers/threejs/package-lock.json) on first use. Scratch files: target/peers/.
set -euo pipefail
cd "$(dirname "$0")/.."
scenes=("$@")
[ ${#scenes[@]} -eq 0 ] && scenes=(default room examples/models.toml examples/lone-spot.toml pillars)
out="${OUT:-docs/peers}"
W=640
H=360
bin=target/release/penumbra
[ -x "$bin" ] || cargo build --release -q
for tool in node npm chromium; do
  command -v "$tool" >/dev/null || { echo "peers: needs $tool (apt-get install -y chromium nodejs npm)" >&2; exit 2; }
done
if [ ! -d peers/threejs/node_modules/three ]; then
  (cd peers/threejs && npm ci --no-audit --no-fund --loglevel=error)
fi
mkdir -p "$out"

for scene in "${scenes[@]}"; do
  name=$(basename "$scene" .toml)
  work="target/peers/$name"
  rm -rf "$work"
  mkdir -p "$work"
  echo "peers: $name"
  "$bin" export --scene "$scene" --out "$work/scene.glb" --camera-json "$work/camera.json" --width $W --height $H
  # The room's light sits exactly under the ceiling's centre vertex, where SwiftShader's
  # clipping puts a false ring of shadow into three's shadow pass (peers/threejs/README.md):
  # a 2 mm offset of three's light keeps it out (penumbra's truth is traced at the light).
  offset=()
  [ "$name" = room ] && offset=(--light-offset 0.0013,0,0.0017)
  node peers/threejs/render.mjs --glb "$work/scene.glb" --camera "$work/camera.json" \
    --out "$work/three" --types basic,pcf,vsm --map-sizes 512,2048 "${offset[@]}" >"$work/three.log"
  lights=$(python3 -c 'import json, sys; print(max(r["light"] for r in json.load(open(sys.argv[1]))["runs"]) + 1)' "$work/three/meta.json")
  # penumbra's own family at 512² and at its defaults, dumped for `score`.
  "$bin" render --scene "$work/scene.glb" --technique shadow-map,cube-shadow-map,pcf,vsm --width $W --height $H \
    --set map_size=512 --out "$work/pen-512.png" --dump "$work/pen-512" >/dev/null
  "$bin" render --scene "$work/scene.glb" --technique shadow-map,cube-shadow-map,pcf,vsm --width $W --height $H \
    --out "$work/pen-default.png" --dump "$work/pen-default" >/dev/null
  # and at 2048² (per cube face), three.js's larger size: issue 28's acceptance compares there.
  "$bin" render --scene "$work/scene.glb" --technique shadow-map,cube-shadow-map,pcf,vsm --width $W --height $H \
    --set map_size=2048 --out "$work/pen-2048.png" --dump "$work/pen-2048" >/dev/null
  # Scores: three.js's runs (one visibility file per light), penumbra's (one file, a channel
  # per light); every one on three.js's positions, so on the same aligned pixels.
  for run in "$work"/three/*-*/; do
    run=$(basename "$run")
    type=${run%-*}
    size=${run#*-}
    files=()
    for ((l = 0; l < lights; l++)); do
      [ -f "$work/three/$run/light$l/visibility.npy" ] && files+=(--visibility "$work/three/$run/light$l/visibility.npy")
    done
    [ ${#files[@]} -eq $((2 * lights)) ] || continue # a type three.js lacks for one of the lights
    ref=()
    [ "$type" = basic ] && ref=(--reference hard)
    "$bin" score --scene "$work/scene.glb" --width $W --height $H "${files[@]}" \
      --positions "$work/three/position.npy" "${ref[@]}" --name "three.js-$type" \
      --meta three=0.187.0 --meta type="$type" --meta map_size="$size" \
      --json "$work/score-three-$run.json" --out-dir "$work/heat-three-$run" >/dev/null
  done
  for cfg in 512 default 2048; do
    for t in shadow-map cube-shadow-map pcf vsm; do
      ref=()
      case $t in shadow-map | cube-shadow-map) ref=(--reference hard) ;; esac
      "$bin" score --scene "$work/scene.glb" --width $W --height $H \
        --visibility "$work/pen-$cfg/$t/visibility.npy" --positions "$work/three/position.npy" \
        "${ref[@]}" --name "penumbra-$t" --meta technique="$t" --meta map_size="$cfg" \
        --json "$work/score-pen-$t-$cfg.json" --out-dir "$work/heat-pen-$t-$cfg" >/dev/null
    done
  done
  python3 scripts/peers-table.py "$work" "$name" "$out"
done
