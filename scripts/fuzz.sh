#!/usr/bin/env bash
# Runs every fuzz target (fuzz/fuzz_targets: toml_scene, obj, gltf, halfedge, set_params, and
# score's readers npy, png, depth, and the glTF export's round trip gltf_export) with libFuzzer
# (the nightly toolchain), and prints executions, coverage and findings per target.
#
#   scripts/fuzz.sh [TARGET ...]                   CI's run: a fixed seed and a fixed count
#   SECONDS_EACH=1800 scripts/fuzz.sh [TARGET ...] an open-ended campaign: 30 minutes each,
#                                                  a seed from the clock
#
# CI's run is reproducible: each target starts from the committed corpus (fuzz/corpus/<target>,
# rebuilt by scripts/fuzz-corpus.py), its findings (crates/*/tests/fuzz-regressions/<target>)
# and cuts of ../shared/models, copied into a scratch folder so that the committed one never
# changes, with `-seed=$SEED` (1) and `-runs` from fuzz/runs.txt (per target: at least what
# 30 s gave on a 2-core machine): two runs print the same executions, coverage and findings.
# A campaign ends on time instead, from a seed it prints; what it finds is minimised
# (`fuzz/target/x86_64-unknown-linux-gnu/release/<target> -minimize_crash=1 -runs=10000 <file>`)
# and committed under crates/*/tests/fuzz-regressions/<target>/ with a test.
#
# The targets build once, in one cargo invocation, with the instrumentation cargo-fuzz gives
# (`cargo fuzz build`: sancov, trace-compares, `--cfg fuzzing`, debug assertions and overflow
# checks), so cargo-fuzz itself is not needed. Each input gets at most 1 s (-timeout=1) and
# 2 GB (-rss_limit_mb=2048): a hang or a memory blow-up is a failure like a panic. Findings go
# to fuzz/artifacts/<target>/. Exits 1 when a target found something or the targets do not
# build, 2 when the nightly toolchain is missing.
set -uo pipefail
cd "$(dirname "$0")/.."
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(toml_scene obj gltf halfedge set_params npy png depth gltf_export)
seed="${SEED:-1}"
campaign="${SECONDS_EACH:-}"
if [ -n "$campaign" ] && [ -z "${SEED:-}" ]; then
  seed=$(date +%s)
fi
triple=x86_64-unknown-linux-gnu

if ! cargo +nightly --version >/dev/null 2>&1; then
  echo "fuzz: needs the nightly toolchain: rustup toolchain install nightly" >&2
  exit 2
fi

# cargo-fuzz's flags for `cargo fuzz build -s none` (cargo-fuzz 0.13, src/project.rs), less
# its `-Ccodegen-units=1`: fuzz/Cargo.toml's release profile says one unit for every crate
# but the GPU crates (one unit made penumbra-render, wgpu and naga most of a 6-minute build).
flags="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4"
flags+=" -Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table"
flags+=" -Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing"
flags+=" -Cllvm-args=-simplifycfg-branch-fold-threshold=0 -Cllvm-args=-sanitizer-coverage-stack-depth"
flags+=" -Cdebug-assertions"
build_start=$(date +%s)
if ! RUSTFLAGS="$flags" cargo +nightly build --manifest-path fuzz/Cargo.toml --target "$triple" \
  --release --config 'profile.release.debug="line-tables-only"' --bins >fuzz/build.log 2>&1; then
  tail -20 fuzz/build.log >&2
  echo "fuzz: the targets did not build (fuzz/build.log)" >&2
  exit 1
fi
echo "fuzz: targets built in $(($(date +%s) - build_start)) s"
bin_dir="fuzz/target/$triple/release"

# The scratch corpus: the committed one, the findings, the shared models' cuts.
scratch=fuzz/target/corpus
rm -rf "$scratch"
python3 scripts/fuzz-corpus.py --out "$scratch" --models-only || exit 1
for t in "${targets[@]}"; do
  mkdir -p "$scratch/$t"
  cp fuzz/corpus/"$t"/* "$scratch/$t/" 2>/dev/null
  for d in crates/*/tests/fuzz-regressions/"$t"; do
    [ -d "$d" ] && cp "$d"/* "$scratch/$t/"
  done
done

# Fixed randomness for the std library's HashMap keys (fuzz/fixed-random.c, preloaded) and no
# address-space randomisation (setarch -R): with either left random, one seed's two runs
# diverge (the maps' probing is instrumented code). And no corpus reloads on a timer.
cc -shared -fPIC -O2 -o fuzz/target/fixed-random.so fuzz/fixed-random.c || exit 1
if ! setarch -R true 2>/dev/null; then
  echo "fuzz: setarch -R (util-linux) cannot turn address randomisation off here" >&2
  exit 1
fi

# One target at a time: the figures of each would not depend on what ran beside it, but on
# this 2-core machine two at once took as long as one after the other.
failed=0
printf '%-12s %12s %8s %8s %8s %6s\n' target executions cov ft found secs
for t in "${targets[@]}"; do
  if [ -n "$campaign" ]; then
    limit=-max_total_time="$campaign"
  else
    runs=$(awk -v t="$t" '$1 == t { print $2 }' fuzz/runs.txt)
    [ -n "$runs" ] || { echo "fuzz: no run count for $t in fuzz/runs.txt" >&2; exit 1; }
    limit=-runs="$runs"
  fi
  mkdir -p "fuzz/artifacts/$t"
  before=$(ls "fuzz/artifacts/$t" | wc -l)
  log="fuzz/artifacts/$t.log"
  start=$(date +%s)
  LD_PRELOAD="$PWD/fuzz/target/fixed-random.so" setarch -R "$bin_dir/$t" "$scratch/$t" \
    -seed="$seed" "$limit" -reload=0 -timeout=1 -rss_limit_mb=2048 \
    -print_final_stats=1 -close_fd_mask=1 -artifact_prefix="fuzz/artifacts/$t/" >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  found=$(($(ls "fuzz/artifacts/$t" | wc -l) - before))
  printf '%-12s %12s %8s %8s %8s %6s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$found" \
    "$(($(date +%s) - start))"
  if [ "$rc" -ne 0 ] || [ "$found" -gt 0 ]; then
    failed=1
    echo "fuzz: $t failed (exit $rc); see $log and fuzz/artifacts/$t/" >&2
    grep -m3 -E 'panicked|ERROR|SUMMARY' "$log" >&2
  fi
done
echo "fuzz: seed $seed"
exit "$failed"
