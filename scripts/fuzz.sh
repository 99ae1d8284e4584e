#!/usr/bin/env bash
# Runs every fuzz target (fuzz/fuzz_targets: toml_scene, obj, gltf, halfedge, set_params, and
# score's readers npy, png, depth, and the glTF export's round trip gltf_export) for
# SECONDS each (default 60) with cargo fuzz (libFuzzer, nightly toolchain), from seed corpora
# that scripts/fuzz-corpus.py builds, and prints executions, coverage and crashes per target.
#
#   scripts/fuzz.sh [SECONDS] [TARGET ...]
#   RUNS=1000000 scripts/fuzz.sh 1800     # stop each at a million executions or 30 minutes
#
# Each input gets at most 1 s (-timeout=1) and 2 GB (-rss_limit_mb=2048): a hang or a memory
# blow-up is a failure like a panic. Findings are left in fuzz/artifacts/<target>/; minimise one
# with `cargo +nightly fuzz tmin -s none <target> <file>` and check it in under
# crates/*/tests/fuzz-regressions/. Exits 1 when any target found something, 2 when the
# toolchain is missing (the nightly toolchain and `cargo install cargo-fuzz`), 1 when
# the targets do not build.
set -uo pipefail
cd "$(dirname "$0")/.."
secs="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(toml_scene obj gltf halfedge set_params npy png depth gltf_export)
runs="${RUNS:--1}"

if ! cargo +nightly --version >/dev/null 2>&1; then
  echo "fuzz: needs the nightly toolchain: rustup toolchain install nightly" >&2
  exit 2
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "fuzz: needs cargo-fuzz: cargo install cargo-fuzz" >&2
  exit 2
fi
python3 scripts/fuzz-corpus.py || exit 1
# Safe Rust: no sanitizer (panics, hangs and memory are what is looked for), which builds and
# runs several times faster than ASan.
if ! (cd fuzz && cargo +nightly fuzz build -s none >build.log 2>&1); then
  tail -20 fuzz/build.log >&2
  echo "fuzz: the targets did not build (fuzz/build.log)" >&2
  exit 1
fi

failed=0
printf '%-12s %12s %8s %8s %8s\n' target executions cov ft found
for t in "${targets[@]}"; do
  mkdir -p "fuzz/artifacts/$t"
  before=$(ls "fuzz/artifacts/$t" | wc -l)
  log="fuzz/artifacts/$t.log"
  (cd fuzz && cargo +nightly fuzz run -s none "$t" "corpus/$t" -- \
    -max_total_time="$secs" -runs="$runs" -timeout=1 -rss_limit_mb=2048 \
    -print_final_stats=1 -close_fd_mask=1) >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  found=$(( $(ls "fuzz/artifacts/$t" | wc -l) - before ))
  printf '%-12s %12s %8s %8s %8s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$found"
  if [ "$rc" -ne 0 ] || [ "$found" -gt 0 ]; then
    failed=1
    echo "fuzz: $t failed (exit $rc); see $log and fuzz/artifacts/$t/" >&2
    grep -m3 -E 'panicked|ERROR|SUMMARY' "$log" >&2
  fi
done
exit "$failed"
