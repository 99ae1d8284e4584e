#!/usr/bin/env bash
# Builds scripts/embree/occluded.c against Debian's libembree-dev (apt-get install -y
# libembree-dev) and times Embree on rays written by `penumbra bench reference --rays-out`.
# Usage: scripts/embree/run.sh RAYS.f32 [repeats]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${TMPDIR:-/tmp}/penumbra-embree-occluded"
if [ ! -f /usr/include/embree3/rtcore.h ]; then
  echo "embree: /usr/include/embree3/rtcore.h not found; install it with: apt-get install -y libembree-dev" >&2
  exit 1
fi
gcc -O3 -march=native -fopenmp -o "$out" "$here/occluded.c" -lembree3 -lm
exec "$out" "$@"
