#!/bin/bash
# The reading table and the S11 transitions of a git revision (default
# HEAD~1) against the working tree, run at the same time on the same machine:
# CPU seconds of each and their ratio, and whether the outputs are the same
# bytes (table, counts, per-cell lines; transitions CSV, DOT, SVG).
#   bash bench/reading_side_by_side.sh [rev] [--main-only]
# Builds and writes under $BUILD/side (default build/side); a few CPU minutes.
set -u
REV=${1:-HEAD~1}
MAIN=${2:-}
BUILD=${BUILD:-build}
D=$BUILD/side
CC=${CC:-gcc}
CFLAGS="-std=c99 -O2 -I."
rm -rf "$D" && mkdir -p "$D/src" "$D/b" "$D/a" || exit 1
git archive "$REV" | tar -x -C "$D/src" || { echo "cannot read revision $REV"; exit 1; }
for who in b a; do
    src=.; [[ $who == b ]] && src=$D/src
    (cd "$src" && $CC $CFLAGS examples/reading_table.c -o "$OLDPWD/$D/$who/rt" -lm &&
        $CC $CFLAGS examples/s11_transitions.c -o "$OLDPWD/$D/$who/tr" -lm) || { echo "build failed ($who)"; exit 1; }
done
cpu() { /usr/bin/time -f "%U %S" -o "$1" "${@:2}"; }
for who in b a; do
    cpu "$D/$who/rt.cpu" "$D/$who/rt" --quiet $MAIN "$D/$who/table.md" "$D/$who/counts.md" > "$D/$who/rt.log" 2>&1 &
done
wait
for who in b a; do cpu "$D/$who/tr.cpu" "$D/$who/tr" --quiet "$D/$who" > "$D/$who/tr.log" 2>&1 & done
wait
sum() { awk '{printf "%.1f", $1 + $2}' "$1"; }
same() { cmp -s "$D/b/$1" "$D/a/$1" && echo same || echo DIFFERENT; }
lines() { grep -v -e " s CPU$" -e "table in " -e "^wrote " -e " in [0-9.]* s$" "$1"; }
rb=$(sum "$D/b/rt.cpu"); ra=$(sum "$D/a/rt.cpu"); tb=$(sum "$D/b/tr.cpu"); ta=$(sum "$D/a/tr.cpu")
echo "reading table: $REV $rb s CPU, working tree $ra s CPU (ratio $(awk -v b="$rb" -v a="$ra" 'BEGIN{printf "%.2f", b / a}'))"
echo "  table $(same table.md), counts $(same counts.md), cell lines $(cmp -s <(lines "$D/b/rt.log") <(lines "$D/a/rt.log") && echo same || echo DIFFERENT)"
echo "S11 transitions: $REV $tb s CPU, working tree $ta s CPU (ratio $(awk -v b="$tb" -v a="$ta" 'BEGIN{printf "%.2f", b / a}'))"
echo "  CSV $(same s11_transitions.csv), DOT $(same s11_mech.dot), SVG $(same s11_mech.svg), lines $(cmp -s <(lines "$D/b/tr.log") <(lines "$D/a/tr.log") && echo same || echo DIFFERENT)"
