#!/usr/bin/env bash
# tests/run_all.sh - driven by `make test`.
#
# The implementation (tests/mft_impl.c) is compiled once per build variant and
# linked into every test, as a user's program links its one
# MFT_IMPLEMENTATION file:
#   C99 gcc -O2 strict .......... every tests/test_*.c is built and run
#   C++ (g++ -x c++) ............ every test built, every test run
#   clang -std=c99 strict ....... implementation and every test compiled
#   ASan + UBSan ................ the implementation and the listed tests run
#   fuzz, fault injection ....... tests/fuzz targets (MFT_FUZZ_SECONDS CPU s
#                                 each, default 8), tests/fault (ASan)
#   LAPACKE ..................... test_solvers with -DMFT_USE_LAPACKE
#   header-only ................. MFT_STATIC, and every example/bench file built
#                                 as a user builds it (implementation included)
#   ThreadSanitizer ............. tests/thread_check.c: threads sharing one model;
#                                 tests/tsan/test_threads.c: two studies at once
#   hello ....................... examples/hello.c (the README snippet) built and run
#   Python ...................... build/libmft.so + python/test_mft.py (python3 only)
# A variant whose compiler or library is missing prints "skipped: ..." and
# counts nothing. Each result line is printed as soon as it is known; the
# closing line is "N passed, N failed". Exits nonzero on any failure.
# Environment: CC, CXX, CLANG, BUILD; MFT_TEST_QUICK=1 runs only the C99 pass.
set -u
CC=${CC:-gcc}
CXX=${CXX:-g++}
CLANG=${CLANG:-clang}
B=${BUILD:-build}/tests
WARN="-Wall -Wextra -Wpedantic -Werror"
CFLAGS="-std=c99 -O2 $WARN -I."
ASAN="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
ASAN_TESTS="test_laws test_assembly test_quasistatic test_solvers test_stability test_reliability"
mkdir -p "$B"
total_p=0
total_f=0
T0=$(date +%s)

