#!/usr/bin/env bash
# Builds the table-file loader fuzzer with clang++ (libFuzzer, ASan, UBSan) and runs it for a
# bounded time. Usage: tests/fuzz/run.sh [SECONDS]   (default 60)
# Build and working corpus go to $QRECOVER_FUZZ_DIR (default: <repo>/build-fuzz); the seed
# corpus in tests/fuzz/corpus is only read. Exits non-zero on any finding; the input that
# triggered it is saved as $QRECOVER_FUZZ_DIR/crash-* (replay it with the fuzzer binary).
set -euo pipefail

seconds="${1:-60}"
case "$seconds" in
  '' | *[!0-9]*) echo "run.sh: SECONDS must be a whole number, got '$seconds'" >&2; exit 2 ;;
esac
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${QRECOVER_FUZZ_DIR:-$root/build-fuzz}"
cxx="${QRECOVER_FUZZ_CXX:-clang++}"
mkdir -p "$out/corpus"

eigen_flags="$(pkg-config --cflags eigen3 2>/dev/null || echo -I/usr/include/eigen3)"
echo "run.sh: building $out/fuzz_table_loader with $cxx"
# shellcheck disable=SC2086  # eigen_flags is a list of flags
"$cxx" -std=c++17 -g -O1 -fno-omit-frame-pointer \
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
  -Wall -Wextra -Wpedantic -Werror \
  -I"$root/include" $eigen_flags \
  "$here/fuzz_table_loader.cpp" -lfmt -o "$out/fuzz_table_loader"

cp -n "$here"/corpus/* "$out/corpus/" 2>/dev/null || true
echo "run.sh: fuzzing for ${seconds}s (seed corpus: $(ls "$here/corpus" | wc -l) files)"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
"$out/fuzz_table_loader" \
  -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=16384 \
  -dict="$here/table.dict" -artifact_prefix="$out/" -print_final_stats=1 \
  "$out/corpus" "$here/corpus"
echo "run.sh: no finding in ${seconds}s"
