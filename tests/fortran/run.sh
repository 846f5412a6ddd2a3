#!/usr/bin/env bash
# Fortran link tests against an installed dsm tree (usage: FC=... run.sh PREFIX OUTDIR),
# for any supported compiler (gfortran, flang-new-19): the legacy-style program through
# pkg-config (shared and static; its output file is checked against the Rust API by
# capi/tests/ffi_link.rs), the name-clash program (a legacy code that owns every name but
# the four of module dsm), DSM_NUM_THREADS, the bad-input programs with and without
# stat=, and runs under valgrind memcheck.
set -euo pipefail
prefix=$1
out=$2
here=$(cd "$(dirname "$0")" && pwd)
FC=${FC:-gfortran}
mkdir -p "$out"
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
export OPENBLAS_NUM_THREADS=1
case "$(basename "$FC")" in
  gfortran*) fflags="-O1 -g -Wall" ;;
  *) fflags="-O1 -g" ;;
esac
src=$(cd "$here/../../fortran" && pwd)

echo "== Fortran ($FC): module dsm exports exactly init, compev, comph, comphdiff"
exported=$("$here/public_names.sh" "$src/dsm.f90" | LC_ALL=C sort | tr '\n' ' ')
if [ "$exported" != "compev comph comphdiff init " ]; then
  echo "FAIL: module dsm makes public: $exported"; exit 1
fi

echo "== Fortran ($FC): name clash: a legacy program owning every other name"
# Every public name of dsm_ext and of the glue module, once, minus the ones the
# program defines itself as procedures or typed variables.
names=$("$here/public_names.sh" "$src/dsm_ext.f90" "$src/dsm_bind.f90" | sort -u |
  grep -vxE 'minimize|build_topology|lbfgs|neb|ndof|nnode|status|ks|kb|r0|phi0|energy|gradient|hessian')
decl=$(printf '%s = 0, ' $names | sed 's/, $//' | fold -s -w 90 | sed 's/ $//; $!s/$/ \&/')
uses=$(printf '%s + ' $names | sed 's/ + $//' | fold -s -w 90 | sed 's/ $//; $!s/$/ \&/')
# (index/substr, not gsub: the text holds "&", which gsub would read as the match)
DECL=$decl USES=$uses awk '
  function put(line, key, text,   i) {
    i = index(line, key)
    return i ? substr(line, 1, i - 1) text substr(line, i + length(key)) : line
  }
  { print put(put($0, "@USE_NAMES@", ENVIRON["USES"]), "@NAMES@", ENVIRON["DECL"]) }' \
  "$here/name_clash.f90.in" > "$out/name_clash.f90"
# shellcheck disable=SC2046
$FC $fflags "$out/name_clash.f90" -o "$out/name_clash_shared" $(pkg-config --cflags --libs dsm)
"$out/name_clash_shared" "$out/name_clash.txt"
# shellcheck disable=SC2046
$FC $fflags "$out/name_clash.f90" -o "$out/name_clash_static" $(pkg-config --cflags --libs dsm-static)
"$out/name_clash_static" "$out/name_clash_static.txt"
cmp "$out/name_clash.txt" "$out/name_clash_static.txt"

echo "== Fortran ($FC): DSM_NUM_THREADS (1, 2, 0 = all cores; bad value)"
# shellcheck disable=SC2046
$FC $fflags "$here/threads.f90" -o "$out/threads" $(pkg-config --cflags --libs dsm)
DSM_NUM_THREADS=1 "$out/threads" "$out/threads_1.txt" 1
DSM_NUM_THREADS=2 "$out/threads" "$out/threads_2.txt" 2
DSM_NUM_THREADS=0 "$out/threads" "$out/threads_0.txt" 0
env -u DSM_NUM_THREADS "$out/threads" "$out/threads_unset.txt" 1
rc=0
DSM_NUM_THREADS=two "$out/threads" "$out/threads_bad.txt" 1 2>"$out/threads_bad.err" || rc=$?
want="dsm: init: DSM_NUM_THREADS = 'two' is not a thread count (a non-negative integer; 0 = all cores)"
if [ "$rc" -ne 1 ] || ! grep -qxF "$want" "$out/threads_bad.err"; then
  echo "FAIL: DSM_NUM_THREADS=two: exit $rc, stderr:"; cat "$out/threads_bad.err"; exit 1
