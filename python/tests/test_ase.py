"""dsm.ase.Calculator: energy and forces = −gradient on an ase.Atoms of the nodes.

Reference: the binding's Model / Problem results (already checked against
differences and the Rust API in test_model.py), reshaped by hand.
"""

import numpy as np
import pytest

pytest.importorskip("ase")

import dsm
import dsm.ase


def test_forces_are_minus_the_gradient(sheet):
    inp, rest, x, _ = sheet
    m = dsm.Model.from_inp(inp, "quadfit", E=1000.0, nu=0.3, t=0.05)
    a = dsm.ase.atoms(m, x)
    a.calc = dsm.ase.Calculator(m)
    e, g = m.energy_gradient(x)
    assert a.get_potential_energy() == pytest.approx(e, rel=1e-14)
    np.testing.assert_array_equal(a.get_forces(), -g.reshape(-1, 3))
    np.testing.assert_array_equal(a.positions.ravel(), x)


def test_problem_calculator_and_constraints():
    c = dsm.scenes.cap(rings=5)
    p = c.problem
    y = c.mirrored()
    a = dsm.ase.atoms(p, y)
    a.calc = dsm.ase.Calculator(p)
    e, g = p.energy_gradient(y)
    assert a.get_potential_energy() == pytest.approx(e, rel=1e-14)
    f = a.get_forces().ravel()
    np.testing.assert_array_equal(f[p.free_dofs()], -g)
    assert np.all(f[p.fixed_dofs()] == 0)
    # the constraints hold exactly the problem's fixed DOFs
    moved = a.copy()
    moved.set_positions(a.positions + 1.0)  # constraints zero the fixed components of the move
    d = (moved.positions - a.positions).ravel()
    np.testing.assert_array_equal(np.flatnonzero(d == 0), p.fixed_dofs())


def test_wrong_atoms_are_refused(sheet):
    m = dsm.Model.from_inp(sheet[0], "hinge", E=1000.0, nu=0.3, t=0.05)
    from ase import Atoms

    a = Atoms("X3", positions=np.zeros((3, 3)))
    a.calc = dsm.ase.Calculator(m)
    with pytest.raises(ValueError, match="nodes"):
        a.get_forces()
    with pytest.raises(TypeError):
        dsm.ase.Calculator("not a model")
