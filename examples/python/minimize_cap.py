"""scipy.optimize.minimize on the spherical cap: the inverted state.

The cap of thesis §3.3 (dsm.scenes.cap, the keys of a `dsm cap` scene file)
is bistable: mirrored through its base plane and relaxed, it stays inverted.
scipy minimises the problem's energy on its free DOFs with the exact gradient
and Hessian-vector products (trust-krylov), and with the gradient alone
(L-BFGS-B); both land where the library's own Newton relaxation does.

    python examples/python/minimize_cap.py [--rings 14]
"""

import argparse
import time

import numpy as np
from scipy.optimize import minimize

import dsm

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--rings", type=int, default=14, help="rings of nodes around the apex")
args = parser.parse_args()

cap = dsm.scenes.cap(rings=args.rings)  # alpha = 0.2, lambda_d = 5 (thesis default)
p = cap.problem                          # free DOFs: edge in its plane, apex on the axis
y0 = cap.mirrored()
print(f"{cap}: start energy {p.energy(y0):.6g}")

runs = {
    "trust-krylov": dict(jac=True, hessp=p.hessp, method="trust-krylov", options={"gtol": cap.gtol}),
    "L-BFGS-B": dict(jac=True, method="L-BFGS-B", options={"ftol": 0, "gtol": cap.gtol, "maxiter": 50000}),
}
for name, kw in runs.items():
    t = time.perf_counter()
    res = minimize(p.energy_gradient, y0, **kw)
    gmax = np.abs(p.energy_gradient(res.x)[1]).max()
    print(f"{name:>12}: energy {res.fun:.10g}, apex z {cap.apex_z(res.x):.6f}, "
          f"{res.nit} iterations, max|g| {gmax:.2e}, {time.perf_counter() - t:.2f} s")

ref = cap.relax(y0)  # the library's Newton, as `dsm cap` relaxes
print(f"{'dsm Newton':>12}: energy {ref['energy']:.10g}, apex z {cap.apex_z(ref['x']):.6f}, "
      f"{ref['iterations']} iterations")