fi
echo "  DSM_NUM_THREADS=two: exit 1, stderr: $want"
# more threads than cores: clamped to the cores with a warning, before any is spawned
# (used to spawn threads until the OS refused, 12-24 s); the result is the all-cores one
start=$(date +%s)
DSM_NUM_THREADS=99999999 "$out/threads" "$out/threads_huge.txt" 0 2>"$out/threads_huge.err"
took=$(( $(date +%s) - start ))
if ! grep -q "^dsm: warning: DSM_NUM_THREADS: 99999999 threads requested, but this machine has [0-9]* cores; using [0-9]*$" "$out/threads_huge.err" || [ "$took" -gt 10 ]; then
  echo "FAIL: DSM_NUM_THREADS=99999999: ${took} s, stderr:"; cat "$out/threads_huge.err"; exit 1
fi
cmp "$out/threads_0.txt" "$out/threads_huge.txt"
echo "  DSM_NUM_THREADS=99999999: clamped in ${took} s: $(cat "$out/threads_huge.err")"

echo "== Fortran ($FC): shared link: $FC legacy_path.f90 \$(pkg-config --cflags --libs dsm) -lopenblas"
# shellcheck disable=SC2046
$FC $fflags "$here/legacy_path.f90" -o "$out/legacy_path_shared" $(pkg-config --cflags --libs dsm) -lopenblas
"$out/legacy_path_shared" "$out/legacy_shared.txt"

echo "== Fortran ($FC): static link: $FC legacy_path.f90 \$(pkg-config --cflags --libs dsm-static) -lopenblas"
# shellcheck disable=SC2046
$FC $fflags "$here/legacy_path.f90" -o "$out/legacy_path_static" $(pkg-config --cflags --libs dsm-static) -lopenblas
if ldd "$out/legacy_path_static" | grep -q libdsm; then
  echo "FAIL: the static build still needs a libdsm shared library"; exit 1
fi
"$out/legacy_path_static" "$out/legacy_static.txt"
cmp "$out/legacy_shared.txt" "$out/legacy_static.txt"

echo "== Fortran ($FC): minimize on the global model, shared and static"
# shellcheck disable=SC2046
$FC $fflags "$here/minimize.f90" -o "$out/minimize_shared" $(pkg-config --cflags --libs dsm)
"$out/minimize_shared"
# shellcheck disable=SC2046
$FC $fflags "$here/minimize.f90" -o "$out/minimize_static" $(pkg-config --cflags --libs dsm-static)
"$out/minimize_static"

echo "== Fortran ($FC): bad input with stat= / errmsg="
# shellcheck disable=SC2046
$FC $fflags "$here/bad_stat.f90" -o "$out/bad_stat" $(pkg-config --cflags --libs dsm)
"$out/bad_stat"
# shellcheck disable=SC2046
$FC $fflags "$here/bad_stat.f90" -o "$out/bad_stat_static" $(pkg-config --cflags --libs dsm-static)
"$out/bad_stat_static"

echo "== Fortran ($FC): bad input without stat: message on stderr, nonzero exit"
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
expect_stop nnode_overflow 1 "dsm: init: nnode = 800000000 is too large: ndof = 3*nnode overflows the default integer (huge = 2147483647)"
expect_stop nan_x 3 "dsm: comph: x(7) = NaN is not finite"

echo "== Fortran ($FC): valgrind memcheck"
valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
  "$out/legacy_path_shared" "$out/legacy_valgrind.txt"
valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite "$out/bad_stat"
valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
  --show-possibly-lost=no "$out/minimize_shared"
valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
  "$out/name_clash_shared" "$out/name_clash_valgrind.txt"
echo "Fortran link tests passed ($FC)"
