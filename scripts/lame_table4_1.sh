#!/usr/bin/env bash
# Thesis Table 4.1 with dsm: buckling analysis with both readings of the load
# factor (--scale both: γ_in and γ_out scaled together; --scale inner: γ_out
# held at 1, γ_in scaled) on two meshes, the 1-D radial reference of both
# readings, and relaxed wrinkle patterns. Restartable: finished pieces are
# skipped, an interrupted relaxation resumes from its checkpoint. Everything
# runs on one thread (RAYON_NUM_THREADS=1), so a rerun gives the same bits.
#   scripts/lame_table4_1.sh [OUT] [--no-relax]     (default OUT = target/lame)
# Writes OUT/buckling_h<h>_<scale>.csv, OUT/radial.csv, OUT/rowK/ (relax), and
# docs/lame_table4_1.csv (composed; relaxed columns empty for rows not relaxed).
set -euo pipefail
OUT=${1:-target/lame}
RELAX=1; [ "${2:-}" = --no-relax ] && RELAX=0
export RAYON_NUM_THREADS=1
mkdir -p "$OUT"
cargo build --release --bin dsm --example lame_radial >&2
BIN=${CARGO_TARGET_DIR:-target}/release
DSM=$BIN/dsm
ROWS=("2.84 0.1 41 40 41" "2.56 0.01 27 27 28" "2.5 0.001 22 24 24" "2.5 0.0001 22 23 22")
for scale in both inner; do
  for h in 1.6 0.8; do
    f="$OUT/buckling_h${h}_$scale.csv"
    [ -s "$f" ] && continue
    : > "$f.tmp"
    first=1
    for row in "${ROWS[@]}"; do
      set -- $row
      hdr=--no-header; [ $first = 1 ] && hdr=; first=0
      # the nonlinearity check (a second flat solve and eigen-solve) on the coarse mesh only
      chk=; [ "$h" = 0.8 ] && chk=--no-check
      /usr/bin/time -f "buckling --scale $scale h=$h gamma_in=$1 K=$2: %e s, %M kB" \
        $DSM lame --gamma-in "$1" --substrate "$2" --h-inner "$h" --buckling --scale $scale $chk $hdr >> "$f.tmp"
    done
    mv "$f.tmp" "$f"
  done
done
[ -s "$OUT/radial.csv" ] || $BIN/examples/lame_radial > "$OUT/radial.csv"
if [ $RELAX = 1 ]; then
  k=0
  for row in "${ROWS[@]}"; do
    set -- $row; k=$((k + 1))
    h=1.4; [ "$2" = 0.1 ] && h=1.0
    d="$OUT/row$k"
    [ -s "$d/summary.csv" ] && continue
    /usr/bin/time -f "relax row $k (h=$h): %e s, %M kB" \
      $DSM lame --gamma-in "$1" --substrate "$2" --h-inner "$h" --relax --method newton --out "$d" --resume
  done
fi
# value of column NAME (by header) in the row of a CSV where columns G and S match
pick() { # file name gcol g scol s
  awk -F, -v name="$2" -v gc="$3" -v g="$4" -v sc="$5" -v s="$6" '
    NR==1 {for (i=1;i<=NF;i++) c[$i]=i; next}
    $c[gc]==g && $c[sc]==s {print $c[name]}' "$1"
}
{
  echo "gamma_in,substrate,thesis_eigenvalue,thesis_abaqus,thesis_lammps,radial_m,radial_load_factor,buckling_m_h1.6,buckling_m_h0.8,critical_load_factor_h0.8,nodes_h0.8,inner_radial_m,inner_radial_gamma_in_c,inner_buckling_m_h1.6,inner_buckling_m_h0.8,inner_critical_gamma_in_h1.6,inner_critical_gamma_in_h0.8,relaxed_m_inner,relaxed_m_range,relaxed_negative_eigenvalues,relaxed_nodes,relaxed_regime"
  k=0
  for row in "${ROWS[@]}"; do
    set -- $row; k=$((k + 1))
    line="$1,$2,$3,$4,$5"
    R="$OUT/radial.csv"
    line="$line,$(pick $R radial_m gamma_in $1 substrate $2),$(pick $R radial_load_factor gamma_in $1 substrate $2)"
    B16="$OUT/buckling_h1.6_both.csv"; B08="$OUT/buckling_h0.8_both.csv"
    I16="$OUT/buckling_h1.6_inner.csv"; I08="$OUT/buckling_h0.8_inner.csv"
    line="$line,$(pick $B16 wrinkle_number gamma_in $1 substrate $2),$(pick $B08 wrinkle_number gamma_in $1 substrate $2)"
    line="$line,$(pick $B08 critical_load_factor gamma_in $1 substrate $2),$(pick $B08 nodes gamma_in $1 substrate $2)"
    line="$line,$(pick $R inner_only_m gamma_in $1 substrate $2),$(pick $R inner_only_gamma_in_c gamma_in $1 substrate $2)"
    line="$line,$(pick $I16 wrinkle_number gamma_in $1 substrate $2),$(pick $I08 wrinkle_number gamma_in $1 substrate $2)"
    line="$line,$(pick $I16 critical_gamma_in gamma_in $1 substrate $2),$(pick $I08 critical_gamma_in gamma_in $1 substrate $2)"
    d="$OUT/row$k"
    if [ -s "$d/summary.csv" ]; then
      minner=$(awk -F, 'NR==2 {print $3}' "$d/wrinkles.csv")
      mrange=$(awk -F, 'NR>1 && $5 >= 0.3 * max {print $3} NR==2 {max=$5}' "$d/wrinkles.csv" | sort -n | sed -n '1p;$p' | paste -sd- -)
      s="$d/summary.csv"
      col() { awk -F, -v name="$1" 'NR==1 {for (i=1;i<=NF;i++) c[$i]=i} NR==2 && (name in c) {print $c[name]}' "$s"; }
      line="$line,$minner,$mrange,$(col negative_eigenvalues),$(col nodes),$(col regime)"
    else
      line="$line,,,,,"
    fi
    echo "$line"
  done
} > docs/lame_table4_1.csv
cat docs/lame_table4_1.csv
