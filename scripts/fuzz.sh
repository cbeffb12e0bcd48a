#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ in build-fuzz/ (clang, -fsanitize=fuzzer,address,undefined; only
# proto, common, the host's readers (lightcap::host_files, no Ceres), the scenario and edge.yaml readers and the
# targets: -DLIGHTCAP_FUZZ=ON with every LIGHTCAP_BUILD_* OFF), generates the wire decoders' seeds, and runs every
# target for a bounded time, two at a time, from its committed corpus (tests/fuzz/corpus/<target>) and dictionary
# (tests/fuzz/dict/<target>.dict). Exits non-zero on any crash, leak, undefined behaviour, timeout, memory blow-up
# or broken contract; the input that caused it is saved as build-fuzz/artifacts/<target>-crash-* (or -timeout-,
# -oom-). Installs what is missing first (scripts/deps.sh fuzz: clang-14, libclang-rt-14-dev = libFuzzer).
# docs/fuzzing.md.
# Usage: scripts/fuzz.sh [seconds per target [target...]]   (default 15 s, or $LIGHTCAP_FUZZ_SECONDS; all targets)
# Re-run one input: build-fuzz/fuzz/lightcap-fuzz-<target> build-fuzz/artifacts/<target>-crash-...
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-${LIGHTCAP_FUZZ_SECONDS:-15}}
shift || true
readers=(studio session truth captures blobs response handeye_points calibration lights probe_poses hand_eye
         radiometric serve_json control image blob_pixels scenario edge_config multiview)
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(envelope record_log "${readers[@]}")
jobs=${LIGHTCAP_FUZZ_JOBS:-2}

scripts/deps.sh fuzz
# Paths under the checkout hash relative in ccache, so a fresh clone elsewhere (CI) reuses the cache.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"  # see scripts/build.sh
t0=$SECONDS
# The libraries get coverage instrumentation and the sanitizers (fuzzer-no-link); the targets link libFuzzer.
sanitize="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS="$sanitize -Wno-unknown-warning-option" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DLIGHTCAP_FUZZ=ON -DLIGHTCAP_BUILD_EDGE=OFF -DLIGHTCAP_BUILD_HOST=OFF -DLIGHTCAP_BUILD_SIM=OFF \
  -DLIGHTCAP_BUILD_TESTS=OFF -DLIGHTCAP_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j "$jobs" --target lightcap-fuzz-seeds "${targets[@]/#/lightcap-fuzz-}"
echo "fuzz: build took $((SECONDS - t0)) s"
t1=$SECONDS

# The wire decoders' seeds are regenerated every run; what the fuzzers find interesting grows in build-fuzz/corpus.
rm -rf build-fuzz/seeds
build-fuzz/fuzz/lightcap-fuzz-seeds build-fuzz/seeds
mkdir -p build-fuzz/artifacts
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

# One target for `seconds`: -timeout per input (a hang), -rss_limit_mb (unbounded memory; also caps one malloc).
run_one() {
  local target=$1 seeds=build-fuzz/seeds/$1 dict=()
  [[ -d "$seeds" ]] || seeds=tests/fuzz/corpus/$target
  [[ -f "tests/fuzz/dict/$target.dict" ]] && dict=(-dict="tests/fuzz/dict/$target.dict")
  mkdir -p "build-fuzz/corpus/$target"
  local status=0
  build-fuzz/fuzz/lightcap-fuzz-"$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 "${dict[@]}" -artifact_prefix="build-fuzz/artifacts/$target-" \
    "build-fuzz/corpus/$target" "$seeds" >"build-fuzz/$target.log" 2>&1 || status=$?
  echo "$status" >"build-fuzz/$target.rc"
}

report() {
  local target=$1 log=build-fuzz/$1.log
  if [[ $2 -ne 0 ]]; then
    grep -E "fuzz check failed|ERROR: |SUMMARY: |runtime error|Test unit written" "$log" >&2 || tail -n 40 "$log" >&2
    echo "fuzz: $target FAILED (full output: $log)" >&2
    return 1
  fi
  local runs rate corpus
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  corpus=$(find "build-fuzz/corpus/$target" -type f | wc -l)
  echo "fuzz: $target ok: ${runs:-?} runs, ${rate:-?} exec/s, corpus $corpus inputs"
}

echo "fuzz: ${#targets[@]} targets, ${seconds} s each, $jobs at a time"
failed=0
for target in "${targets[@]}"; do
  rm -f "build-fuzz/$target.rc"
  while [[ $(jobs -rp | wc -l) -ge $jobs ]]; do wait -n || true; done
  run_one "$target" &
done
wait
for target in "${targets[@]}"; do
  report "$target" "$(cat "build-fuzz/$target.rc" 2>/dev/null || echo 1)" || failed=1
done
echo "fuzz: runs took $((SECONDS - t1)) s; done in $((SECONDS - t0)) s"
exit "$failed"
