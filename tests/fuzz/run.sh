#!/usr/bin/env bash
# Builds the libFuzzer harness with clang and runs it, seeded with the golden scripts.
# usage: tests/fuzz/run.sh [SECONDS]   (default 600; JOBS=N sets the build's parallelism, default 2)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-600}
mkdir -p build-fuzz  # the configure log is written there before cmake creates it
cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DTESS_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo > build-fuzz/configure.log 2>&1 || \
  { cat build-fuzz/configure.log; exit 1; }
cmake --build build-fuzz -j"${JOBS:-2}" --target tess_fuzz
mkdir -p build-fuzz/corpus build-fuzz/artifacts
# Not the experiment cases: they plan demos and train policies, native work that the harness's
# step limit does not bound, so one seed alone (tiny_learns) outlasts the 10 s timeout.
find tests/golden -path tests/golden/experiments -prune -o -name '*.tess' -exec cp {} build-fuzz/corpus/ \;
./build-fuzz/tests/fuzz/tess_fuzz build-fuzz/corpus -max_total_time="$seconds" -timeout=10 \
  -rss_limit_mb=2048 -max_len=4096 -artifact_prefix=build-fuzz/artifacts/ -print_final_stats=1
