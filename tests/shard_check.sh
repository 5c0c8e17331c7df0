#!/usr/bin/env bash
# tests/shard_check.sh - `make shard-check`: the reading table's 192 cells
# (--main-only, ~10 s CPU per pass) once in one run and once as K shards
# merged; the two outputs must be byte-identical. Not part of `make test`
# (it runs the study twice); CI-able: exits nonzero on any difference.
# Environment: CC, BUILD, K (default 3).
set -eu
CC=${CC:-gcc}
B=${BUILD:-build}/shard_check
K=${K:-3}
mkdir -p "$B"
$CC -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror -I. examples/reading_table.c -o "$B/reading_table" -lm
"$B/reading_table" --main-only "$B/one.md" "$B/one_counts.md" > "$B/one.log"
shards=()
for k in $(seq 1 "$K"); do
    "$B/reading_table" --main-only --shard "$k/$K" "$B/shard_$k.txt" > /dev/null
    shards+=("$B/shard_$k.txt")
done
"$B/reading_table" --merge "$B/merged.md" "$B/merged_counts.md" "${shards[@]}" > "$B/merged.log"
cmp "$B/one.md" "$B/merged.md"
cmp "$B/one_counts.md" "$B/merged_counts.md"
echo "shard check: $K shards merged = one run, byte for byte ($B/merged.md)"
