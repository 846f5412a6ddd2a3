"""scipy.sparse.linalg.eigsh on dsm's exact sparse Hessian: the cap's stiffness.

The Hessian of a dsm problem is a scipy.sparse.csc_array on its free DOFs.
Shift-invert Lanczos (sigma=0) gives its lowest eigenvalues: at the cap's
natural and inverted states all are positive (both are stable minima); at
the transition state that dsm.scenes.run_cap finds, exactly one is negative.

    python examples/python/eigsh_hessian.py [--rings 8] [--k 6]
"""

import argparse

import numpy as np
from scipy.sparse.linalg import eigsh

import dsm

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--rings", type=int, default=8, help="rings of nodes around the apex")
parser.add_argument("--k", type=int, default=6, help="eigenvalues to compute")
args = parser.parse_args()

run = dsm.scenes.run_cap(rings=args.rings, steps=10, images=8)
cap = dsm.scenes.cap(rings=args.rings)
p = cap.problem
for name, y in [("natural", run.natural), ("inverted", run.inverted), ("transition", run.transition_state)]:
    H = p.hessian(y)
    vals = eigsh(H, k=args.k, sigma=0.0, which="LM", return_eigenvectors=False)
    vals.sort()
    print(f"{name:>10}: H {H.shape[0]}x{H.shape[1]}, {H.nnz} stored entries; "
          f"lowest eigenvalues {np.array2string(vals, precision=4)}; {np.sum(vals < 0)} negative")
print(f"barrier {run.barrier:.6g} (dsm reports {run.ts_negative_eigenvalues} negative eigenvalue at its saddle)")
