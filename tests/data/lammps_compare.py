"""Evaluate a dsm-written LAMMPS input script with the LAMMPS Python module.

usage: python lammps_compare.py input.lmp
Prints the potential energy, then one line "id fx fy fz" per atom in id order,
all as %.17e. Used by tests/io_lammps.rs when DSM_LAMMPS_PYTHON names a Python
with the `lammps` package (e.g. `pip install lammps[mpi]`; the wheel may need
LD_LIBRARY_PATH to include the venv's lib/ for libmpi.so.12).
"""
import sys

from lammps import lammps

lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
lmp.file(sys.argv[1])
pe = lmp.extract_compute("thermo_pe", 0, 0)
n = lmp.get_natoms()
ids = lmp.numpy.extract_atom("id")
f = lmp.numpy.extract_atom("f")
print("%.17e" % pe)
for k in sorted(range(n), key=lambda k: ids[k]):
    print("%d %.17e %.17e %.17e" % (ids[k], f[k][0], f[k][1], f[k][2]))
