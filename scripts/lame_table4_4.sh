#!/usr/bin/env bash
# Thesis Table 4.4 rows with dsm: relaxed from the thesis's perturbation (a
# small uniform initial deflection, our reading of its "small initial
# pressure"), classified defect-free / defect-rich, composed into a CSV and
# the regime diagram. Restartable: a row whose OUT/<id>_n<N>/summary.csv
# exists is skipped, an interrupted one resumes from its checkpoint. One
# thread (RAYON_NUM_THREADS=1): a rerun gives the same bits.
#   scripts/lame_table4_4.sh [-o OUT] [-n PER_WAVELENGTH] [-m METHOD] [-c CSV] [-p PNG] [ROW_ID ...]
# Defaults: OUT = target/lame44, N = 14 elements per substrate wavelength
# (the coarsest mesh whose m and classification converged, docs/README-lame.md),
# METHOD = lbfgs (the memory-lean preconditioned L-BFGS, on every row and
# mesh alike: the relaxed m of these metastable patterns depends on the path),
# CSV = docs/lame_table4_4.csv, PNG = docs/lame_table4_4.png, and the rows
# listed below (the twelve cheapest at N = 14, 24k to 470k nodes, over four
# values of tau, in order of size; ids as in dsm::scenes::lame::table4_4).
# Each row's wall time and peak memory (/usr/bin/time) are kept in
# OUT/<id>_n<N>/time.txt ("seconds kB", summed / maximised over resumed parts).
set -euo pipefail
OUT=target/lame44; N=14; METHOD=lbfgs; CSV=docs/lame_table4_4.csv; PNG=docs/lame_table4_4.png
while getopts "o:n:m:c:p:" opt; do
  case $opt in
    o) OUT=$OPTARG ;; n) N=$OPTARG ;; m) METHOD=$OPTARG ;; c) CSV=$OPTARG ;; p) PNG=$OPTARG ;;
    *) exit 2 ;;
  esac
done
shift $((OPTIND - 1))
ROWS=("$@")
[ ${#ROWS[@]} = 0 ] && ROWS=(tau3.1_t0.1191 tau3.1_t0.0946 tau3.8_t0.0972 tau3.1_t0.075 tau3.8_t0.0772 tau3.1_t0.0596
  tau3.6_t0.0624 tau3.8_t0.0613 tau3.1_t0.0473 tau3.6_t0.0495 tau3.8_t0.0486 tau3.3_t0.043)
export RAYON_NUM_THREADS=1
mkdir -p "$OUT"
# DSM=path/to/dsm runs a given binary (e.g. a copy, so rebuilding meanwhile
# does not change the rows still to run); otherwise build it
if [ -z "${DSM:-}" ]; then
  cargo build --release --bin dsm >&2
  DSM=${CARGO_TARGET_DIR:-target}/release/dsm
fi
# shellcheck source=scripts/lame_run_timed.sh
. "$(dirname "$0")/lame_run_timed.sh"
for id in "${ROWS[@]}"; do
  run_timed "$OUT/${id}_n$N" "row $id (N = $N)" \
    $DSM lame --table4-4-row "$id" --per-wavelength "$N" --relax --method "$METHOD" --perturbation uniform \
      --out "$OUT/${id}_n$N" --resume
done
$DSM lame-table --dir "$OUT" --per-wavelength "$N" --csv "$CSV" --png "$PNG"
