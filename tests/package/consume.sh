#!/usr/bin/env bash
# The package as a user gets it. One step per call, for the tests in tests/package/CMakeLists.txt:
#   consume.sh install   <build-dir> <prefix>            cmake --install into <prefix> (fresh)
#   consume.sh cmake     <prefix> <src> <work> [args..]  configure <src> with find_package(itasc),
#                                                        build, run its program in <src> with args
#   consume.sh pkgconfig <prefix> <src> <work> [args..]  compile <src>/*.cpp with pkg-config's
#                                                        flags, run it in <src> with args
# The program is the one executable target of <src>'s CMakeLists.txt (cmake) or a.out (pkgconfig).
set -euo pipefail
mode="$1"; shift
launcher=()
if command -v ccache >/dev/null; then launcher=(ccache); fi
case "$mode" in
  install)
    build="$1" prefix="$2"
    rm -rf "$prefix"
    cmake --install "$build" --prefix "$prefix" >/dev/null
    ;;
  cmake|pkgconfig)
    prefix="$1" src="$2" work="$3"; shift 3
    rm -rf "$work"; mkdir -p "$work"
    # Nothing of the source tree may leak in: only the prefix is searched.
    if [ "$mode" = cmake ]; then
      cmake -S "$src" -B "$work" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_PREFIX_PATH="$prefix" ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER=ccache} >"$work/configure.log" \
        || { cat "$work/configure.log"; exit 1; }
      cmake --build "$work" >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
      program="$(find "$work" -maxdepth 1 -type f -executable | head -n 1)"
    else
      pcdir="$(dirname "$(find "$prefix" -name itasc.pc | head -n 1)")"
      flags="$(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs itasc)"
      # shellcheck disable=SC2086
      "${launcher[@]}" "${CXX:-c++}" -std=c++20 -O1 "$src"/*.cpp $flags -o "$work/a.out"
      program="$work/a.out"
    fi
    [ -n "$program" ] || { echo "consume.sh: no program built in $work" >&2; exit 1; }
    cd "$src"
    exec "$program" "$@"
    ;;
  *) echo "usage: consume.sh install|cmake|pkgconfig ..." >&2; exit 2 ;;
esac
