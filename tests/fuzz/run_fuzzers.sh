#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (build-fuzz/) and runs each for a
# bounded time: ULYSSE_FUZZ_SECONDS (default 30) per target. Exit non-zero
# when a fuzzer finds a crash (its reproducer stays in build-fuzz/fuzz-out/).
# CI (.ci/run) runs it after scripts/test with ULYSSE_FUZZ_SECONDS=60.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${ULYSSE_FUZZ_BUILD_DIR:-$root/build-fuzz}
seconds=${ULYSSE_FUZZ_SECONDS:-30}
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DULYSSE_FUZZ=ON -DULYSSE_BUILD_TESTS=OFF -DULYSSE_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target fuzz_cao_parser fuzz_image_decode fuzz_frame

out=$build/fuzz-out
mkdir -p "$out"
# Seed corpora: the built-in site models, a small PNG, and for frames one
# seed of each mode (structured: a frame of the cube's face; wire format: a
# tiny serialized Frame).
mkdir -p "$out/corpus/cao_parser" "$out/corpus/image_decode" "$out/corpus/frame"
for f in "$root"/data/sites/*/model.cao; do
  [[ -f "$f" ]] && cp "$f" "$out/corpus/cao_parser/$(basename "$(dirname "$f")").cao"
done
printf '\x00\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01\x00\x00\x00\x01\x08\x00\x00\x00\x00:~\x9bU\x00\x00\x00\nIDATx\x9cc`\x00\x00\x00\x02\x00\x01H\xaf\xa4q\x00\x00\x00\x00IEND\xaeB`\x82' \
  > "$out/corpus/image_decode/one_pixel.bin"
printf '\x01\x01' > "$out/corpus/frame/structured.bin"
printf '\x01\x61\x01\x00\x01\x00' > "$out/corpus/frame/structured_odometry.bin"
printf '\x00\x0a\x04fuzz\x10\x01' > "$out/corpus/frame/wire.bin"

status=0
for name in cao_parser image_decode frame; do
  echo "fuzz_$name: ${seconds}s"
  if ! (cd "$out" && "$build/tests/fuzz/fuzz_$name" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
          -print_final_stats=1 "$out/corpus/$name" > "$out/$name.log" 2>&1); then
    echo "fuzz_$name FAILED: see $out/$name.log"; status=1
  fi
  grep -E "^stat::number_of_executed_units|^stat::new_units_added" "$out/$name.log" || true
done
exit $status
