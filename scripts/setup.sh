#!/usr/bin/env bash
# Installs what dsm's build, examples and tests need on a fresh Debian machine,
# and only what is missing (one `apt-get update` at most). Needs root for apt.
set -euo pipefail
need=()
command -v make >/dev/null 2>&1 || need+=(make)
command -v cc >/dev/null 2>&1 || need+=(gcc)
command -v gcc-ar >/dev/null 2>&1 || need+=(gcc)        # archive tool for libdsm.a (see Makefile)
command -v gfortran >/dev/null 2>&1 || need+=(gfortran)
# a second Fortran compiler for the link tests (a .mod file belongs to one compiler)
command -v flang-new-19 >/dev/null 2>&1 || need+=(flang-19)
command -v pkg-config >/dev/null 2>&1 || need+=(pkg-config)
command -v valgrind >/dev/null 2>&1 || need+=(valgrind)
# LAPACK dsyev for the Fortran link test
dpkg -s libopenblas-dev >/dev/null 2>&1 || need+=(libopenblas-dev)
# plotters (examples that draw PNG charts) links fontconfig/freetype and needs a font
dpkg -s libfontconfig1-dev >/dev/null 2>&1 || need+=(libfontconfig1-dev)
dpkg -s libfreetype-dev >/dev/null 2>&1 || dpkg -s libfreetype6-dev >/dev/null 2>&1 || need+=(libfreetype-dev)
dpkg -s fonts-dejavu-core >/dev/null 2>&1 || need+=(fonts-dejavu-core)
if [ ${#need[@]} -gt 0 ]; then
  echo "setup: installing ${need[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${need[@]}"
fi
command -v cargo >/dev/null 2>&1 || { echo "setup: cargo (Rust toolchain) is required" >&2; exit 1; }
# LAMMPS for the plugin tests (tests/lammps_plugin.rs, docs/README-lammps.md): the
# PyPI wheel with MPI (mpich) in build/lammps-venv, about 340 MB on disk.
# DSM_NO_LAMMPS=1 skips it (the plugin tests then print why they skip).
if [ "${DSM_NO_LAMMPS:-0}" = "0" ] && [ ! -x build/lammps-venv/bin/python ]; then
  if python3 -m venv --help >/dev/null 2>&1; then
    echo "setup: installing the LAMMPS wheel into build/lammps-venv (DSM_NO_LAMMPS=1 skips)"
    python3 -m venv build/lammps-venv && build/lammps-venv/bin/pip install -q 'lammps[mpi]==2025.7.22.4.0' \
      || { echo "setup: LAMMPS wheel not installed; the LAMMPS plugin tests will skip" >&2; rm -rf build/lammps-venv; }
  else
    echo "setup: python3 -m venv unavailable; the LAMMPS plugin tests will skip"
  fi
fi
echo "setup: ok"
