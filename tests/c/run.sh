#!/usr/bin/env bash
# C link tests against an installed dsm tree: shared and static link through
# pkg-config, the hostile-caller checks under AddressSanitizer and a memory cap,
# then one run under valgrind memcheck. Usage: run.sh PREFIX OUTDIR
set -euo pipefail
prefix=$1
out=$2
here=$(cd "$(dirname "$0")" && pwd)
CC=${CC:-cc}
mkdir -p "$out"
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
cflags="-std=c99 -D_POSIX_C_SOURCE=200809L -Wall -Wextra -pedantic -Werror -O1 -g"

echo "== C: shared link: $CC test_api.c \$(pkg-config --cflags --libs dsm)"
# shellcheck disable=SC2046
$CC $cflags "$here/test_api.c" -o "$out/test_api_shared" $(pkg-config --cflags --libs dsm) -lm -lpthread
if ldd "$out/test_api_shared" | grep -q gfortran; then
  echo "FAIL: a C program linked with dsm.pc depends on libgfortran"; exit 1
fi
"$out/test_api_shared"

echo "== C: static link: $CC test_api.c \$(pkg-config --cflags --libs dsm-static)"
# shellcheck disable=SC2046
$CC $cflags "$here/test_api.c" -o "$out/test_api_static" $(pkg-config --cflags --libs dsm-static) -lm -lpthread
if ldd "$out/test_api_static" | grep -q libdsm; then
  echo "FAIL: the static build still needs libdsm.so"; exit 1
fi
"$out/test_api_static"

echo "== C: solvers, shared and static: test_solve.c"
# shellcheck disable=SC2046
$CC $cflags "$here/test_solve.c" -o "$out/test_solve_shared" $(pkg-config --cflags --libs dsm) -lm
"$out/test_solve_shared"
# shellcheck disable=SC2046
$CC $cflags "$here/test_solve.c" -o "$out/test_solve_static" $(pkg-config --cflags --libs dsm-static) -lm
"$out/test_solve_static"

echo "== C: hostile-caller checks under AddressSanitizer: test_limits.c"
# Every buffer of test_limits.c has exactly the size a correct caller passes:
# a read past one (e.g. before a shape check) is an ASan error and a failure.
# shellcheck disable=SC2046
$CC $cflags -fsanitize=address -fno-omit-frame-pointer "$here/test_limits.c" \
  -o "$out/test_limits_asan" $(pkg-config --cflags --libs dsm) -lm
ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 "$out/test_limits_asan"
echo "== C: allocation failure is a status, under ulimit -v 2 GB: test_limits --oom"
# Without ASan (its shadow memory needs more address space than the cap).
# shellcheck disable=SC2046
$CC $cflags "$here/test_limits.c" -o "$out/test_limits" $(pkg-config --cflags --libs dsm) -lm
(ulimit -v 2000000 && "$out/test_limits" --oom)

echo "== C: C++ compiler accepts dsm.h"
if command -v c++ >/dev/null 2>&1; then
  printf '#include <dsm.h>\nint main() { return dsm_status_name(0) == nullptr; }\n' > "$out/hdr.cpp"
  # shellcheck disable=SC2046
  c++ -std=c++11 -Wall -Werror "$out/hdr.cpp" -o "$out/hdr_cpp" $(pkg-config --cflags --libs dsm)
  "$out/hdr_cpp"
fi

echo "== C: valgrind memcheck"
valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
  "$out/test_api_shared"
# NEB/string evaluate images on rayon's global pool, whose threads live until
# exit: their TLS blocks show as "possibly lost", which is not a leak.
valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
  --show-possibly-lost=no "$out/test_solve_shared"
echo "C link tests passed"