say() { printf '%s\n' "$*"; }
TF="$B/.times"
# cpu_ms: CPU (user+sys) of every finished child so far, in ms, into CPU
# (bash's times builtin, run in this shell: a subshell would count nothing)
cpu_ms() {
    local l
    times >"$TF"; { read -r l; read -r l; } <"$TF"
    CPU=0
    [[ $l =~ ^([0-9]+)m([0-9]+)\.([0-9]+)s\ ([0-9]+)m([0-9]+)\.([0-9]+)s$ ]] || return 0
    CPU=$(( (10#${BASH_REMATCH[1]} * 60 + 10#${BASH_REMATCH[2]}) * 1000 + 10#${BASH_REMATCH[3]}
          + (10#${BASH_REMATCH[4]} * 60 + 10#${BASH_REMATCH[5]}) * 1000 + 10#${BASH_REMATCH[6]} ))
}
sec() { printf '%d.%d' $(( $1 / 1000 )) $(( $1 % 1000 / 100 )); } # ms -> "s.d"
# stage NAME HEADER: close the previous stage (its CPU goes to the summary), open NAME
stage_names=(); stage_ms=(); stage_name=""; stage_t0=0
stage() {
    cpu_ms
    if [[ -n $stage_name ]]; then stage_names+=("$stage_name"); stage_ms+=($((CPU - stage_t0))); fi
    stage_name=$1; stage_t0=$CPU
    [[ -n ${2:-} ]] && say "$2"
    return 0
}
BUILD_MS=0 # CPU of the last build(), shown on the result line of its run()

# run NAME BINARY: run a test binary, read its final line, print one line
run() {
    local name=$1 bin=$2 log="$B/$1.log" line p f rc t0
    shift 2 # any further arguments go to the binary
    cpu_ms; t0=$CPU
    "$bin" "$@" >"$log" 2>&1
    rc=$?
    cpu_ms
    line=$(tail -n 1 "$log")
    if [[ $line =~ ^([0-9]+)\ passed,\ ([0-9]+)\ failed$ ]]; then
        p=${BASH_REMATCH[1]}; f=${BASH_REMATCH[2]}
        if [[ $rc -ne 0 && $f -eq 0 ]]; then f=1; fi
    else
        p=0; f=1
        say "!! $name: no final 'N passed, N failed' line (exit $rc); see $log"
        tail -n 20 "$log"
    fi
    if [[ $f -ne 0 ]]; then grep -E "FAIL|error|runtime error|ERROR" "$log" | head -n 30; fi
    total_p=$((total_p + p)); total_f=$((total_f + f))
    printf '  %-30s %6d passed, %3d failed  (CPU s: build %s, run %s)\n' "$name" "$p" "$f" "$(sec $BUILD_MS)" "$(sec $((CPU - t0)))"
    BUILD_MS=0
}

# build NAME CMD...: one build, counted as a failure if it does not compile
build() {
    local name=$1 t0 rc=0; shift
    cpu_ms; t0=$CPU
    "$@" >"$B/$name.build.log" 2>&1 || rc=1
    cpu_ms; BUILD_MS=$((CPU - t0))
    if [[ $rc -ne 0 ]]; then
        say "!! build failed: $name"; head -n 40 "$B/$name.build.log"
        total_f=$((total_f + 1))
        return 1
    fi
    case $name in impl_*|*_impl|static_check|fault_inject|thread_check|example_*) printf '  %-30s built (CPU s: %s)\n' "$name" "$(sec $BUILD_MS)";; esac
    return 0
}

tests=()
for src in tests/test_*.c; do tests+=("$(basename "$src" .c)"); done

stage "C99"
say "== C99 ($CC -std=c99 -O2 strict): implementation once, then each test"
if build impl_c99 $CC $CFLAGS -c tests/mft_impl.c -o "$B/impl_c99.o"; then
    for t in "${tests[@]}"; do
        build "$t" $CC $CFLAGS "tests/$t.c" "$B/impl_c99.o" -o "$B/$t" -lm && run "$t" "$B/$t"
    done
fi

stage "hello"
say "== hello (examples/hello.c, the README snippet, built and run as a user does)"
if build hello $CC $CFLAGS examples/hello.c -o "$B/hello" -lm; then
    if "$B/hello" >"$B/hello.log" 2>&1; then
        total_p=$((total_p + 1)); printf '  %-30s %6d passed, %3d failed\n' hello 1 0
    else
        total_f=$((total_f + 1)); say "!! hello failed:"; cat "$B/hello.log"
    fi
fi

if command -v python3 >/dev/null 2>&1; then
    stage "Python"
    say "== Python (python/mft.py over build/tests/libmft.so)"
    build libmft $CC $CFLAGS -fPIC -shared -fvisibility=hidden python/mft_py.c -o "$B/libmft.so" -lm &&
        MFT_LIB="$B/libmft.so" run python_test python3 python/test_mft.py
else
    say "skipped: no python3 (Python module tests)"
fi

if [[ ${MFT_TEST_QUICK:-0} != 0 ]]; then
    say "skipped: C++, clang, sanitizers, LAPACKE, header-only builds (MFT_TEST_QUICK=1)"
else
    if command -v "$CXX" >/dev/null 2>&1; then
        stage "C++"
        say "== C++ ($CXX -x c++ -O1): implementation once, every test built and run"
        if build impl_cxx $CXX -x c++ -O1 -Wall -Wextra -Werror -I. -c tests/mft_impl.c -o "$B/impl_cxx.o"; then
            for t in "${tests[@]}"; do
                build "cxx_$t" $CXX -x c++ -O1 -Wall -Wextra -Werror -I. "tests/$t.c" -x none "$B/impl_cxx.o" -o "$B/cxx_$t" -lm &&
                    run "cxx_$t" "$B/cxx_$t"
            done
        fi
    else
        say "skipped: no $CXX (C++ build; install g++ to run it)"
    fi

    if command -v "$CLANG" >/dev/null 2>&1; then
        stage "clang"
        say "== clang -std=c99 strict: implementation and every test compiled"
        n=0
        build clang_impl $CLANG -std=c99 -O1 $WARN -I. -c tests/mft_impl.c -o "$B/impl_clang.o" && n=$((n + 1))
        for t in "${tests[@]}"; do
            build "clang_$t" $CLANG -std=c99 $WARN -I. -fsyntax-only "tests/$t.c" && n=$((n + 1))
        done
        say "  clang: $n of $(( ${#tests[@]} + 1 )) translation units compiled"
    else
        say "skipped: no $CLANG (clang build; install clang to run it)"
    fi

    stage "ASan+UBSan"
    say "== ASan + UBSan ($CC -O1): implementation once, then $ASAN_TESTS"
    if build impl_asan $CC -std=c99 -O1 -g $WARN -I. $ASAN -c tests/mft_impl.c -o "$B/impl_asan.o"; then
        for t in $ASAN_TESTS; do
            [[ -f tests/$t.c ]] || continue
            build "asan_$t" $CC -std=c99 -O1 -g $WARN -I. $ASAN "tests/$t.c" "$B/impl_asan.o" -o "$B/asan_$t" -lm &&
                ASAN_OPTIONS=detect_leaks=1 run "asan_$t" "$B/asan_$t"
        done
    fi

    # reliability (docs/RELIABILITY.md): bounded fuzz pass, fault injection
    FZ=${MFT_FUZZ_SECONDS:-8}
    stage "fuzz"
    say "== fuzz under ASan + UBSan (plain-C driver): committed corpus + mutations, $FZ s CPU per target"
    for t in cal drivers; do
        build "fuzz_$t" $CC -std=c99 -O1 -g $WARN -I. $ASAN -DMFT_FUZZ_STANDALONE "tests/fuzz/fuzz_$t.c" "$B/impl_asan.o" \
            -o "$B/fuzz_$t" -lm &&
            MFT_FUZZ_TMP="$B/fuzz_load.tmp" run "fuzz_$t" "$B/fuzz_$t" -t "$FZ" -n 1000000 tests/fuzz/corpus/$t/* &&
            grep -h "^fuzz " "$B/fuzz_$t.log"
    done
    stage "fault injection"
    say "== fault injection under ASan (every allocation of the workload failed in turn)"
    build fault_inject $CC -std=c99 -O1 -g $WARN -I. $ASAN tests/fault/fault_inject.c -o "$B/fault_inject" -lm &&
        ASAN_OPTIONS=detect_leaks=1 run fault_inject "$B/fault_inject" && grep -h "^allocation failures" "$B/fault_inject.log"

    if [[ -f /usr/include/lapacke.h ]]; then
        stage "LAPACKE"
        say "== LAPACKE (-DMFT_USE_LAPACKE): test_solvers"
        build impl_lapacke $CC $CFLAGS -DMFT_USE_LAPACKE -c tests/mft_impl.c -o "$B/impl_lapacke.o" &&
            build lapacke_test_solvers $CC $CFLAGS -DMFT_USE_LAPACKE tests/test_solvers.c "$B/impl_lapacke.o" \
                -o "$B/lapacke_test_solvers" -llapacke -lm &&
            run "lapacke_test_solvers" "$B/lapacke_test_solvers"
    else
        say "skipped: no /usr/include/lapacke.h (LAPACKE build; apt-get install liblapacke-dev to run it)"
    fi

    printf 'int main(void){return 0;}\n' > "$B/tsan_probe.c"
    if $CC -fsanitize=thread -pthread "$B/tsan_probe.c" -o "$B/tsan_probe" >/dev/null 2>&1 && "$B/tsan_probe" >/dev/null 2>&1; then
        stage "TSan thread_check"
        say "== ThreadSanitizer ($CC -fsanitize=thread): tests/thread_check.c, 4 threads on shared models"
        build thread_check $CC -std=c99 -O1 -g $WARN -I. -fsanitize=thread tests/thread_check.c -o "$B/thread_check" -lm -pthread &&
            run thread_check "$B/thread_check"
        stage "TSan threads"
        say "== ThreadSanitizer: tests/tsan/test_threads.c, two different studies (sweep + deflation; ramp + dynamics) in two threads"
        build impl_tsan $CC -std=c99 -O1 -g $WARN -I. -fsanitize=thread -c tests/mft_impl.c -o "$B/impl_tsan.o" &&
            build tsan_threads $CC -std=c99 -O1 -g $WARN -I. -fsanitize=thread tests/tsan/test_threads.c "$B/impl_tsan.o" \
                -o "$B/tsan_threads" -lm -pthread && TSAN_OPTIONS=halt_on_error=1 run tsan_threads "$B/tsan_threads"
    else
        say "skipped: no ThreadSanitizer with $CC (thread-safety check)"
    fi

    stage "header-only"
    say "== header-only builds as users build them: MFT_STATIC (-O2), examples and bench (-O0)"
    printf '#define MFT_STATIC\n#define MFT_IMPLEMENTATION\n#include "mft.h"\nint main(void){return 0;}\n' > "$B/static_check.c"
    n=0; m=0
    build static_check $CC $CFLAGS "$B/static_check.c" -o "$B/static_check" -lm && n=$((n + 1)); m=$((m + 1))
    for src in examples/*.c bench/*.c; do
        [[ -f $src ]] || continue
        name=$(basename "$src" .c); m=$((m + 1))
        build "example_$name" $CC -std=c99 -O0 $WARN -I. "$src" -o "$B/ex_$name" -lm && n=$((n + 1))
    done
    say "  $n of $m programs built"
fi

say
stage ""
say "== CPU (user+sys) per stage, s:"
for i in "${!stage_names[@]}"; do printf '  %-20s %6s\n' "${stage_names[$i]}" "$(sec ${stage_ms[$i]})"; done
cpu_ms; say "  total                $(sec $CPU)"
say "== $(( $(date +%s) - T0 )) s"
say "$total_p passed, $total_f failed"
[[ $total_f -eq 0 ]]
