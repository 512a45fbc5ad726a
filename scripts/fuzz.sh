#!/usr/bin/env bash
# Runs every libFuzzer harness of tests/fuzz for SECONDS each (default 60), one after another,
# from its seed corpus in tests/fuzz/corpus/<harness>/ (new coverage-increasing inputs go to
# build-fuzz/corpus/<harness>/, crash inputs to build-fuzz/findings/<harness>/). Builds them
# first with clang, ASan and UBSan (-DCOUETTE_FUZZ=ON). A finding: copy its input into the seed
# corpus, fix it, and the `fuzz` ctest replays it from then on.
# Needs Debian's clang-14 and libclang-rt-14-dev (libFuzzer and the sanitizer runtimes); not in
# scripts/install-deps.sh, since CI only replays the corpus (the `fuzz` ctest label, no clang).
#   scripts/fuzz.sh 600            # ten minutes per harness
#   HARNESSES="fuzz_scene" scripts/fuzz.sh 60
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=${FUZZ_BUILD_DIR:-build-fuzz}
harnesses=${HARNESSES:-"fuzz_scene fuzz_set fuzz_checkpoint fuzz_campaign"}
CC=clang CXX=clang++ cmake -S . -B "$build" -DCOUETTE_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null
# shellcheck disable=SC2086
cmake --build "$build" -j 2 --target $harnesses
status=0
for h in $harnesses; do
  mkdir -p "$build/corpus/$h" "$build/findings/$h"
  echo "== $h: $seconds s"
  # -timeout: an input that takes longer than 10 s is a hang; -rss_limit_mb: a bound on memory.
  nice "$build/tests/fuzz/$h" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -artifact_prefix="$build/findings/$h/" -print_final_stats=1 \
    "$build/corpus/$h" "tests/fuzz/corpus/$h" 2>&1 | tee "$build/$h.log" | grep -E "^#[0-9]+ +(DONE|INITED)|ERROR|SUMMARY|stat::" || true
  if ls "$build/findings/$h"/* > /dev/null 2>&1; then
    echo "$h: findings in $build/findings/$h"
    status=1
  fi
done
exit $status
