#!/usr/bin/env bash
# Runs one libFuzzer harness of the fuzz preset (docs/testing.md) with the project's settings:
#   scripts/fuzz.sh NAME [libFuzzer flags...]     e.g. scripts/fuzz.sh fuzz_npy -max_total_time=30
# Inputs found go to build/fuzz/work/NAME/corpus (the committed seeds in fuzz/corpus/NAME are only
# read), crashing inputs to build/fuzz/work/NAME/artifacts/. Exits non-zero on any crash, leak,
# sanitizer report, timeout or memory limit; flags given later override the defaults here.
set -euo pipefail
cd "$(dirname "$0")/.."
name=${1:?usage: scripts/fuzz.sh NAME [libFuzzer flags...]}
shift
build=${FUZZ_BUILD:-build/fuzz}
work=$build/work/$name
mkdir -p "$work/corpus" "$work/artifacts"
flags=(-rss_limit_mb=2048 -timeout=10 -print_final_stats=1 -artifact_prefix="$work/artifacts/")
[ -f "fuzz/$name.dict" ] && flags+=(-dict="fuzz/$name.dict")
# The CLI prints help or an error line for nearly every input.
[ "$name" = fuzz_cli ] && flags+=(-close_fd_mask=3)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:check_initialization_order=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=fuzz/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
exec "$build/fuzz/$name" "${flags[@]}" "$@" "$work/corpus" "fuzz/corpus/$name"
