#!/usr/bin/env bash
# Fortran link tests against an installed dsm tree (usage: run.sh PREFIX OUTDIR):
# the legacy-style program through pkg-config (shared and static; its output file
# is checked against the Rust API by tests/ffi_link.rs), the bad-input programs with
# and without stat=, and one run under valgrind memcheck.
set -euo pipefail
prefix=$1
out=$2
here=$(cd "$(dirname "$0")" && pwd)
FC=${FC:-gfortran}
mkdir -p "$out"
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
export OPENBLAS_NUM_THREADS=1
fflags="-O1 -g -Wall"

echo "== Fortran: shared link: $FC legacy_path.f90 \$(pkg-config --cflags --libs dsm) -lopenblas"
# shellcheck disable=SC2046
$FC $fflags "$here/legacy_path.f90" -o "$out/legacy_path_shared" $(pkg-config --cflags --libs dsm) -lopenblas
"$out/legacy_path_shared" "$out/legacy_shared.txt"

echo "== Fortran: static link: $FC legacy_path.f90 \$(pkg-config --cflags --libs dsm-static) -lopenblas"
# shellcheck disable=SC2046
$FC $fflags "$here/legacy_path.f90" -o "$out/legacy_path_static" $(pkg-config --cflags --libs dsm-static) -lopenblas
if ldd "$out/legacy_path_static" | grep -q libdsm; then
  echo "FAIL: the static build still needs a libdsm shared library"; exit 1
fi
"$out/legacy_path_static" "$out/legacy_static.txt"
cmp "$out/legacy_shared.txt" "$out/legacy_static.txt"

echo "== Fortran: minimize on the global model, shared and static"
# shellcheck disable=SC2046
$FC $fflags "$here/minimize.f90" -o "$out/minimize_shared" $(pkg-config --cflags --libs dsm)
"$out/minimize_shared"
# shellcheck disable=SC2046
$FC $fflags "$here/minimize.f90" -o "$out/minimize_static" $(pkg-config --cflags --libs dsm-static)
"$out/minimize_static"

echo "== Fortran: bad input with stat= / errmsg="
# shellcheck disable=SC2046
$FC $fflags "$here/bad_stat.f90" -o "$out/bad_stat" $(pkg-config --cflags --libs dsm)
"$out/bad_stat"
# shellcheck disable=SC2046
$FC $fflags "$here/bad_stat.f90" -o "$out/bad_stat_static" $(pkg-config --cflags --libs dsm-static)
"$out/bad_stat_static"

echo "== Fortran: bad input without stat: message on stderr, nonzero exit"
# shellcheck disable=SC2046
$FC $fflags "$here/bad_nostat.f90" -o "$out/bad_nostat" $(pkg-config --cflags --libs dsm)
expect_stop() { # case, exit code, stderr line
  local rc=0
  "$out/bad_nostat" "$1" >"$out/nostat_$1.out" 2>"$out/nostat_$1.err" || rc=$?
  if [ "$rc" -ne "$2" ] || ! grep -qxF "$3" "$out/nostat_$1.err"; then
    echo "FAIL: case $1: exit $rc (expected $2), stderr:"; cat "$out/nostat_$1.err"; exit 1
  fi
  echo "  $1: exit $rc, stderr: $3"
}
expect_stop before_init 4 "dsm: compev: no model: call init (C: dsm_legacy_init) first"
expect_stop node 1 "dsm: init: blist(2,1) = 9 is outside 1..nnode = 4"
expect_stop type 1 "dsm: init: blist(3,3) = 3 is not a type: size(S) = 2"
expect_stop sizes 2 "dsm: init: size(S) = 2 but size(r0_) = 1; they must match (one entry per type)"
expect_stop blist_cols 2 "dsm: init: size(blist, 2) = 4, expected 3"
expect_stop nnode 1 "dsm: init: nnode = 0 must be positive"
expect_stop nan_x 3 "dsm: comph: x(7) = NaN is not finite"

echo "== Fortran: valgrind memcheck"
valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
  "$out/legacy_path_shared" "$out/legacy_valgrind.txt"
valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite "$out/bad_stat"
valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
  --show-possibly-lost=no "$out/minimize_shared"
echo "Fortran link tests passed"
