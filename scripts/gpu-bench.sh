#!/usr/bin/env bash
# The whole bench, headless, on a machine with a real GPU (Vulkan), written to
# docs/bench/<gpu-name>.json (bench frames: every technique at 1280×720 and the four sweeps),
# docs/bench/<gpu-name>-reference.json (bench reference: CPU and GPU rays per second),
# docs/bench/<gpu-name>-volumes.json (bench volumes), docs/bench/<gpu-name>-many-occluders.json
# (partitioned-shadow-volumes, shadow-volumes, shadow-map on many-occluders) and the sweep plots in
# docs/bench/<gpu-name>/<variable>.svg.
#
#   scripts/gpu-bench.sh                 # on the GPU machine, from anywhere in the repository
#   FRAMES=10 TECHNIQUES=none,pcf scripts/gpu-bench.sh      # shorter
#   ALLOW_SOFTWARE=1 scripts/gpu-bench.sh                  # run on lavapipe/llvmpipe anyway
#
# It refuses a software adapter (llvmpipe, lavapipe, SwiftShader) unless ALLOW_SOFTWARE=1: its
# figures would be filed under the CPU's rasteriser, not a GPU. Needs cargo (it builds the
# release binary first) and a Vulkan driver; nothing leaves the machine.
set -euo pipefail
cd "$(dirname "$0")/.."
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}"
FRAMES="${FRAMES:-30}"
TECHNIQUES="${TECHNIQUES:-all}"
SCENE="${SCENE:-default}"

cargo build --release -p penumbra
bin=target/release/penumbra
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# Which adapter wgpu picks, from a one-technique probe run.
"$bin" bench frames --scene "$SCENE" --technique none --frames 2 --warmup 1 \
  --width 320 --height 180 --json "$tmp/probe.json" >/dev/null
adapter="$(sed -n 's/^ *"adapter": "\(.*\)",\{0,1\}$/\1/p' "$tmp/probe.json" | head -1)"
echo "gpu-bench: adapter: $adapter (WGPU_BACKEND=$WGPU_BACKEND)"
case "$adapter" in
  *llvmpipe* | *lavapipe* | *SwiftShader* | *swiftshader* | "")
    if [ "${ALLOW_SOFTWARE:-0}" != 1 ]; then
      echo "gpu-bench: '$adapter' is a software rasteriser, not a GPU; set ALLOW_SOFTWARE=1 to run anyway" >&2
      exit 1
    fi
    ;;
esac
slug="$(printf '%s' "$adapter" | tr '[:upper:]' '[:lower:]' | sed 's/[^a-z0-9]\{1,\}/-/g; s/^-//; s/-$//')"
out=docs/bench
mkdir -p "$out/$slug"

"$bin" bench frames --scene "$SCENE" --technique "$TECHNIQUES" --frames "$FRAMES" \
  --sweep-resolution --sweep-map-size --sweep-lights --sweep-triangles \
  --json "$tmp/frames.json" --plots "$out/$slug"
# Many occluders: partitioned shadow volumes beside the stencil volumes and one map.
"$bin" bench frames --scene many-occluders \
  --technique partitioned-shadow-volumes,shadow-volumes,shadow-map --frames "$FRAMES" \
  --json "$tmp/many.json"
"$bin" bench reference --json "$tmp/reference.json"
"$bin" bench volumes --json "$tmp/volumes.json"

mv "$tmp/frames.json" "$out/$slug.json"
mv "$tmp/many.json" "$out/$slug-many-occluders.json"
mv "$tmp/reference.json" "$out/$slug-reference.json"
mv "$tmp/volumes.json" "$out/$slug-volumes.json"
echo "gpu-bench: wrote $out/$slug.json, $out/$slug-reference.json, $out/$slug-volumes.json and $out/$slug/*.svg"
echo "gpu-bench: commit them and add the table to docs/BENCHMARKS.md (penumbra report --bench $out/$slug.json draws it)"
