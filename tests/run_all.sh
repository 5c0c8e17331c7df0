#!/usr/bin/env bash
# tests/run_all.sh - driven by `make test`.
#
# The implementation is compiled once per build variant (tests/mft_impl.c;
# tests/fault/mft_impl_fault.c for the sanitizer one) and linked into every
# test, as a user's program links its one MFT_IMPLEMENTATION file:
#   C99 gcc strict .............. every tests/test_*.c built and run (the
#                                 implementation -O2, the tests -O0 but
#                                 the three whose own code is hot)
#   hello ....................... examples/hello.c (the README snippet) built
#                                 as README says (cc -std=c99, implementation
#                                 included) and run
#   Python ...................... libmft.so + python/test_mft.py (python3 only)
#   C++ (g++ -x c++) ............ every test built and run (the
#                                 implementation -O1, the tests -Og); the
#                                 two calibration tests on their
#                                 MFT_TEST_SUBSET=1 cases, whose output
#                                 lines must equal the C99 run's
#   clang -std=c99 strict ....... implementation compiled, every test checked
#                                 (-fsyntax-only)
#   ASan + UBSan ................ the implementation (on the fault-injection
#                                 allocator, a user's MFT_MALLOC) and the
#                                 listed tests run
#   fuzz ........................ tests/fuzz targets under ASan + UBSan: the
#                                 committed corpus replayed, then mutations for
#                                 MFT_FUZZ_SECONDS CPU s per target (default 2;
#                                 .ci/run adds a longer libFuzzer pass)
#   fault injection ............. tests/fault/fault_inject.c on that build
#   LAPACKE + OpenMP ............ one build with -DMFT_USE_LAPACKE -fopenmp
#                                 (either alone when the other is missing):
#                                 test_solvers on the LAPACKE back ends,
#                                 test_parallel with 1 against 2 threads
#   ThreadSanitizer ............. tests/thread_check.c: threads sharing one model;
#                                 tests/tsan/test_threads.c: two studies at once
#   header-only ................. MFT_STATIC; every other example and bench file
#                                 checked as a user builds it (implementation
#                                 included, -fsyntax-only) and linked against
#                                 the C99 implementation; one that sets an
#                                 MFT_ option is built whole (-O0) instead
# Sanitizer builds use -Og -g1 (line tables: reports keep file:line).
# A variant whose compiler or library is missing prints "skipped: no ..." and
# counts nothing. Each result line is printed as soon as it is known, with
# the CPU time (user+sys) of its build and run; then the CPU per stage, and
# the closing line "N passed, N failed". Exits nonzero on any failure.
# Builds are incremental (see build below): one whose command line, compiler
# and input files (the source, every header it read, a linked object) are
# those of its last successful build, with its output unchanged, is skipped
# and its line says "build cached"; the tests always run.
# Environment: CC, CXX, CLANG, BUILD (outputs under $BUILD/tests, default
# build); MFT_TEST_QUICK=1 runs only the first three stages;
# MFT_FUZZ_SECONDS; MFT_TEST_REBUILD=1 builds everything again.
set -u
CC=${CC:-gcc}
CXX=${CXX:-g++}
CLANG=${CLANG:-clang}
B=${BUILD:-build}/tests
WARN="-Wall -Wextra -Wpedantic -Werror"
CFLAGS="-std=c99 -O2 $WARN -I."
# -Og for the sanitizer and LAPACKE/OpenMP builds: about half the compile
# time of -O1 (ASan+UBSan implementation 8 s against 13 s of CPU, TSan 3.6
# against 5.4, plain 2.5 against 5) and the same run times; the C99 stage's
# -O2 and the C++ stage's -O1 build the optimized code
OPT_SAN="-Og -g1"
OPT_EXT="-Og"
SAN="-std=c99 $OPT_SAN $WARN -I."
ASAN="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
ASAN_TESTS="test_laws test_assembly test_quasistatic test_solvers test_stability test_reliability"
FZ=${MFT_FUZZ_SECONDS:-2}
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
sec() { local d=$(( ($1 + 50) / 100 )); printf "%d.%d" $(( d / 10 )) $(( d % 10 )); } # ms -> "s.d", rounded

