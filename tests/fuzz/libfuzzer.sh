#!/usr/bin/env bash
# tests/fuzz/libfuzzer.sh [SECONDS] - run every target under libFuzzer
# (clang -fsanitize=fuzzer,address,undefined) for SECONDS each (default 60).
# New inputs go to build/fuzz/corpus_NAME (the committed corpus under
# tests/fuzz/corpus/NAME is read, never written); crashes to build/fuzz/.
# `make test` runs the same targets through the plain-C driver instead
# (tests/fuzz/fuzz_main.h), so CI needs no libFuzzer.
set -euo pipefail # a crash (nonzero exit) fails the script through the pipe to tail
cd "$(dirname "$0")/../.."
S=${1:-60}
CLANG=${CLANG:-clang}
B=build/fuzz
mkdir -p "$B"
FLAGS="-g -O1 -fsanitize=address,undefined -fno-sanitize-recover=undefined -I."
$CLANG -std=c99 $FLAGS -fsanitize=fuzzer-no-link -c tests/mft_impl.c -o "$B/impl_fuzz.o"
for t in cal drivers; do
    $CLANG -std=c99 $FLAGS -fsanitize=fuzzer "tests/fuzz/fuzz_$t.c" "$B/impl_fuzz.o" -o "$B/fuzz_$t" -lm
    mkdir -p "$B/corpus_$t"
    MFT_FUZZ_TMP="$B/fuzz_load_$t.tmp" "$B/fuzz_$t" -max_total_time="$S" -timeout=20 -rss_limit_mb=2048 \
        -artifact_prefix="$B/crash_$t-" "$B/corpus_$t" "tests/fuzz/corpus/$t" 2>&1 | tail -n 3
done
