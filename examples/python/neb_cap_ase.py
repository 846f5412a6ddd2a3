"""An ASE nudged elastic band between the two stable states of the spherical cap.

The cap of thesis §3.3 (dsm.scenes.cap) snaps between its natural state and
an inverted one (relaxed here by the library from the mirrored natural
state). ASE finds the path: the band is interpolated between the two states
and a climbing-image NEB relaxes it with ASE's FIRE, every image evaluated by
dsm.ase.Calculator on the cap's problem (the scene's fixed DOFs become
FixCartesian constraints). dsm's own pipeline on the same cap
(dsm.scenes.run_cap, as `dsm cap`) gives the barrier to compare with.

    python examples/python/neb_cap_ase.py [--rings 6] [--images 7] [--steps 1500]
"""

import argparse

import numpy as np
from ase.mep import NEB
from ase.optimize import FIRE

import dsm
import dsm.ase

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--rings", type=int, default=6, help="rings of nodes around the apex")
parser.add_argument("--images", type=int, default=7, help="band images, end states included")
parser.add_argument("--steps", type=int, default=1500, help="largest number of FIRE steps")
args = parser.parse_args()

cap = dsm.scenes.cap(rings=args.rings)
p = cap.problem
natural = dsm.ase.atoms(p, cap.x0)
inverted = dsm.ase.atoms(p, cap.relax(cap.mirrored())["x"])
band = [natural] + [natural.copy() for _ in range(args.images - 2)] + [inverted]
for image in band:
    image.calc = dsm.ase.Calculator(p)
print(f"end states: energy {band[0].get_potential_energy():.6g} and {band[-1].get_potential_energy():.6g}, "
      f"apex z {band[0].positions[cap.apex, 2]:.4f} and {band[-1].positions[cap.apex, 2]:.4f}")

neb = NEB(band, climb=True, method="improvedtangent")
neb.interpolate()
# A small non-axisymmetric bump on the interior images (cos θ and cos 2θ
# shapes, zero at the edge): a symmetric band can end on an axisymmetric
# higher-order saddle. The library's pipeline adds the same bump.
xy = cap.model.rest_coordinates().reshape(-1, 3)[:, :2]
u, v = (xy / np.hypot(xy[:, 0], xy[:, 1]).max()).T
bump = (u + u * u - v * v) * (1 - u * u - v * v)
for k, image in enumerate(band[1:-1], start=1):
    pos = image.get_positions()
    pos[:, 2] += 0.2 * cap.thickness * np.sin(np.pi * k / (len(band) - 1)) * bump
    image.set_positions(pos)  # the FixCartesian constraints keep the fixed components

fmax = 100 * cap.gtol  # force tolerance, in the model's units
converged = FIRE(neb, logfile=None, maxstep=0.2 * cap.thickness).run(fmax=fmax, steps=args.steps)
energies = np.array([image.get_potential_energy() for image in band])
top = int(np.argmax(energies))
print(f"ASE NEB ({'converged' if converged else f'stopped after {args.steps} steps'}): "
      f"barrier {energies[top] - energies[0]:.6g} at image {top} of {len(band) - 1}")
print("energies:", " ".join(f"{e:.5g}" for e in energies))

ref = dsm.scenes.run_cap(rings=args.rings, steps=10, images=6)
print(f"dsm.scenes.run_cap on the same cap: {ref.regime}, barrier {ref.barrier:.6g}")