# stage NAME HEADER: close the previous stage (its CPU goes to the summary),
# open NAME and print its header
stage_names=(); stage_ms=(); stage_name=""; stage_t0=0
stage() {
    cpu_ms
    if [[ -n $stage_name ]]; then stage_names+=("$stage_name"); stage_ms+=($((CPU - stage_t0))); fi
    stage_name=$1; stage_t0=$CPU
    if [[ -n ${2:-} ]]; then say "== $2"; fi
    return 0
}

# build [-p] NAME CMD...: one build, counted as a failure if it does not
# compile; its CPU goes into BUILD_MS (shown by the next run, or by built).
# Incremental: the build is skipped ("build cached") when $B/NAME.stamp holds
# the key of this very build: the exact command line, the compiler's
# identity (path, size, mtime, --version), the include-path environment and
# working directory, the MD5 of the output, and the MD5 of every input -
# each file on the command line (the source, a linked object) and each
# header the compiler read (its -MD depfile, system headers too). A
# failed build leaves no stamp; a fresh clone has none (everything built);
# MFT_TEST_REBUILD=1 builds everything.
# -p (gcc/g++ compiles, -c, of a test that does not define
# MFT_IMPLEMENTATION): when only an input's MD5 differs, the compile is
# still skipped if the MD5 of its text after directives (gcc -E
# -fdirectives-only: includes and #if resolved, macros and comments kept
# unexpanded) is that of its last build - so an edit inside mft.h's
# implementation section rebuilds the implementation variants and relinks
# the tests, not every test (that section is compiled, with every warning,
# by each variant's implementation build of the same run).
BUILD_MS=0 BUILD_N=0 BUILD_NC=0
REBUILD=${MFT_TEST_REBUILD:-0}
failed_names=()
declare -A cc_ids=()
# build_key DEPFILE OUT CMD...: the key described above, on stdout: three
# lines (command, compiler, environment), then "md5  file" lines, the
# output's first; nonzero when an input cannot be read or a path in the
# depfile has a space (the build is then never skipped). A depfile that is
# missing gives no header lines (a link: the compiler writes none), which
# a compile's stamp does not match.
build_key() {
    local dep=$1 out=$2 a txt files=() deps=()
    shift 2
    if [[ -f $dep ]]; then
        read -r -d '' txt <"$dep"
        [[ $txt == *'\ '* ]] && return 1
        txt=${txt//$'\\\n'/ }; txt=${txt#*: }; txt=${txt%$'\n'}
        [[ $txt == *$'\n'* ]] && return 1
        read -ra deps <<<"$txt"
    fi
    [[ -n $out ]] && files+=("$out")
    for a in "$@"; do [[ -f $a && $a != "$out" && $a != "$dep" ]] && files+=("$a"); done
    [[ -n ${cc_ids[$1]:-} ]] || return 1
    printf 'cmd'; printf ' %q' "$@"; printf '\n'
    printf 'compiler %s\nenv %s|%s|%s|%s|%s|%s\n' "${cc_ids[$1]}" "$PWD" "${CPATH:-}" "${C_INCLUDE_PATH:-}" \
        "${CPLUS_INCLUDE_PATH:-}" "${LIBRARY_PATH:-}" "${GCC_EXEC_PREFIX:-}"
    md5sum -- "${files[@]}" "${deps[@]}" || return 1
}
# pp_key CMD...: the MD5 of the compile's text after directives (CMD less
# -c and -o FILE, with -E -fdirectives-only)
pp_key() {
    local a skip=0 cmd=()
    for a in "$@"; do
        if [[ $skip == 1 ]]; then skip=0; elif [[ $a == -o ]]; then skip=1; elif [[ $a != -c ]]; then cmd+=("$a"); fi
    done
    "${cmd[@]}" -E -fdirectives-only 2>/dev/null | md5sum
    [[ ${PIPESTATUS[0]} == 0 ]]
}
# cc_id CC: the compiler's identity into cc_ids (once per compiler a run)
cc_id() {
    local p
    [[ -z ${cc_ids[$1]+x} ]] || return 0
    cc_ids[$1]=""
    p=$(command -v "$1") && cc_ids[$1]="$p $(stat -L -c '%s %Y' "$p") $("$1" --version 2>&1 | head -n 1)"
    return 0
}
# head4 TEXT: its first four lines (command, compiler, environment, output)
head4() { local l; mapfile -t -n 4 l <<<"$1"; printf '%s\n' "${l[@]}"; }
build() {
    local pp=0 name t0 rc=0 out="" prev="" a key="" old="" ppk oldpp
    [[ $1 == -p ]] && { pp=1; shift; }
    name=$1; shift
    local dep="$B/$name.d" stamp="$B/$name.stamp" ppf="$B/$name.pp" start="$B/$name.start"
    cpu_ms; t0=$CPU
    cc_id "$1"; BUILD_N=$((BUILD_N + 1))
    for a in "$@"; do [[ $prev == -o ]] && out=$a; prev=$a; done
    if [[ $REBUILD == 0 && -f $stamp ]] && build_key "$dep" "$out" "$@" -MD -MF "$dep" >"$B/$name.key" 2>/dev/null; then
        read -r -d '' key <"$B/$name.key"; read -r -d '' old <"$stamp"
        if [[ $key != "$old" && $pp == 1 && -n $out && -f $ppf ]] && [[ "$(head4 "$key")" == "$(head4 "$old")" ]]; then
            read -r oldpp <"$ppf"; ppk=$(pp_key "$@") && [[ $ppk == "$oldpp" ]] && old=$key && mv "$B/$name.key" "$stamp"
        fi
        if [[ $key == "$old" ]]; then
            rm -f "$B/$name.key"
            cpu_ms; BUILD_MS=$((BUILD_MS + CPU - t0)); BUILD_NC=$((BUILD_NC + 1))
            return 0
        fi
    fi
    rm -f "$stamp" "$ppf" "$dep" "$B/$name.key"; : >"$start"
    "$@" -MD -MF "$dep" >"$B/$name.build.log" 2>&1 || rc=1
    cpu_ms; BUILD_MS=$((BUILD_MS + CPU - t0))
    if [[ $rc -ne 0 ]]; then
        say "!! build failed: $name"; head -n 40 "$B/$name.build.log"
        total_f=$((total_f + 1)); failed_names+=("$name (build)")
        rm -f "$start"
        return 1
    fi
    # the stamp, unless an input changed while the build ran (then the
    # output may be of either content: the next run builds again)
    # (both keys are made before that test)
    ppk=""; [[ $pp == 1 ]] && { ppk=$(pp_key "$@") || ppk=""; }
    if key=$(build_key "$dep" "$out" "$@" -MD -MF "$dep" 2>/dev/null); then
        for a in $(sed -n 's/^[0-9a-f]\{32\}  //p' <<<"$key"); do
            [[ $a == "$out" || ! $a -nt $start ]] || { key=""; break; }
        done
        if [[ -n $key ]]; then
            [[ -n $ppk ]] && printf '%s\n' "$ppk" >"$ppf"
            printf '%s\n' "$key" >"$stamp"
        fi
    fi
    rm -f "$start"
    return 0
}
# build_linked NAME "LINK ARGS" CMD...: CMD (a compiler, its flags and a
# source) compiled with -c into $B/NAME.o (build -p), then linked by the same
# compiler into the program: CC $B/NAME.o LINK ARGS (the implementation
# object, -o, libraries; a sanitizer's or OpenMP's flag)
build_linked() {
    local name=$1 link=$2
    shift 2
    build -p "$name.o" "$@" -c -o "$B/$name.o" || return 1
    # shellcheck disable=SC2086 # LINK ARGS: words, as $CFLAGS
    build "$name" "$1" "$B/$name.o" $link
}
# build_cpu: the build figure of a result line, the CPU of its builds since
# the last line ("cached" when every one was skipped); resets the count
build_cpu() {
    if [[ $BUILD_N -gt 0 && $BUILD_NC -eq $BUILD_N ]]; then printf 'cached'; else sec $BUILD_MS; fi
    BUILD_MS=0 BUILD_N=0 BUILD_NC=0
}
# built NAME [WHAT]: the line of a build that has no run of its own
built() { printf '  %-30s built%s  (CPU s: build %s)\n' "$1" "${2:+ ($2)}" "$(build_cpu)"; BUILD_MS=0 BUILD_N=0 BUILD_NC=0; }

# run NAME BINARY [ARGS]: run a test binary, read its final line, print one line
run() {
    local name=$1 bin=$2 log="$B/$1.log" line p f rc t0
    shift 2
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
    if [[ $f -ne 0 ]]; then failed_names+=("$name"); fi
    printf '  %-30s %6d passed, %3d failed  (CPU s: build %s, run %s)\n' "$name" "$p" "$f" "$(build_cpu)" "$(sec $((CPU - t0)))"
    BUILD_MS=0 BUILD_N=0 BUILD_NC=0
}

# same_lines NAME A B: one check, passed when every line of log A but its
# last ("N passed, N failed") is a line of log B, CPU-time figures (" 1.2s",
# "time 30.9 s" at a line's end) masked in both: a subset run (A) printing
# what the full run (B) printed for the same cases
same_lines() {
    local name=$1 a=$2 b=$3 diff p=1 f=0 t0
    cpu_ms; t0=$CPU
    mask() { sed -E 's/ [0-9]+\.[0-9] ?s$/ <CPU s>/' "$1"; }
    if [[ -s $a && -s $b ]]; then
        diff=$(grep -Fxvf <(mask "$b") <(mask "$a" | sed '$d'))
    else
        diff="(missing log: $a or $b)"
    fi
    if [[ -n $diff ]]; then
        p=0; f=1; failed_names+=("$name")
        say "!! $name: lines of $a not in $b:"; printf '%s\n' "$diff" | head -n 20
    fi
    cpu_ms
    total_p=$((total_p + p)); total_f=$((total_f + f))
    printf '  %-30s %6d passed, %3d failed  (CPU s: build 0.0, run %s)\n' "$name" "$p" "$f" "$(sec $((CPU - t0)))"
}

# probe CMD...: does CMD build (and run) a trivial program? (a missing or
# broken compiler or sanitizer runtime is skipped, not failed)
printf 'int main(void){return 0;}\n' >"$B/probe.c"
probe() { "$@" "$B/probe.c" -o "$B/probe" >/dev/null 2>&1 && "$B/probe" >/dev/null 2>&1; }

tests=()
for src in tests/test_*.c; do tests+=("$(basename "$src" .c)"); done

# the C99 test bodies at -O0 (a third of the -O2 compile time; the time of
# a run is the implementation's, -O2), but for those whose own code is hot
# (a data generator in the test: 1-2 s more per run at -O0 than at -O2).
# The -O1 C++ build of every test below keeps the warnings that need the
# optimizer's flow analysis (-Wmaybe-uninitialized) on every test file.
HOT_TESTS=" test_cal_matrix test_calibration test_gen_data "
# the tests whose C++ run takes the cases of MFT_TEST_SUBSET=1 (a tenth of
# their CPU; every assertion of a case it runs; the full set is the C99
# pass's). Their C++ lines must equal the C99 run's (same_lines): the C99
# stage runs first.
SUBSET_TESTS=" test_cal_matrix test_calibration "
stage C99 "C99 ($CC -std=c99 strict): implementation once (-O2), then each test (-O0; -O2:$HOT_TESTS)"
if build impl_c99 $CC $CFLAGS -c tests/mft_impl.c -o "$B/impl_c99.o"; then
    built impl_c99
    for t in "${tests[@]}"; do
        topt=-O0; [[ $HOT_TESTS == *" $t "* ]] && topt=-O2
        rm -f "$B/$t.log" # same_lines (C++ stage) reads this run's, never an older one
        build_linked "$t" "$B/impl_c99.o -o $B/$t -lm" $CC $CFLAGS $topt "tests/$t.c" && run "$t" "$B/$t"
    done
fi

stage hello "hello (examples/hello.c, the README snippet, built as README says: cc -std=c99 hello.c -lm, and run)"
if build hello $CC -std=c99 $WARN -I. examples/hello.c -o "$B/hello" -lm; then
    cpu_ms; t0=$CPU
    if "$B/hello" >"$B/hello.log" 2>&1; then hp=1 hf=0; else hp=0 hf=1; fi
    cpu_ms
    total_p=$((total_p + hp)); total_f=$((total_f + hf))
    printf '  %-30s %6d passed, %3d failed  (CPU s: build %s, run %s)\n' hello $hp $hf "$(build_cpu)" "$(sec $((CPU - t0)))"
    [[ $hf -eq 0 ]] || { cat "$B/hello.log"; failed_names+=(hello); }
    BUILD_MS=0 BUILD_N=0 BUILD_NC=0
fi

if command -v python3 >/dev/null 2>&1; then
    stage Python "Python (python/mft.py over $B/libmft.so, -O0)"
    build libmft $CC -std=c99 -O0 $WARN -I. -fPIC -shared -fvisibility=hidden python/mft_py.c -o "$B/libmft.so" -lm &&
        MFT_LIB="$B/libmft.so" run python_test python3 python/test_mft.py
else
    say "skipped: no python3 (the Python module and its tests; apt-get install python3)"
fi

if [[ ${MFT_TEST_QUICK:-0} != 0 ]]; then
    say "skipped: C++, clang, sanitizers, fuzz, fault injection, LAPACKE, OpenMP, header-only builds (MFT_TEST_QUICK=1)"
else
    if probe $CXX -x c++; then
        # the implementation at -O1 (4.5 s of CPU against 9 s at -O2; the
        # runs here are short), the tests at -Og (its flow analysis gives
        # -Wmaybe-uninitialized, 2 s less than -O1 over the tests);
        # -ffp-contract=off as -std=c99 implies for gcc (g++ would fuse a
        # multiply-add where the target has one, and same_lines compares
        # printed figures with the C99 run's)
        CXXF="-x c++ -ffp-contract=off $WARN -I."
        stage C++ "C++ ($CXX -x c++): implementation once (-O1), every test built (-Og) and run (${SUBSET_TESTS# }on MFT_TEST_SUBSET=1, lines = C99's)"
        if build impl_cxx $CXX $CXXF -O1 -c tests/mft_impl.c -o "$B/impl_cxx.o"; then
            built impl_cxx
            for t in "${tests[@]}"; do
                build_linked "cxx_$t" "$B/impl_cxx.o -o $B/cxx_$t -lm" $CXX $CXXF -Og "tests/$t.c" || continue
                if [[ $SUBSET_TESTS == *" $t "* ]]; then
                    MFT_TEST_SUBSET=1 run "cxx_$t" "$B/cxx_$t"
                    same_lines "cxx_$t = C99" "$B/cxx_$t.log" "$B/$t.log"
                else
                    run "cxx_$t" "$B/cxx_$t"
                fi
            done
        fi
    else
        say "skipped: no g++ (CXX=$CXX cannot build a C++ program): the C++ build and run of every test; apt-get install g++"
    fi

    if probe $CLANG -std=c99; then
        stage clang "clang -std=c99 strict: implementation compiled (-O0), every test checked (-fsyntax-only)"
        n=0
        build clang_impl $CLANG -std=c99 -O0 $WARN -I. -c tests/mft_impl.c -o "$B/impl_clang.o" && n=$((n + 1))
        for t in "${tests[@]}"; do
            build "clang_$t" $CLANG -std=c99 $WARN -I. -fsyntax-only "tests/$t.c" && n=$((n + 1))
        done
        cpu_ms; BUILD_MS=$((CPU - stage_t0))
        built clang "$n of $(( ${#tests[@]} + 1 )) translation units"
    else
        say "skipped: no clang (CLANG=$CLANG cannot build a program): the strict clang compile of the implementation and every test; apt-get install clang"
    fi

    if probe $CC $ASAN; then
        stage "ASan+UBSan" "ASan + UBSan ($CC $OPT_SAN): implementation once, then $ASAN_TESTS"
        asan_ok=0
        # the ASan variant is the implementation on the fault-injection
        # allocator (tests/fault/fault_alloc.h: plain malloc unless a
        # context asks to fail), so the fault injection needs no build of its own
        if build impl_asan $CC $SAN $ASAN -c tests/fault/mft_impl_fault.c -o "$B/impl_asan.o"; then
            asan_ok=1; built impl_asan
            for t in $ASAN_TESTS; do
                [[ -f tests/$t.c ]] || continue
                build_linked "asan_$t" "$ASAN $B/impl_asan.o -o $B/asan_$t -lm" $CC $SAN $ASAN "tests/$t.c" &&
                    ASAN_OPTIONS=detect_leaks=1 run "asan_$t" "$B/asan_$t"
            done
        fi

        # reliability (docs/RELIABILITY.md): bounded fuzz pass, fault injection
        stage fuzz "fuzz under ASan + UBSan (plain-C driver): committed corpus replayed, then mutations for $FZ s CPU per target"
        for t in cal drivers; do
            [[ $asan_ok -eq 1 ]] || break
            build_linked "fuzz_$t" "$ASAN $B/impl_asan.o -o $B/fuzz_$t -lm" \
                $CC $SAN $ASAN -DMFT_FUZZ_STANDALONE "tests/fuzz/fuzz_$t.c" &&
                MFT_FUZZ_TMP="$B/fuzz_load.tmp" run "fuzz_$t" "$B/fuzz_$t" -t "$FZ" -n 1000000 tests/fuzz/corpus/$t/* &&
                grep -h "^fuzz " "$B/fuzz_$t.log"
        done
        stage "fault injection" "fault injection under ASan (every allocation of the workload failed in turn)"
        [[ $asan_ok -eq 1 ]] &&
            build_linked fault_inject "$ASAN $B/impl_asan.o -o $B/fault_inject -lm" $CC $SAN $ASAN tests/fault/fault_inject.c &&
            ASAN_OPTIONS=detect_leaks=1 run fault_inject "$B/fault_inject" && grep -h "^allocation failures" "$B/fault_inject.log"
    else
        say "skipped: no ASan/UBSan runtime with $CC: the sanitizer runs, fuzz and fault injection (libasan and libubsan come with gcc on Debian)"
    fi

    # LAPACKE and OpenMP: one build holds both (each is an option of its
    # own: the LAPACKE back ends are chosen by mft_solve_opts.solver, the
    # OpenMP loops run the independent cells of sweeps and maps)
    ext_flags=""; ext_libs=""; ext_what=""
    if [[ -f /usr/include/lapacke.h ]]; then
        ext_flags="-DMFT_USE_LAPACKE"; ext_libs="-llapacke"; ext_what="LAPACKE (test_solvers)"
    else
        say "skipped: no /usr/include/lapacke.h: the LAPACKE back ends; apt-get install liblapacke-dev"
    fi
    if probe $CC -fopenmp; then
        ext_flags="$ext_flags -fopenmp"; ext_what="${ext_what:+$ext_what + }OpenMP (test_parallel, 1 against 2 threads)"
    else
        say "skipped: $CC has no -fopenmp (the OpenMP build)"
    fi
    if [[ -n $ext_flags ]]; then
        EXT="-std=c99 $OPT_EXT $WARN -I. $ext_flags"
        stage LAPACKE+OpenMP "$ext_what: $CC $OPT_EXT $ext_flags, implementation once"
        if build impl_ext $CC $EXT -c tests/mft_impl.c -o "$B/impl_ext.o"; then
            built impl_ext
            [[ $ext_flags == *MFT_USE_LAPACKE* ]] &&
                build_linked lapacke_test_solvers "$ext_flags $B/impl_ext.o -o $B/lapacke_test_solvers $ext_libs -lm" \
                    $CC $EXT tests/test_solvers.c &&
                run lapacke_test_solvers "$B/lapacke_test_solvers"
            [[ $ext_flags == *-fopenmp* ]] &&
                build_linked omp_test_parallel "$ext_flags $B/impl_ext.o -o $B/omp_test_parallel $ext_libs -lm" \
                    $CC $EXT tests/test_parallel.c &&
                OMP_NUM_THREADS=2 run omp_test_parallel "$B/omp_test_parallel"
        fi
    fi

    if probe $CC -fsanitize=thread -pthread; then
        stage TSan "ThreadSanitizer ($CC -fsanitize=thread $OPT_SAN): implementation once, then two thread tests"
        if build impl_tsan $CC $SAN -fsanitize=thread -c tests/mft_impl.c -o "$B/impl_tsan.o"; then
            built impl_tsan
            say "  thread_check: 4 threads on shared models; tsan_threads: two studies (sweep + deflation; ramp + dynamics) in two threads"
            build_linked thread_check "-fsanitize=thread $B/impl_tsan.o -o $B/thread_check -lm -pthread" \
                $CC $SAN -fsanitize=thread -pthread tests/thread_check.c &&
                TSAN_OPTIONS=halt_on_error=1 run thread_check "$B/thread_check"
            build_linked tsan_threads "-fsanitize=thread $B/impl_tsan.o -o $B/tsan_threads -lm -pthread" \
                $CC $SAN -fsanitize=thread -pthread tests/tsan/test_threads.c && TSAN_OPTIONS=halt_on_error=1 run tsan_threads "$B/tsan_threads"
        fi
    else
        say "skipped: no ThreadSanitizer with $CC (thread-safety check)"
    fi

    stage header-only "header-only builds: MFT_STATIC (-O2); every example and bench file as a user builds it"
    printf '#define MFT_STATIC\n#define MFT_IMPLEMENTATION\n#include "mft.h"\nint main(void){return 0;}\n' > "$B/static_check.c"
    n=0; m=1
    build static_check $CC $CFLAGS "$B/static_check.c" -o "$B/static_check" -lm && n=$((n + 1)) && built "MFT_STATIC"
    for src in examples/*.c bench/*.c; do
        [[ -f $src && $src != examples/hello.c ]] || continue # hello: its own stage, built whole
        name=$(basename "$src" .c); m=$((m + 1)); BUILD_MS=0 BUILD_N=0 BUILD_NC=0
        cpu_ms; t0=$CPU
        # a file that sets an MFT_ option before the include is its own
        # variant: built whole (-O0), which holds every diagnostic the
        # front end gives
        if grep -Eq '^#define MFT_[A-Z_]+' <(grep -v '^#define MFT_IMPLEMENTATION' "$src"); then
            how="whole, -O0"
            build "link_$name" $CC -std=c99 -O0 $WARN -I. "$src" -o "$B/ex_$name" -lm || continue
        else
            # 1. the file as a user compiles it, implementation included: every
            #    diagnostic of the front end (the implementation's own code
            #    generation is the C99 stage's, from the same source)
            build "user_$name" $CC -std=c99 $WARN -I. -fsyntax-only "$src" || continue
            # 2. linked against the C99 implementation
            [[ -f $B/impl_c99.o ]] || continue
            how="linked to impl_c99.o"
            build_linked "link_$name" "$B/impl_c99.o -o $B/ex_$name -lm" \
                $CC -std=c99 -O0 $WARN -I. -DMFT_NO_IMPLEMENTATION "$src" || continue
        fi
        n=$((n + 1))
        cpu_ms; BUILD_MS=$((CPU - t0))
        built "$src" "$how"
    done
    say "  header-only: $n of $m programs built"
    # every example program: --help prints its usage on stdout and gives 0,
    # an unknown option is refused by name with 2 (run in an empty
    # directory: neither may write anything)
    hp=0; hf=0; mkdir -p "$B/cli" && rm -rf "$B/cli"/* 2>/dev/null
    for src in examples/*.c; do
        name=$(basename "$src" .c)
        [[ $name != hello && -x $B/ex_$name ]] || continue
        bin=$(cd "$B" && pwd)/ex_$name
        (cd "$B/cli" && timeout 20 "$bin" --help >out.txt 2>err.txt); rc=$?
        if [[ $rc -eq 0 ]] && grep -q '^usage:' "$B/cli/out.txt"; then hp=$((hp + 1)); else
            hf=$((hf + 1)); failed_names+=("$name --help"); say "!! $name --help: exit $rc, stdout: $(head -c 200 "$B/cli/out.txt")"; fi
        (cd "$B/cli" && timeout 20 "$bin" --no-such-option >out.txt 2>err.txt); rc=$?
        if [[ $rc -eq 2 ]] && grep -q -- '--no-such-option' "$B/cli/err.txt"; then hp=$((hp + 1)); else
            hf=$((hf + 1)); failed_names+=("$name --no-such-option"); say "!! $name --no-such-option: exit $rc, stderr: $(head -c 200 "$B/cli/err.txt")"; fi
        rm -f "$B/cli/out.txt" "$B/cli/err.txt"
        if [[ -n $(ls -A "$B/cli") ]]; then
            hf=$((hf + 1)); failed_names+=("$name wrote files"); say "!! $name --help / unknown option wrote: $(ls -A "$B/cli")"; rm -rf "$B/cli"/* "$B/cli"/.[!.]* 2>/dev/null; fi
    done
    total_p=$((total_p + hp)); total_f=$((total_f + hf))
    printf '  %-30s %6d passed, %3d failed\n' "examples --help, unknown option" $hp $hf
fi

stage ""
say
say "== CPU (user+sys) per stage, s"
for i in "${!stage_names[@]}"; do printf '  %-20s %6s\n' "${stage_names[$i]}" "$(sec ${stage_ms[$i]})"; done
cpu_ms
say "  total                $(sec $CPU)   ($(( $(date +%s) - T0 )) s wall)"
if [[ ${#failed_names[@]} -gt 0 ]]; then say "== failed: ${failed_names[*]} (logs in $B/)"; fi
say "$total_p passed, $total_f failed"
[[ $total_f -eq 0 ]]
