#!/usr/bin/env bash
# Thesis Table 4.3 / Fig. 4.9 with dsm: each of the four scenes relaxed from
# a uniform and from a random initial deflection (our reading of the
# thesis's uniform and random initial pressures), for the comparison "no
# significant difference". Restartable: a run whose OUT/<id>_<perturbation>/
# summary.csv exists is skipped, an interrupted one resumes from its
# checkpoint. One thread (RAYON_NUM_THREADS=1): a rerun gives the same bits.
#   scripts/lame_table4_3.sh [-o OUT] [-n PER_WAVELENGTH] [-m METHOD] [ID ...]
# Defaults: OUT = target/lame43, N = 14 elements per substrate wavelength (as
# Table 4.4's rows), METHOD = lbfgs, ids in order of size (dsm's estimate at
# N = 14: IH8VZW 114k nodes, DHPGRO 150k, 7ZBKYN 222k, 4EHJBD 434k;
# dsm::scenes::lame::table4_3).
# Each run's wall time and peak memory (/usr/bin/time) are kept in
# OUT/<id>_<perturbation>/time.txt ("seconds kB", summed / maximised over parts).
set -euo pipefail
OUT=target/lame43; N=14; METHOD=lbfgs
while getopts "o:n:m:" opt; do
  case $opt in
    o) OUT=$OPTARG ;; n) N=$OPTARG ;; m) METHOD=$OPTARG ;;
    *) exit 2 ;;
  esac
done
shift $((OPTIND - 1))
IDS=("$@")
[ ${#IDS[@]} = 0 ] && IDS=(IH8VZW DHPGRO 7ZBKYN 4EHJBD)
export RAYON_NUM_THREADS=1
mkdir -p "$OUT"
# DSM=path/to/dsm runs a given binary; otherwise build it
if [ -z "${DSM:-}" ]; then
  cargo build --release --bin dsm >&2
  DSM=${CARGO_TARGET_DIR:-target}/release/dsm
fi
# shellcheck source=scripts/lame_run_timed.sh
. "$(dirname "$0")/lame_run_timed.sh"
for id in "${IDS[@]}"; do
  for p in uniform random; do
    run_timed "$OUT/${id}_$p" "run $id $p (N = $N)" \
      $DSM lame --table4-3-row "$id" --per-wavelength "$N" --relax --method "$METHOD" --perturbation "$p" \
        --out "$OUT/${id}_$p" --resume
  done
done
