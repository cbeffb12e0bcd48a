#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ in build-fuzz/ (clang, -fsanitize=fuzzer,address,undefined; only
# proto, common and the fuzz targets: -DLIGHTCAP_FUZZ=ON with every LIGHTCAP_BUILD_* OFF), generates the seed
# corpora, and runs each target for a bounded time. Exits non-zero on any crash, leak, undefined behaviour or
# failed property; the input that caused it is saved as build-fuzz/artifacts/<target>-crash-*. Installs what is
# missing first (scripts/deps.sh fuzz: clang-14, libclang-rt-14-dev = libFuzzer). docs/wire.md "Fuzzing".
# Usage: scripts/fuzz.sh [seconds per target]   (default 60, or $LIGHTCAP_FUZZ_SECONDS)
# Re-run one input: build-fuzz/fuzz/lightcap-fuzz-<target> build-fuzz/artifacts/<target>-crash-...
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-${LIGHTCAP_FUZZ_SECONDS:-60}}
targets=(envelope record_log)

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
cmake --build build-fuzz -j "${LIGHTCAP_FUZZ_JOBS:-2}" --target lightcap-fuzz-seeds "${targets[@]/#/lightcap-fuzz-}"
echo "fuzz: build took $((SECONDS - t0)) s"

# Seeds are regenerated every run; the corpus (what the fuzzers found interesting) grows in build-fuzz/corpus.
rm -rf build-fuzz/seeds
build-fuzz/fuzz/lightcap-fuzz-seeds build-fuzz/seeds
mkdir -p build-fuzz/artifacts
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
for target in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus/$target"
  log="build-fuzz/$target.log"
  echo "fuzz: $target for ${seconds} s"
  if ! build-fuzz/fuzz/lightcap-fuzz-"$target" -max_total_time="$seconds" -timeout=10 -print_final_stats=1 \
      -artifact_prefix="build-fuzz/artifacts/$target-" "build-fuzz/corpus/$target" "build-fuzz/seeds/$target" \
      >"$log" 2>&1; then
    grep -E "fuzz check failed|ERROR: |SUMMARY: |runtime error|Test unit written" "$log" >&2 || tail -n 40 "$log" >&2
    echo "fuzz: $target FAILED (full output: $log)" >&2
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  corpus=$(find "build-fuzz/corpus/$target" -type f | wc -l)
  echo "fuzz: $target ok: ${runs:-?} runs, ${rate:-?} exec/s, corpus $corpus inputs"
done
echo "fuzz: done in $((SECONDS - t0)) s"
