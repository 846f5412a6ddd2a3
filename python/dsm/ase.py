"""An ASE calculator over a dsm model (needs ``ase``, an optional dependency).

The atoms are the nodes: ``atoms.positions`` (shape ``(nnode, 3)``) are the
model's coordinates node by node, so ``x = atoms.positions.ravel()``. Energy
is the model's (or problem's) energy and forces are ``-gradient`` reshaped to
``(nnode, 3)``, in the model's units (ASE calls them eV and Å; dsm does not
care). Over a :class:`dsm.Problem`, fixed DOFs take the problem's reference
values whatever the atoms say and get zero force; :func:`atoms` adds the
matching ``FixCartesian`` constraints so that optimisers leave them alone.

>>> calc = dsm.ase.Calculator(cap.problem)
>>> a = dsm.ase.atoms(cap.problem, cap.x0)   # an ase.Atoms on the nodes
>>> a.calc = calc; a.get_forces()
"""

import numpy as np
from ase import Atoms
from ase.calculators.calculator import Calculator as _Calculator
from ase.calculators.calculator import all_changes
from ase.constraints import FixCartesian

from ._dsm import Model, Problem

__all__ = ["Calculator", "atoms"]


def _split(model_or_problem):
    if isinstance(model_or_problem, Problem):
        return model_or_problem.model, model_or_problem
    if isinstance(model_or_problem, Model):
        return model_or_problem, None
    raise TypeError("expected a dsm.Model or dsm.Problem, got %s" % type(model_or_problem).__name__)


class Calculator(_Calculator):
    """ASE calculator: energy and forces (= −gradient) of a dsm Model or Problem."""

    implemented_properties = ["energy", "free_energy", "forces"]

    def __init__(self, model, **kwargs):
        super().__init__(**kwargs)
        self.model, self.problem = _split(model)

    def calculate(self, atoms=None, properties=("energy",), system_changes=all_changes):
        super().calculate(atoms, properties, system_changes)
        pos = np.asarray(self.atoms.positions, dtype=np.float64)
        if pos.shape != (self.model.nnode, 3):
            raise ValueError(
                "the atoms have positions of shape %s; the model has %d nodes, expected (%d, 3)"
                % (pos.shape, self.model.nnode, self.model.nnode))
        x = np.ascontiguousarray(pos).ravel()
        if self.problem is None:
            energy, grad = self.model.energy_gradient(x)
        else:
            energy, g = self.problem.energy_gradient(self.problem.restrict(x))
            grad = np.zeros(self.model.ndof)
            grad[self.problem.free_dofs()] = g
        self.results = {
            "energy": energy,
            "free_energy": energy,
            "forces": -grad.reshape(-1, 3),
        }


def atoms(model_or_problem, x=None, symbol="X"):
    """An ``ase.Atoms`` with one atom per node at coordinates ``x``.

    ``x``: full coordinates ``(ndof,)``, or for a problem free ones ``(dim,)``
    (expanded); default the rest coordinates (a model) or the reference (a
    problem). For a problem the fixed DOFs become ``FixCartesian`` constraints.
    The calculator is not attached.
    """
    model, problem = _split(model_or_problem)
    if x is None:
        full = problem.reference() if problem is not None else model.rest_coordinates()
    else:
        x = np.asarray(x, dtype=np.float64)
        if problem is not None and x.shape == (problem.dim,):
            full = problem.expand(x)
        else:
            full = x
    full = np.asarray(full, dtype=np.float64)
    if full.shape != (model.ndof,):
        raise ValueError("x has shape %s, expected (%d,) (or (dim,) for a problem)" % (full.shape, model.ndof))
    a = Atoms(symbols=[symbol] * model.nnode,
              positions=full.reshape(-1, 3), pbc=False)
    if problem is not None:
        fixed = problem.fixed_dofs()
        mask = np.zeros((model.nnode, 3), dtype=bool)
        mask[fixed // 3, fixed % 3] = True
        groups = {}
        for node in np.flatnonzero(mask.any(axis=1)):
            groups.setdefault(tuple(bool(v) for v in mask[node]), []).append(int(node))
        a.set_constraint([FixCartesian(nodes, mask=list(m)) for m, nodes in groups.items()])
    return a
