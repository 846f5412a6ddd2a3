#!/usr/bin/env bash
# Thesis Table 4.1 with dsm: buckling analysis (two meshes), 1-D radial reference,
# relaxed wrinkle patterns. Restartable: finished pieces are skipped, an
# interrupted relaxation resumes from its checkpoint.
#   scripts/lame_table4_1.sh [OUT]        (default OUT = target/lame)
# Writes OUT/buckling_h*.csv, OUT/radial.csv, OUT/rowK/ (relax), and
# docs/lame_table4_1.csv (composed).
set -euo pipefail
OUT=${1:-target/lame}
mkdir -p "$OUT"
cargo build --release --bin dsm --example lame_radial >&2
DSM=target/release/dsm
ROWS=("2.84 0.1 41 40 41" "2.56 0.01 27 27 28" "2.5 0.001 22 24 24" "2.5 0.0001 22 23 22")
for h in 1.6 0.8; do
  f="$OUT/buckling_h$h.csv"
  [ -s "$f" ] && continue
  : > "$f.tmp"
  first=1
  for row in "${ROWS[@]}"; do
    set -- $row
    hdr=--no-header; [ $first = 1 ] && hdr=; first=0
    /usr/bin/time -f "buckling h=$h gamma_in=$1 K=$2: %e s, %M kB" \
      $DSM lame --gamma-in "$1" --substrate "$2" --h-inner "$h" --buckling $hdr >> "$f.tmp"
  done
  mv "$f.tmp" "$f"
done
[ -s "$OUT/radial.csv" ] || target/release/examples/lame_radial > "$OUT/radial.csv"
k=0
for row in "${ROWS[@]}"; do
  set -- $row; k=$((k + 1))
  h=1.4; [ "$2" = 0.1 ] && h=1.0
  d="$OUT/row$k"
  [ -s "$d/summary.csv" ] && continue
  /usr/bin/time -f "relax row $k (h=$h): %e s, %M kB" \
    $DSM lame --gamma-in "$1" --substrate "$2" --h-inner "$h" --relax --out "$d" --resume
done
# compose docs/lame_table4_1.csv
{
  echo "gamma_in,substrate,thesis_eigenvalue,thesis_abaqus,thesis_lammps,radial_m,radial_load_factor,buckling_m_h1.6,buckling_m_h0.8,critical_load_factor_h0.8,nodes_h0.8,relaxed_m_inner,relaxed_m_range,relaxed_negative_eigenvalues,relaxed_nodes"
  k=0
  for row in "${ROWS[@]}"; do
    set -- $row; k=$((k + 1))
    b16=$(awk -F, -v g="$1" -v s="$2" 'NR>1 && $5==g && $7==s {print $10}' "$OUT/buckling_h1.6.csv")
    b08=$(awk -F, -v g="$1" -v s="$2" 'NR>1 && $5==g && $7==s {print $10","$9","$8}' "$OUT/buckling_h0.8.csv")
    rad=$(awk -F, -v g="$1" -v s="$2" 'NR>1 && $1==g && $2==s {print $3","$4}' "$OUT/radial.csv")
    d="$OUT/row$k"
    if [ -s "$d/summary.csv" ]; then
      minner=$(awk -F, 'NR==2 {print $3}' "$d/wrinkles.csv")
      mrange=$(awk -F, 'NR>1 && $5 >= 0.3 * max {print $3} NR==2 {max=$5}' "$d/wrinkles.csv" | sort -n | sed -n '1p;$p' | paste -sd- -)
      neg=$(awk -F, 'NR==2 {print $15","$9}' "$d/summary.csv")
    else
      minner=; mrange=; neg=,
    fi
    echo "$1,$2,$3,$4,$5,$rad,$b16,$b08,$minner,$mrange,$neg"
  done
} > docs/lame_table4_1.csv
cat docs/lame_table4_1.csv
