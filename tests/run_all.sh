#!/usr/bin/env bash
# tests/run_all.sh - driven by `make test`. Builds and runs every tests/*.c
# (C99, strict warnings), then a C++ build, a clang build, sanitizer builds of
# the assembly and quasi-static tests, and the LAPACKE build of the solver
# test when /usr/include/lapacke.h exists. Sums the per-file
# "N passed, N failed" lines; a build failure or a test binary that dies
# without its final line counts as one failure. Exits nonzero on any failure.
set -u
CC=${CC:-gcc}
CXX=${CXX:-g++}
CLANG=${CLANG:-clang}
B=${BUILD:-build}
WARN="-Wall -Wextra -Wpedantic -Werror"
CFLAGS="-std=c99 -O2 $WARN -I."
mkdir -p "$B"
total_p=0
total_f=0
summary=()

note() { summary+=("$1"); }

# run NAME BINARY: run a test binary, parse its final line
run() {
    local name=$1 bin=$2 log="$B/$1.log" line p f rc t0 t1
    t0=$(date +%s.%N)
    "$bin" >"$log" 2>&1
    rc=$?
    t1=$(date +%s.%N)
    line=$(tail -n 1 "$log")
    if [[ $line =~ ^([0-9]+)\ passed,\ ([0-9]+)\ failed$ ]]; then
        p=${BASH_REMATCH[1]}; f=${BASH_REMATCH[2]}
        if [[ $rc -ne 0 && $f -eq 0 ]]; then f=1; fi
    else
        p=0; f=1
        echo "!! $name: no final 'N passed, N failed' line (exit $rc); see $log"
        tail -n 20 "$log"
    fi
    if [[ $f -ne 0 ]]; then grep -E "FAIL|error|runtime error|ERROR" "$log" | head -n 30; fi
    total_p=$((total_p + p)); total_f=$((total_f + f))
    note "$(printf '%-28s %6d passed, %3d failed  (%.1f s)' "$name" "$p" "$f" "$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b-a}')")"
}

# build NAME CMD...: one build, counted as a failure if it does not compile
build() {
    local name=$1; shift
    if ! "$@" >"$B/$name.build.log" 2>&1; then
        echo "!! build failed: $name"; cat "$B/$name.build.log"
        total_f=$((total_f + 1))
        note "$(printf '%-28s build FAILED' "$name")"
        return 1
    fi
    return 0
}

echo "== C99 ($CC) tests"
for src in tests/*.c; do
    name=$(basename "$src" .c)
    build "$name" $CC $CFLAGS "$src" -o "$B/$name" -lm && run "$name" "$B/$name"
done

echo "== C++ ($CXX -x c++) build of every test, run of test_laws"
for src in tests/*.c; do
    name=$(basename "$src" .c)
    build "cxx_$name" $CXX -x c++ -O1 -Wall -Wextra -Werror -I. "$src" -o "$B/cxx_$name" -lm || true
done
[[ -x $B/cxx_test_laws ]] && run "cxx_test_laws" "$B/cxx_test_laws"

if command -v "$CLANG" >/dev/null 2>&1; then
    echo "== clang -std=c99 strict build of every test (compile only)"
    for src in tests/*.c; do
        name=$(basename "$src" .c)
        build "clang_$name" $CLANG -std=c99 $WARN -I. -fsyntax-only "$src" || true
    done
fi

echo "== header-only builds: MFT_STATIC, and the examples as users build them"
printf '#define MFT_STATIC\n#define MFT_IMPLEMENTATION\n#include "mft.h"\nint main(void){return 0;}\n' > "$B/static_check.c"
build "static_check" $CC $CFLAGS "$B/static_check.c" -o "$B/static_check" -lm || true
for src in examples/*.c bench/*.c; do
    [[ -f $src ]] || continue
    name=$(basename "$src" .c)
    build "example_$name" $CC $CFLAGS "$src" -o "$B/ex_$name" -lm || true
done

echo "== sanitizers (-fsanitize=address,undefined)"
for name in test_assembly test_quasistatic; do
    [[ -f tests/$name.c ]] || continue
    build "asan_$name" $CC -std=c99 -O1 -g $WARN -I. -fsanitize=address,undefined -fno-sanitize-recover=undefined \
        -fno-omit-frame-pointer "tests/$name.c" -o "$B/asan_$name" -lm &&
        ASAN_OPTIONS=detect_leaks=1 run "asan_$name" "$B/asan_$name"
done

if [[ -f /usr/include/lapacke.h && -f tests/test_solvers.c ]]; then
    echo "== LAPACKE build of test_solvers (-DMFT_USE_LAPACKE)"
    build "lapacke_test_solvers" $CC $CFLAGS -DMFT_USE_LAPACKE tests/test_solvers.c -o "$B/lapacke_test_solvers" -llapacke -lm &&
        run "lapacke_test_solvers" "$B/lapacke_test_solvers"
else
    note "lapacke_test_solvers         skipped (no /usr/include/lapacke.h or no tests/test_solvers.c)"
fi

echo
echo "== summary"
printf '%s\n' "${summary[@]}"
echo "$total_p passed, $total_f failed"
[[ $total_f -eq 0 ]]
