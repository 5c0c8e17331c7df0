#!/usr/bin/env bash
# packaging/check_install.sh - install mft.h into a temporary prefix and build
# a tiny program against it three ways: pkg-config, CMake find_package(mft),
# and CMake add_subdirectory on the source tree. Used by .ci/run.
# Needs make, a C compiler, pkg-config and cmake (a missing tool: "skipped").
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
make -s install PREFIX="$tmp/prefix"
cat > "$tmp/tiny.c" <<'C'
#define MFT_IMPLEMENTATION
#include <mft.h>
#include <stdio.h>
int main(void)
{
    mft_config cfg = mft_config_default();
    mft_model m;
    char msg[200];
    if (mft_model_init(&m, &cfg, msg, sizeof msg) != MFT_OK) { puts(msg); return 1; }
    printf("mft.h %s: %d modules, H = %.4f mm\n", mft_version(), m.N, m.H);
    return 0;
}
C
if command -v pkg-config >/dev/null 2>&1; then
    export PKG_CONFIG_PATH="$tmp/prefix/share/pkgconfig"
    echo "pkg-config mft: $(pkg-config --modversion mft), $(pkg-config --cflags --libs mft)"
    cc -std=c99 -Wall -Wextra -Werror "$tmp/tiny.c" -o "$tmp/tiny_pc" $(pkg-config --cflags --libs mft)
    "$tmp/tiny_pc"
    if [ -f /usr/include/lapacke.h ]; then
        echo "pkg-config mft-lapacke: $(pkg-config --cflags --libs mft-lapacke)"
        cc -std=c99 -Wall -Wextra -Werror "$tmp/tiny.c" -o "$tmp/tiny_lp" $(pkg-config --cflags --libs mft-lapacke)
        "$tmp/tiny_lp"
    fi
else
    echo "skipped: no pkg-config (pkg-config build)"
fi
if command -v cmake >/dev/null 2>&1; then
    mkdir -p "$tmp/cm" "$tmp/sub"
    cp "$tmp/tiny.c" "$tmp/cm/tiny.c"
    printf 'cmake_minimum_required(VERSION 3.14)\nproject(tiny C)\nfind_package(mft 0.2 REQUIRED)\nadd_executable(tiny tiny.c)\ntarget_link_libraries(tiny PRIVATE mft::mft)\n' > "$tmp/cm/CMakeLists.txt"
    cmake -S "$tmp/cm" -B "$tmp/cm/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
    cmake --build "$tmp/cm/build" >/dev/null
    echo "cmake find_package(mft):"; "$tmp/cm/build/tiny"
    cp "$tmp/tiny.c" "$tmp/sub/tiny.c"
    printf 'cmake_minimum_required(VERSION 3.14)\nproject(tiny C)\nadd_subdirectory("%s" mft)\nadd_executable(tiny tiny.c)\ntarget_link_libraries(tiny PRIVATE mft::mft)\n' "$src" > "$tmp/sub/CMakeLists.txt"
    cmake -S "$tmp/sub" -B "$tmp/sub/build" >/dev/null
    cmake --build "$tmp/sub/build" >/dev/null
    echo "cmake add_subdirectory:"; "$tmp/sub/build/tiny"
    # the CMake install of the source tree gives the same package
    cmake -S "$src" -B "$tmp/self" -DCMAKE_INSTALL_PREFIX="$tmp/prefix2" >/dev/null
    cmake --install "$tmp/self" >/dev/null
    cmake -S "$tmp/cm" -B "$tmp/cm/build2" -DCMAKE_PREFIX_PATH="$tmp/prefix2" >/dev/null
    cmake --build "$tmp/cm/build2" >/dev/null
    echo "cmake --install, then find_package(mft):"; "$tmp/cm/build2/tiny"
else
    echo "skipped: no cmake (CMake builds)"
fi
echo "install check: ok"
